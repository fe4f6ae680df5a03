// libFuzzer target: stack JSON (io::parse_stack, the body of io::read_stack). The reader may refuse input
// only with ParseError; an accepted stack must survive the writer and read back to the same stages, and its
// map must be defined at the centre of every stage's box.
#include "fuzz_support.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ffd::kernel::DeformationStack stack;
  try {
    stack = ffd::io::parse_stack(text, "<fuzz>");
  } catch (const ffd::io::ParseError&) {
    return 0;
  }
  // Round trip: what the reader accepted, the writer writes and the reader accepts again, unchanged.
  const std::string written = ffd::io::stack_to_json(stack);
  const ffd::kernel::DeformationStack again = ffd::io::parse_stack(written, "<fuzz round trip>");
  if (again.size() != stack.size() || ffd::io::stack_to_json(again) != written) std::abort();
  for (std::size_t i = 0; i < stack.size(); ++i) {
    const ffd::kernel::Frame region = stack.stage(i).region();
    (void)stack.map(region.to_world(ffd::kernel::Vec3::Constant(0.5)));
  }
  return 0;
}
