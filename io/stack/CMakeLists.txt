add_library(ffd_io_stack STATIC
  src/file.cpp
  src/codecs.cpp
  src/lattice_fields.cpp
  src/bernstein_codec.cpp
  src/axial_fields.cpp
  src/twist_codec.cpp
  src/taper_codec.cpp
  src/bend_codec.cpp
  src/stretch_codec.cpp
  src/blend_codec.cpp
  src/skin_codec.cpp
  src/shape_by_example_codec.cpp
)
target_include_directories(ffd_io_stack PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_io_stack PUBLIC ffd_io_core ffd_kernel PRIVATE ffd_io_json)
