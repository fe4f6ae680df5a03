// libFuzzer target: .amf mesh files through the loading path of `ffd mass` (see fuzz_mesh.hpp): the format
// sniffer, expat and the AMF reader (io/mesh/src/read_amf.cpp), the repair. Mutations that turn the bytes into
// another format reach that format's reader too, as a misnamed file would.
#include "fuzz_mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ffd::fuzz::run_mesh_input(".amf", data, size);
}
