# The skin stage: two rigid bones blended by an axis weight field (LBS or DQS); its certificate needs the solid.
target_sources(ffd_kernel PRIVATE src/skin.cpp src/certificate.cpp)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
