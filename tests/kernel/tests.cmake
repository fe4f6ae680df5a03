# Tests of kernel (ffd_add_test calls): every optimised path against the naive reference in tests/support.
ffd_add_test(ffd_test_kernel
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/bernstein_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/lattice_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/certificate_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/certificate_family_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/inverse_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/stack_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/edge_cases_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/simd_test.cpp
  LIBS ffd_kernel)
