# io part: volume. Appends its library to FFD_IO_PARTS.
