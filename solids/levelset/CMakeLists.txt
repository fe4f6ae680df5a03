# ffd_solids_levelset: OpenVDB narrow-band level sets. OpenVDB stays PRIVATE: the public solid.hpp is
# OpenVDB-free; grid.hpp (the grid itself) is for the few translation units that link OpenVDB themselves.
add_library(ffd_solids_levelset STATIC
  src/solid.cpp
  src/warp.cpp
  src/warp_certified.cpp
  src/convert.cpp
)
# The public warp_level_set checks the certificate (src/warp_certified.cpp, docs/design.md §5) and then calls the
# resampling of src/warp.cpp (warp_level_set_unchecked, src/warp_unchecked.hpp).
target_include_directories(ffd_solids_levelset PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_solids_levelset PUBLIC ffd_solids_implicit ffd_solids_core PRIVATE OpenVDB::openvdb)
