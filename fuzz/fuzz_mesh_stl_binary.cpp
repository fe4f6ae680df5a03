// libFuzzer target: binary STL whose triangle count always agrees with the length (see fuzz_mesh.hpp), so
// the mutations exercise the binary reader, the repair and the mass properties rather than the size check.
#include "fuzz_mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ffd::fuzz::run_binary_stl_input(data, size);
}
