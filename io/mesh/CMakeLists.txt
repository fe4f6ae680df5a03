# ffd_io_mesh: mesh files. read.cpp is the CGAL translation unit (CGAL polygon-soup readers); the writers, the
# format sniffer (sniff.cpp) and our own grammar checks (syntax.cpp, the entry point; syntax/, one file per grammar)
# need no CGAL. read_amf.cpp is the one that includes expat (Debian: libexpat1-dev), linked privately.
add_library(ffd_io_mesh STATIC
  src/read.cpp
  src/sniff.cpp
  src/syntax.cpp
  src/syntax/stl.cpp
  src/syntax/off.cpp
  src/syntax/obj.cpp
  src/syntax/ply.cpp
  src/write.cpp
  src/read_3mf.cpp
  src/read_amf.cpp
)
target_include_directories(ffd_io_mesh PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_io_mesh PUBLIC ffd_io_core ffd_solids_mesh PRIVATE CGAL::CGAL EXPAT::EXPAT)
# 3MF through CGAL's reader needs lib3mf 1.8 (Debian: lib3mf-dev; no CMake config, and its pkg-config file
# names libzip as a public dependency it does not need). Without it the build still works and refuses .3mf
# files with a message saying so.
find_path(FFD_LIB3MF_INCLUDE_DIR Model/COM/NMR_DLLInterfaces.h PATH_SUFFIXES lib3mf)
find_library(FFD_LIB3MF_LIBRARY NAMES 3MF lib3MF)
if(FFD_LIB3MF_INCLUDE_DIR AND FFD_LIB3MF_LIBRARY)
  target_compile_definitions(ffd_io_mesh PRIVATE FFD_HAVE_3MF)
  # An imported target rather than the path, so that the installed package (cmake/ffdConfig.cmake.in) finds the
  # library on the consumer's machine by the same name instead of carrying this machine's path.
  add_library(ffd::lib3mf UNKNOWN IMPORTED GLOBAL)
  set_target_properties(ffd::lib3mf PROPERTIES IMPORTED_LOCATION "${FFD_LIB3MF_LIBRARY}"
                                               INTERFACE_INCLUDE_DIRECTORIES "${FFD_LIB3MF_INCLUDE_DIR}")
  target_link_libraries(ffd_io_mesh PRIVATE ffd::lib3mf)
  message(STATUS "ffd: 3MF reading with ${FFD_LIB3MF_LIBRARY}")
else()
  message(STATUS "ffd: lib3mf not found, .3mf files will be refused")
endif()

