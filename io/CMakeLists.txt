# ffd_io: files. Stacks (JSON), points, meshes (CGAL IO), level sets (OpenVDB IO), implicit descriptions.
add_library(ffd_io_core STATIC
  src/errors.cpp
  src/atomic_file.cpp
)
target_include_directories(ffd_io_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_io_core PUBLIC ffd_solids_core)

include(${CMAKE_CURRENT_SOURCE_DIR}/stack.cmake)     # ffd_io_stack (nlohmann_json), points files
include(${CMAKE_CURRENT_SOURCE_DIR}/mesh.cmake)      # ffd_io_mesh (CGAL IO)
include(${CMAKE_CURRENT_SOURCE_DIR}/volume.cmake)    # ffd_io_vdb, implicit JSON

# load_solid: the dispatcher over every kind of solid file.
add_library(ffd_io_solid STATIC src/solid_file.cpp)
target_link_libraries(ffd_io_solid PUBLIC ffd_io_core ${FFD_IO_PARTS} ffd_solids)
foreach(kind MESH VDB IMPLICIT)
  string(TOLOWER ${kind} k)
  if(TARGET ffd_io_${k})
    target_compile_definitions(ffd_io_solid PRIVATE FFD_IO_HAS_${kind})
  endif()
endforeach()

add_library(ffd_io INTERFACE)
target_link_libraries(ffd_io INTERFACE ffd_io_solid ffd_io_core ${FFD_IO_PARTS} ffd_solids)
