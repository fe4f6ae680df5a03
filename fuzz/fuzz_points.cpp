// libFuzzer target: points files (io::read_points from a stream, the path overload's body). The reader may
// refuse input only with ParseError, and every point it returns must be finite.
#include "fuzz_support.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/text/points.hpp"

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const ffd::kernel::PointsN3<double> p = ffd::io::read_points(in, "<fuzz>");
    if (!p.allFinite()) std::abort();
  } catch (const ffd::io::ParseError&) {
  }
  return 0;
}
