// Implicit shapes: rigid placement and construction and validation of the flat post-order program (CSG without a
// pointer tree, so any depth is built, copied and destroyed without recursion).
#include "primitives.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ffd::solids {

using kernel::InvalidArgument;
using detail::eval_primitive;
using detail::kPi;
using detail::primitive;
using detail::primitive_half_extents;
using detail::superellipsoid_lipschitz_divisor;
using detail::validate_primitive;

// ---------------------------------------------------------------------------------------------- placement

RigidTransform::RigidTransform(const Mat3& r, const Vec3& t) : rotation(r), translation(t) {
  constexpr double kRotationTolerance = 1e-9;  // orthonormality of a rotation typed as decimals or built from angles
  if (!r.allFinite() || !t.allFinite()) throw InvalidArgument("rigid transform: non-finite value");
  if ((r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() > kRotationTolerance ||
      std::abs(r.determinant() - 1.0) > kRotationTolerance)
    throw InvalidArgument("rigid transform: the matrix is not a rotation (orthonormal, det +1)");
}

RigidTransform RigidTransform::rotate(const Vec3& axis, double degrees) {
  // stableNorm: an axis such as (6, 1, 1e308) or (1e-200, 0, 0) is a direction all the same; the plain norm
  // overflows or underflows its squares.
  const double length = axis.allFinite() ? axis.stableNorm() : 0.0;
  if (!(length > 0.0) || !std::isfinite(length) || !std::isfinite(degrees))
    throw InvalidArgument("rigid transform: rotation axis must be finite and non-zero, angle finite");
  const Mat3 r = Eigen::AngleAxisd(degrees * kPi / 180.0, axis / length).toRotationMatrix();
  return RigidTransform(r, Vec3::Zero());
}

RigidTransform RigidTransform::operator*(const RigidTransform& inner) const {
  RigidTransform out;
  out.rotation = rotation * inner.rotation;
  out.translation = rotation * inner.translation + translation;
  return out;
}

// ---------------------------------------------------------------------------------------------- shapes

ImplicitShape ImplicitShape::sphere(double radius) {
  ImplicitShape s;
  s.program_.push_back(primitive(ImplicitPrimitive::Sphere, {radius, 0, 0, 0}));
  return s;
}
ImplicitShape ImplicitShape::box(const Vec3& h) {
  ImplicitShape s;
  s.program_.push_back(primitive(ImplicitPrimitive::Box, {h.x(), h.y(), h.z(), 0}));
  return s;
}
ImplicitShape ImplicitShape::rounded_box(const Vec3& h, double r) {
  ImplicitShape s;
  s.program_.push_back(primitive(ImplicitPrimitive::RoundedBox, {h.x(), h.y(), h.z(), r}));
  return s;
}
ImplicitShape ImplicitShape::superellipsoid(const Vec3& radii, double e) {
  ImplicitShape s;
  s.program_.push_back(primitive(ImplicitPrimitive::Superellipsoid, {radii.x(), radii.y(), radii.z(), e}));
  return s;
}
ImplicitShape ImplicitShape::cylinder(double radius, double half_height) {
  ImplicitShape s;
  s.program_.push_back(primitive(ImplicitPrimitive::Cylinder, {radius, half_height, 0, 0}));
  return s;
}
ImplicitShape ImplicitShape::capsule(double radius, double half_length) {
  ImplicitShape s;
  s.program_.push_back(primitive(ImplicitPrimitive::Capsule, {radius, half_length, 0, 0}));
  return s;
}
ImplicitShape ImplicitShape::torus(double major, double minor) {
  ImplicitShape s;
  s.program_.push_back(primitive(ImplicitPrimitive::Torus, {major, minor, 0, 0}));
  return s;
}

ImplicitShape ImplicitShape::combine(CsgOperation op, std::vector<ImplicitShape> operands) {
  if (operands.empty()) throw InvalidArgument("implicit shape: a CSG operation needs at least one operand");
  for (const auto& o : operands)
    if (o.program_.empty()) throw InvalidArgument("implicit shape: empty CSG operand");
  if (operands.size() == 1) return std::move(operands.front());
  ImplicitShape s = std::move(operands.front());
  for (std::size_t i = 1; i < operands.size(); ++i)
    s.program_.insert(s.program_.end(), operands[i].program_.begin(), operands[i].program_.end());
  ImplicitInstruction in;
  in.code = ImplicitInstruction::Code::Operation;
  in.operation = op;
  in.arity = static_cast<std::uint32_t>(operands.size());
  s.program_.push_back(in);
  return s;
}

namespace {
// True when program_[0] is a PushPlacement whose matching PopPlacement is the last instruction.
bool wholly_placed(const std::vector<ImplicitInstruction>& p) {
  if (p.size() < 3 || p.front().code != ImplicitInstruction::Code::PushPlacement ||
      p.back().code != ImplicitInstruction::Code::PopPlacement)
    return false;
  long open = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i].code == ImplicitInstruction::Code::PushPlacement) ++open;
    if (p[i].code == ImplicitInstruction::Code::PopPlacement && --open == 0) return i + 1 == p.size();
  }
  return false;
}
}  // namespace

