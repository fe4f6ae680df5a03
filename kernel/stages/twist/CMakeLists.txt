# The twist stage (Barr 1984): each plane across the axis rotates about it by the profile's share of the angle.
target_sources(ffd_kernel PRIVATE src/twist.cpp)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
