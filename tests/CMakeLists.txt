# The tests mirror the source tree (tests/kernel, tests/solids/<kind>, tests/io/<kind>, tests/cli, tests/demo).
# Each binary groups the folders that share its dependencies; every optimised path is checked against the naive
# references in tests/support (built from the top-level CMakeLists.txt, shared with the benchmarks).
# Catch2 v2: one main TU compiled once, linked into every test binary.
add_library(ffd_catch_main OBJECT main.cpp)
target_link_libraries(ffd_catch_main PUBLIC Catch2::Catch2)

# ffd_add_test(name SOURCES... LIBS ...)
function(ffd_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  list(TRANSFORM T_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  # CTest splits a discovered test name at ';', so a case named with one never runs and passes silently.
  foreach(src ${T_SOURCES})
    file(STRINGS ${src} bad REGEX "TEST_CASE\\(\"[^\"]*;")
    if(bad)
      message(FATAL_ERROR "${src}: a TEST_CASE name contains ';', which CTest splits (the case would never run): "
                          "use ',' instead")
    endif()
  endforeach()
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:ffd_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ffd_test_support ${T_LIBS})
  target_compile_definitions(${name} PRIVATE FFD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             FFD_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # The instrumented builds compile fewer SIMD targets (CMakeLists.txt): simd_test.cpp checks the list accordingly.
  if(FFD_HWY_EXTRA_DISABLED)
    target_compile_definitions(${name} PRIVATE FFD_SIMD_FEWER_TARGETS)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600)
endfunction()

# A ThreadSanitizer build has one test binary of its own: the multi-threaded paths only (tests/tsan/tests.cmake).
if(FFD_TSAN)
  include(${CMAKE_CURRENT_SOURCE_DIR}/tsan/tests.cmake)
  return()
endif()

# The kernel: pure math.
ffd_add_test(ffd_test_kernel
  SOURCES kernel/bernstein_test.cpp kernel/lattice_test.cpp kernel/certificate_test.cpp
          kernel/certificate_family_test.cpp kernel/inverse_test.cpp kernel/stack_test.cpp
          kernel/edge_cases_test.cpp kernel/simd_test.cpp kernel/stage_test.cpp kernel/procedural_test.cpp
          kernel/edit_test.cpp kernel/blend_test.cpp kernel/skin_test.cpp
          kernel/shape_by_example_test.cpp
  LIBS ffd_kernel)

# The readers and writers that need no CGAL or OpenVDB (run under the sanitizers in CI).
ffd_add_test(ffd_test_io
  SOURCES io/json/positioned_test.cpp io/stack/file_test.cpp io/stack/procedural_test.cpp io/stack/blend_test.cpp
          io/stack/skin_test.cpp io/stack/shape_by_example_test.cpp io/text/points_test.cpp
  LIBS ffd_io_json ffd_io_stack ffd_io_text nlohmann_json::nlohmann_json)

# The two binaries of the sanitizer part of CI (scripts/reliability.sh) as one goal: make builds the goals of one
# command line one after another, each ending on one core, while one goal lets the io libraries fill the second core
# during the kernel's build.
add_custom_target(ffd_sanitizer_tests)
add_dependencies(ffd_sanitizer_tests ffd_test_kernel ffd_test_io)

# Mesh solids and mesh files; the mesh commands end to end.
ffd_add_test(ffd_test_mesh
  SOURCES solids/mesh/quadrature_test.cpp solids/mesh/mass_test.cpp solids/mesh/procedural_mass_test.cpp
          solids/mesh/edit_test.cpp solids/mesh/blend_mass_test.cpp solids/mesh/skin_mass_test.cpp
          solids/mesh/classify_test.cpp
          solids/mesh/warp_test.cpp solids/mesh/warp_local_test.cpp solids/mesh/edge_cases_test.cpp
          solids/mesh/triangulate_test.cpp io/mesh/read_test.cpp io/mesh/sniff_test.cpp io/mesh/read_amf_test.cpp
          io/mesh/fuzz_regressions_test.cpp
          cli/mesh_test.cpp cli/edit_test.cpp cli/report_schema_test.cpp cli/words_test.cpp cli/elbow_fix_test.cpp
  LIBS ffd_io ffd_solids nlohmann_json::nlohmann_json)

# Implicit and level-set solids and files, progress, the demo.
ffd_add_test(ffd_test_volume
  SOURCES solids/implicit/solid_test.cpp io/implicit/file_test.cpp solids/levelset/level_set_test.cpp
          io/levelset/file_test.cpp solids/levelset/progress_test.cpp demo/handset_test.cpp
  LIBS ffd_io ffd_solids ffd_demo OpenVDB::openvdb nlohmann_json::nlohmann_json)

# The program end to end: the kernel commands, and the malformed-input corpus (tests/data/bad; OpenVDB writes the
# level-set cases of the wrong kind at test time).
ffd_add_test(ffd_test_cli
  SOURCES cli/kernel_test.cpp
  LIBS ffd_io_stack ffd_io_text nlohmann_json::nlohmann_json)
ffd_add_test(ffd_test_bad_input
  SOURCES cli/bad_input_test.cpp
  LIBS OpenVDB::openvdb nlohmann_json::nlohmann_json)
# The CLI cases run the built program.
foreach(t ffd_test_mesh ffd_test_volume ffd_test_cli ffd_test_bad_input)
  add_dependencies(${t} ffd)
endforeach()

# The Python module (python/): the interpreter's unittest on the built module, against the program's --json output
# and a NumPy evaluation of the map; and the FreeCAD macro under freecadcmd (skipped, exit 77, without FreeCAD).
if(TARGET ffd_python)
  add_test(NAME python:module COMMAND ${FFD_PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python -v)
  set_tests_properties(python:module PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${FFD_PYTHON_DIR};FFD_BIN=$<TARGET_FILE:ffd>;FFD_TEST_DATA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_test(NAME freecad:macro COMMAND ${FFD_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/freecad/run_macro_test.py)
  set_tests_properties(freecad:macro PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 ENVIRONMENT
    "FFD_PYTHON_DIR=${FFD_PYTHON_DIR};FFD_MACRO=${CMAKE_SOURCE_DIR}/integrations/freecad/FFDWarp.FCMacro")
endif()

# The installed package and the examples (docs/install.md). The consumer links the exported static libraries with
# its own flags, so it runs only in the uninstrumented builds; the OpenSCAD workflow exits 77 (skipped) without
# openscad.
if(NOT (FFD_SANITIZE OR FFD_FUZZ))
  include(GNUInstallDirs)
  add_test(NAME install:consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CXX_COMPILER} "${CMAKE_GENERATOR}" ${CMAKE_INSTALL_LIBDIR})
  set_tests_properties(install:consumer PROPERTIES TIMEOUT 600)
endif()
add_test(NAME examples:openscad
         COMMAND bash ${PROJECT_SOURCE_DIR}/examples/openscad/run.sh --ffd $<TARGET_FILE:ffd>
                 --out ${CMAKE_BINARY_DIR}/test-tmp/examples/openscad)
set_tests_properties(examples:openscad PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
