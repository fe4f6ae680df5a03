# The taper stage (Barr 1984): the cross-section scales about the axis line by the profile's share of the scale.
target_sources(ffd_kernel PRIVATE src/taper.cpp)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
