# The bend stage (Barr 1984): the axis line bends toward `toward` keeping its length; its certificate needs the solid.
target_sources(ffd_kernel PRIVATE src/bend.cpp src/certificate.cpp)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
