# The Bernstein lattice stage (Sederberg & Parry 1986): map, Jacobian, batches, inverse, validity certificate.
target_sources(ffd_kernel PRIVATE
  src/lattice.cpp
  src/posed.cpp
  src/det_polynomial.cpp
  src/edit.cpp
  src/path_certificate.cpp
  src/batch.cpp
  src/certificate.cpp
  src/boundary_embedding.cpp
  src/inverse.cpp
)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
