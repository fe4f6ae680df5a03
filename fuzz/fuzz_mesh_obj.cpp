// libFuzzer target: .obj mesh files through the loading path of `ffd mass` (see fuzz_mesh.hpp).
#include "fuzz_mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ffd::fuzz::run_mesh_input(".obj", data, size);
}
