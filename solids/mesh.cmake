# Mesh solids (CGAL). Appends its library to FFD_SOLIDS_PARTS.
