#include "report/json.hpp"

#include "common.hpp"

namespace ffd::cli {

std::string point_text(const kernel::Vec3& p) {
  return "(" + format_double(p.x()) + ", " + format_double(p.y()) + ", " + format_double(p.z()) + ")";
}

}  // namespace ffd::cli
