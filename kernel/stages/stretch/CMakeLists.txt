# The stretch stage: the slab lengthens along the axis by a factor, optionally keeping the volume; the tail moves.
target_sources(ffd_kernel PRIVATE src/stretch.cpp)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
