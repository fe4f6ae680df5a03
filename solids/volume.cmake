# Implicit and OpenVDB solids. Appends its libraries to FFD_SOLIDS_PARTS.
