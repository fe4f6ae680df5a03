# Tests of solids (ffd_add_test calls).