ImplicitShape ImplicitShape::placed(const RigidTransform& t) const& {
  ImplicitShape copy = *this;
  return std::move(copy).placed(t);
}

ImplicitShape ImplicitShape::placed(const RigidTransform& t) && {
  if (program_.empty()) throw InvalidArgument("implicit shape: cannot place an empty shape");
  if (t.is_identity()) return std::move(*this);
  if (wholly_placed(program_)) {
    program_.front().placement = t * program_.front().placement;
    return std::move(*this);
  }
  ImplicitInstruction push;
  push.code = ImplicitInstruction::Code::PushPlacement;
  push.placement = t;
  ImplicitInstruction pop;
  pop.code = ImplicitInstruction::Code::PopPlacement;
  program_.insert(program_.begin(), push);
  program_.push_back(pop);
  return std::move(*this);
}

std::size_t ImplicitShape::primitive_count() const {
  return static_cast<std::size_t>(std::count_if(program_.begin(), program_.end(), [](const ImplicitInstruction& in) {
    return in.code == ImplicitInstruction::Code::Primitive;
  }));
}

std::size_t ImplicitShape::depth() const {
  std::vector<std::size_t> d;
  for (const auto& in : program_) {
    switch (in.code) {
      case ImplicitInstruction::Code::Primitive: d.push_back(1); break;
      case ImplicitInstruction::Code::Operation: {
        std::size_t m = 0;
        for (std::uint32_t i = 0; i < in.arity; ++i) {
          m = std::max(m, d.back());
          d.pop_back();
        }
        d.push_back(m + 1);
        break;
      }
      case ImplicitInstruction::Code::PushPlacement: break;
      case ImplicitInstruction::Code::PopPlacement: d.back() += 1; break;
    }
  }
  return d.empty() ? 0 : d.back();
}

ImplicitShape ImplicitShape::from_program(std::vector<ImplicitInstruction> program) {
  std::size_t height = 0;
  std::vector<std::size_t> push_heights;
  for (std::size_t i = 0; i < program.size(); ++i) {
    const auto& in = program[i];
    const std::string where = "implicit program instruction " + std::to_string(i) + ": ";
    switch (in.code) {
      case ImplicitInstruction::Code::Primitive:
        validate_primitive(in);
        ++height;
        break;
      case ImplicitInstruction::Code::Operation:
        if (in.arity == 0) throw InvalidArgument(where + "operation with no operands");
        if (height < in.arity + (push_heights.empty() ? 0 : push_heights.back()))
          throw InvalidArgument(where + "operation has fewer operands than its arity");
        height -= in.arity - 1;
        break;
      case ImplicitInstruction::Code::PushPlacement:
        RigidTransform(in.placement.rotation, in.placement.translation);  // validates
        push_heights.push_back(height);
        break;
      case ImplicitInstruction::Code::PopPlacement:
        if (push_heights.empty()) throw InvalidArgument(where + "placement end without a start");
        if (height != push_heights.back() + 1) throw InvalidArgument(where + "a placement must enclose exactly one shape");
        push_heights.pop_back();
        break;
    }
  }
  if (!push_heights.empty()) throw InvalidArgument("implicit program: unterminated placement");
  if (height != 1) throw InvalidArgument("implicit program: does not describe exactly one shape");
  ImplicitShape s;
  s.program_ = std::move(program);
  return s;
}

}  // namespace ffd::solids
