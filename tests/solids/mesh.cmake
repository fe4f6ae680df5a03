# Mesh-solid tests (ffd_add_test calls).
