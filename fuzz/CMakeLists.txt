# libFuzzer targets (clang only, FFD_FUZZ=ON): one executable per reader, output in <build>/fuzz/.
# The top-level CMakeLists instruments every library with -fsanitize=fuzzer-no-link,address,undefined; here
# each target adds libFuzzer's main and links only the io library of its reader. scripts/fuzz.sh runs them.
function(ffd_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(ffd_fuzzers ${name})
endfunction()

add_custom_target(ffd_fuzzers)
ffd_add_fuzzer(fuzz_stack_json LIBS ffd_io_stack)
ffd_add_fuzzer(fuzz_points LIBS ffd_io_text)
ffd_add_fuzzer(fuzz_implicit_json LIBS ffd_io_implicit)
foreach(t stl stl_binary off obj ply amf)
  ffd_add_fuzzer(fuzz_mesh_${t} LIBS ffd_io_mesh)
endforeach()

# CGAL's OFF scanner casts face indices read as doubles to size_t (see ubsan.supp): in the TU that
# instantiates CGAL's readers that one check is recoverable, so the suppression file can silence it there.
set_property(TARGET ffd_io_mesh APPEND PROPERTY COMPILE_OPTIONS -fsanitize-recover=float-cast-overflow)
