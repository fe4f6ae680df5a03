# ffd_solids_levelset: OpenVDB narrow-band level sets. OpenVDB stays PRIVATE: the public solid.hpp is
# OpenVDB-free; grid.hpp (the grid itself) is for the few translation units that link OpenVDB themselves.
add_library(ffd_solids_levelset STATIC
  src/solid.cpp
  src/warp.cpp
  src/convert.cpp
)
target_include_directories(ffd_solids_levelset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_solids_levelset PUBLIC ffd_solids_implicit ffd_solids_core PRIVATE OpenVDB::openvdb)
