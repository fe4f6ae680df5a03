// libFuzzer target: implicit-solid JSON (io::parse_implicit, the body of io::read_implicit). The reader may
// refuse input only with ParseError; an accepted shape must survive the writer (which may refuse only a tree
// deeper than kImplicitMaxWriteDepth) and read back with the same primitives, and its function must evaluate.
// (The text itself is not compared: a rotation is written as axis and degrees recovered from its matrix,
// which moves the last digit on a second round trip.)
#include "fuzz_support.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/implicit/file.hpp"
#include "ffd/kernel/types.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ffd::solids::ImplicitShape shape = ffd::solids::ImplicitShape::sphere(1.0);
  try {
    shape = ffd::io::parse_implicit(text, "<fuzz>");
  } catch (const ffd::io::ParseError&) {
    return 0;
  }
  std::string written;
  try {
    written = ffd::io::implicit_to_json(shape);
  } catch (const ffd::kernel::InvalidArgument&) {
    if (shape.depth() <= ffd::io::kImplicitMaxWriteDepth) std::abort();
    return 0;
  }
  const ffd::solids::ImplicitShape again = ffd::io::parse_implicit(written, "<fuzz round trip>");
  if (again.primitive_count() != shape.primitive_count() || again.depth() != shape.depth()) std::abort();
  const ffd::solids::ImplicitFunction f(shape);
  const ffd::kernel::Box3& b = f.bounds();
  if (!b.empty()) (void)f.value(0.5 * (b.lo + b.hi));
  return 0;
}
