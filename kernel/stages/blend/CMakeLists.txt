# The blend stage (lattice blend shapes): P(w) = P_base + sum_k w_k dP_k, a Bernstein lattice for every pose w; the
# stage delegates to the lattice at its weights and adds the certificate over a box of weights.
target_sources(ffd_kernel PRIVATE
  src/blend.cpp
  src/weight_box_certificate.cpp
)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
