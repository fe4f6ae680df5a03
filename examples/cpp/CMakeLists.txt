# A program that uses the installed ffd package (docs/install.md): load a stack, certify it for a mesh, warp the
# mesh and print the exact volume of the deformed solid.
#   cmake --install build --prefix /opt/ffd
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/opt/ffd && cmake --build build-example
#   build-example/warp_volume stack.json part.stl [warped.stl]
cmake_minimum_required(VERSION 3.20)
project(ffd_example_cpp LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(ffd 0.1 REQUIRED)

add_executable(warp_volume warp_volume.cpp)
target_link_libraries(warp_volume PRIVATE ffd::io ffd::solids ffd::kernel)
