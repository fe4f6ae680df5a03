// libFuzzer target: points files and pairs files (io::read_points and io::read_point_pairs from a stream, the path
// overloads' bodies) on the same bytes. The readers may refuse input only with ParseError, every value they return
// must be finite, and each pair has the line it came from.
#include "fuzz_support.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/text/points.hpp"

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const ffd::kernel::PointsN3<double> p = ffd::io::read_points(in, "<fuzz>");
    if (!p.allFinite()) std::abort();
  } catch (const ffd::io::ParseError&) {
  }
  std::istringstream in2(std::string(reinterpret_cast<const char*>(data), size));
  try {
    std::vector<long> lines;
    const ffd::io::PointPairs p = ffd::io::read_point_pairs(in2, "<fuzz>", &lines);
    if (!p.allFinite() || lines.size() != static_cast<std::size_t>(p.rows())) std::abort();
  } catch (const ffd::io::ParseError&) {
  }
  return 0;
}
