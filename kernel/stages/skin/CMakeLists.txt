# The skin stage: rigid bones blended by an axis or a lattice weight field (LBS or DQS); its certificate needs the solid.
target_sources(ffd_kernel PRIVATE src/skin.cpp src/certificate.cpp src/skin_lattice.cpp src/skin_lattice_certificate.cpp)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
