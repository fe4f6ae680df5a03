# Tests of kernel (ffd_add_test calls).
