# Implicit/VDB-solid tests (ffd_add_test calls).
