# io part: stack. Appends its library to FFD_IO_PARTS.
