# Benchmarks of solids (ffd_add_benchmark calls).
