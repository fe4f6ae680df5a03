# ffd_demo: the paper's telephone handset (Figures 14-16), ray-cast pictures of level sets and PNG files.
# Linked by the `ffd demo` command only; not part of the solids or io libraries.
add_library(ffd_demo STATIC
  src/handset.cpp
  src/render.cpp
  src/png.cpp
)
target_include_directories(ffd_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_demo PUBLIC ffd_solids_implicit ffd_solids_levelset PRIVATE ffd_io_core OpenVDB::openvdb PNG::PNG)
