# bench_solids: one binary, sources per area (mesh.cmake, volume.cmake append to FFD_BENCH_SOLIDS_SOURCES
# and FFD_BENCH_SOLIDS_LIBS, paths relative to this folder).
set(FFD_BENCH_SOLIDS_SOURCES "")
set(FFD_BENCH_SOLIDS_LIBS "")
include(${CMAKE_CURRENT_LIST_DIR}/mesh.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/volume.cmake)
if(FFD_BENCH_SOLIDS_SOURCES)
  list(TRANSFORM FFD_BENCH_SOLIDS_SOURCES PREPEND ${CMAKE_CURRENT_LIST_DIR}/)
  ffd_add_benchmark(bench_solids SOURCES ${FFD_BENCH_SOLIDS_SOURCES} LIBS ${FFD_BENCH_SOLIDS_LIBS})
endif()
