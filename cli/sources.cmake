# Command sources per area (one line per file).
