# Benchmarks of kernel (ffd_add_benchmark calls).
