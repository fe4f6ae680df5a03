# Tests of io (ffd_add_test calls).
