# ffd_solids_implicit: analytic CSG solids (a flat post-order program) and their adaptive mass; kernel only.
add_library(ffd_solids_implicit STATIC
  src/primitives.cpp
  src/shape.cpp
  src/function.cpp
  src/solid.cpp
  src/mass.cpp
)
target_include_directories(ffd_solids_implicit PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ffd_solids_implicit PUBLIC ffd_solids_core)
