// Validation of implicit primitives and the names of primitives and operations (primitives.hpp).
#include "primitives.hpp"

#include <string>

namespace ffd::solids {

using kernel::InvalidArgument;

namespace detail {

namespace {

void require_positive(double v, const char* what) {
  if (!std::isfinite(v) || !(v > 0.0)) throw InvalidArgument(std::string("implicit shape: ") + what + " must be a positive finite number");
}

/// Half extents of the primitive's local AABB (centred at the local origin).

}  // namespace

void validate_primitive(const ImplicitInstruction& in) {
  const auto& q = in.params;
  for (double v : q)
    if (!std::isfinite(v)) throw InvalidArgument("implicit shape: non-finite primitive parameter");
  switch (in.primitive) {
    case ImplicitPrimitive::Sphere: require_positive(q[0], "sphere radius"); break;
    case ImplicitPrimitive::Box:
      require_positive(q[0], "box half extent");
      require_positive(q[1], "box half extent");
      require_positive(q[2], "box half extent");
      break;
    case ImplicitPrimitive::RoundedBox:
      require_positive(q[0], "rounded box half extent");
      require_positive(q[1], "rounded box half extent");
      require_positive(q[2], "rounded box half extent");
      require_positive(q[3], "rounded box edge radius");
      if (q[3] > std::min({q[0], q[1], q[2]}))
        throw InvalidArgument("implicit shape: rounded box edge radius exceeds the smallest half extent");
      break;
    case ImplicitPrimitive::Superellipsoid:
      require_positive(q[0], "superellipsoid radius");
      require_positive(q[1], "superellipsoid radius");
      require_positive(q[2], "superellipsoid radius");
      if (!(q[3] >= 1.0) || q[3] > 1000.0)
        throw InvalidArgument("implicit shape: superellipsoid exponent must be in [1, 1000]");
      break;
    case ImplicitPrimitive::Cylinder:
      require_positive(q[0], "cylinder radius");
      require_positive(q[1], "cylinder half height");
      break;
    case ImplicitPrimitive::Capsule:
      require_positive(q[0], "capsule radius");
      require_positive(q[1], "capsule half length");
      break;
    case ImplicitPrimitive::Torus:
      require_positive(q[0], "torus major radius");
      require_positive(q[1], "torus minor radius");
      if (q[1] >= q[0]) throw InvalidArgument("implicit shape: torus minor radius must be smaller than the major radius");
      break;
  }
}

ImplicitInstruction primitive(ImplicitPrimitive p, std::array<double, 4> params) {
  ImplicitInstruction in;
  in.code = ImplicitInstruction::Code::Primitive;
  in.primitive = p;
  in.params = params;
  validate_primitive(in);
  return in;
}

}  // namespace detail

std::string_view to_string(ImplicitPrimitive p) {
  switch (p) {
    case ImplicitPrimitive::Sphere: return "sphere";
    case ImplicitPrimitive::Box: return "box";
    case ImplicitPrimitive::RoundedBox: return "rounded_box";
    case ImplicitPrimitive::Superellipsoid: return "superellipsoid";
    case ImplicitPrimitive::Cylinder: return "cylinder";
    case ImplicitPrimitive::Capsule: return "capsule";
    case ImplicitPrimitive::Torus: return "torus";
  }
  return "sphere";
}

std::string_view to_string(CsgOperation op) {
  switch (op) {
    case CsgOperation::Union: return "union";
    case CsgOperation::Intersection: return "intersection";
    case CsgOperation::Difference: return "difference";
  }
  return "union";
}

}  // namespace ffd::solids
