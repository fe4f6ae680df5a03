# `cmake --install`: the `ffd` program, the static libraries, their public headers and the CMake package
# `find_package(ffd)` (docs/install.md). Included once from the top-level CMakeLists.txt after every library exists.
#
# Exported, with the namespace ffd:: and the folder path as name (ffd_solids_mesh -> ffd::solids_mesh):
#   ffd::kernel, ffd::solids (solids_core, solids_mesh, solids_implicit, solids_levelset), ffd::io (io_core, io_json,
#   io_stack, io_text, io_implicit, io_levelset, io_mesh, io_solid) and the program ffd::ffd.
# ffd_solids_mesh_math is an OBJECT library whose objects are compiled into libffd_solids_mesh.a: it is in no link
# interface and is not exported. The demo library is the program's alone and is not installed.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(FFD_EXPORTED_LIBRARIES
  ffd_kernel
  ffd_solids_core ffd_solids_mesh ffd_solids_implicit ffd_solids_levelset ffd_solids
  ffd_io_core ffd_io_json ffd_io_stack ffd_io_text ffd_io_implicit ffd_io_levelset ffd_io_mesh ffd_io_solid ffd_io)
set(FFD_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/ffd" CACHE STRING
    "Where the CMake package (ffdConfig.cmake) is installed, relative to the prefix")

# Public include directories: $<BUILD_INTERFACE:folder/include> in the build, $<INSTALL_INTERFACE:include> once
# installed. The folders written with a bare path (a stage folder's one line, kernel/stages/<type>/CMakeLists.txt)
# are wrapped here, so a new stage type needs nothing more; every folder found is installed below.
set(ffd_header_dirs "")
foreach(target IN LISTS FFD_EXPORTED_LIBRARIES)
  string(REGEX REPLACE "^ffd_" "" export_name ${target})
  set_property(TARGET ${target} PROPERTY EXPORT_NAME ${export_name})
  # The same names in the build tree, so code written against the package also builds inside it.
  add_library(ffd::${export_name} ALIAS ${target})
  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT dirs)  # the aggregates ffd_solids and ffd_io
    continue()
  endif()
  set(wrapped "")
  foreach(dir IN LISTS dirs)
    set(ffd_in_source OFF)
    set(ffd_in_binary OFF)
    if(IS_ABSOLUTE "${dir}")
      cmake_path(IS_PREFIX PROJECT_SOURCE_DIR "${dir}" NORMALIZE ffd_in_source)
      cmake_path(IS_PREFIX PROJECT_BINARY_DIR "${dir}" NORMALIZE ffd_in_binary)
    endif()
    if(dir MATCHES "^\\$<BUILD_INTERFACE:(.*)>$")
      list(APPEND ffd_header_dirs "${CMAKE_MATCH_1}")
      list(APPEND wrapped "${dir}")
    elseif(dir MATCHES "^\\$<INSTALL_INTERFACE:")
      # added once below
    elseif(IS_ABSOLUTE "${dir}" AND (ffd_in_source OR ffd_in_binary))
      list(APPEND ffd_header_dirs "${dir}")
      list(APPEND wrapped "$<BUILD_INTERFACE:${dir}>")
    else()
      list(APPEND wrapped "${dir}")
    endif()
  endforeach()
  list(REMOVE_DUPLICATES wrapped)
  list(APPEND wrapped "$<INSTALL_INTERFACE:include>")
  set_property(TARGET ${target} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${wrapped}")
endforeach()
list(REMOVE_DUPLICATES ffd_header_dirs)
set_property(TARGET ffd PROPERTY EXPORT_NAME ffd)

install(TARGETS ${FFD_EXPORTED_LIBRARIES} ffd EXPORT ffdTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Each folder's include/ tree holds only ffd/<folder path>/*.hpp, so they merge into one include/ffd/ without clashes.
foreach(dir IN LISTS ffd_header_dirs)
  install(DIRECTORY "${dir}/" DESTINATION include FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()
install(EXPORT ffdTargets NAMESPACE ffd:: DESTINATION ${FFD_INSTALL_CMAKEDIR} FILE ffdTargets.cmake)

# What the config file needs to find the same dependencies the build found (find_dependency, docs/install.md).
if(TARGET ffd::lib3mf)
  set(FFD_PACKAGE_HAVE_3MF ON)
else()
  set(FFD_PACKAGE_HAVE_3MF OFF)
endif()
set(FFD_PACKAGE_OPENVDB_MODULE_DIR "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/ffdConfig.cmake.in ${PROJECT_BINARY_DIR}/ffdConfig.cmake
                              INSTALL_DESTINATION ${FFD_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ffdConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ffdConfig.cmake ${PROJECT_BINARY_DIR}/ffdConfigVersion.cmake
        DESTINATION ${FFD_INSTALL_CMAKEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")

# `cpack -G DEB` in the build directory: the same install rules under /usr, as one Debian package that depends on the
# development packages its headers and static libraries need (docs/install.md).
set(CPACK_PACKAGE_NAME ffd)
set(CPACK_PACKAGE_VENDOR "ffd")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Certified free-form deformation of solids: the ffd program and C++ libraries")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "ffd developers <ffd@localhost>")
set(CPACK_DEBIAN_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libeigen3-dev, libtbb-dev, libcgal-dev, libgmp-dev, libmpfr-dev, libopenvdb-dev, libboost-iostreams-dev, nlohmann-json3-dev, libhwy-dev, libexpat1-dev, lib3mf-dev")
include(CPack)
