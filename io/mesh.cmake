# io part: mesh. Appends its library to FFD_IO_PARTS.
