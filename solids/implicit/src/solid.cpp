// Implicit shapes: construction and validation of the post-order program, iterative evaluation (an explicit
// value stack and point stack, so CSG depth never touches the call stack), bounds, classification directly
// and through a deformation stack (phi(F^-1(y)), docs/design.md §4), and surface samples.
//
// Primitive distances follow the usual exact formulas (e.g. box: |max(q,0)| + min(max_i q_i, 0) with
// q = |p| - b). The superellipsoid uses N(p) = ||(x/a, y/b, z/c)||_e; since ||v||_e <= C_e ||v||_2 with
// C_e = max(1, 3^(1/e - 1/2)) for e >= 1, phi = min(a,b,c) (N - 1) / C_e is 1-Lipschitz.
#include "ffd/solids/implicit/solid.hpp"

#include "ffd/solids/core/pullback.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ffd::solids {

using kernel::InvalidArgument;

namespace {

constexpr double kPi = 3.14159265358979323846;

void require_positive(double v, const char* what) {
  if (!std::isfinite(v) || !(v > 0.0)) throw InvalidArgument(std::string("implicit shape: ") + what + " must be a positive finite number");
}

double superellipsoid_lipschitz_divisor(double e) { return std::max(1.0, std::pow(3.0, 1.0 / e - 0.5)); }

double eval_primitive(const ImplicitInstruction& in, const Vec3& p) {
  const auto& q = in.params;
  switch (in.primitive) {
    case ImplicitPrimitive::Sphere:
      return p.norm() - q[0];
    case ImplicitPrimitive::Box:
    case ImplicitPrimitive::RoundedBox: {
      const double r = in.primitive == ImplicitPrimitive::RoundedBox ? q[3] : 0.0;
      const Vec3 d = p.cwiseAbs() - Vec3(q[0] - r, q[1] - r, q[2] - r);
      return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0) - r;
    }
    case ImplicitPrimitive::Superellipsoid: {
      const double e = q[3];
      const Vec3 v(std::abs(p.x()) / q[0], std::abs(p.y()) / q[1], std::abs(p.z()) / q[2]);
      const double m = v.maxCoeff();
      double n = 0.0;
      if (m > 0.0) {
        // Scaled by the largest component so large exponents neither overflow nor underflow.
        const double s = std::pow(v.x() / m, e) + std::pow(v.y() / m, e) + std::pow(v.z() / m, e);
        n = m * std::pow(s, 1.0 / e);
      }
      const double rmin = std::min({q[0], q[1], q[2]});
      return rmin * (n - 1.0) / superellipsoid_lipschitz_divisor(e);
    }
    case ImplicitPrimitive::Cylinder: {
      const double dx = std::hypot(p.x(), p.y()) - q[0];
      const double dz = std::abs(p.z()) - q[1];
      return std::min(std::max(dx, dz), 0.0) + std::hypot(std::max(dx, 0.0), std::max(dz, 0.0));
    }
    case ImplicitPrimitive::Capsule: {
      const double zc = std::clamp(p.z(), -q[1], q[1]);
      return Vec3(p.x(), p.y(), p.z() - zc).norm() - q[0];
    }
    case ImplicitPrimitive::Torus: {
      const double a = std::hypot(p.x(), p.y()) - q[0];
      return std::hypot(a, p.z()) - q[1];
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// Half extents of the primitive's local AABB (centred at the local origin).
Vec3 primitive_half_extents(const ImplicitInstruction& in) {
  const auto& q = in.params;
  switch (in.primitive) {
    case ImplicitPrimitive::Sphere: return Vec3::Constant(q[0]);
    case ImplicitPrimitive::Box:
    case ImplicitPrimitive::RoundedBox:
    case ImplicitPrimitive::Superellipsoid: return Vec3(q[0], q[1], q[2]);
    case ImplicitPrimitive::Cylinder: return Vec3(q[0], q[0], q[1]);
    case ImplicitPrimitive::Capsule: return Vec3(q[0], q[0], q[1] + q[0]);
    case ImplicitPrimitive::Torus: return Vec3(q[0] + q[1], q[0] + q[1], q[1]);
  }
  return Vec3::Zero();
}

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

}  // namespace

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

// ---------------------------------------------------------------------------------------------- evaluation

ImplicitFunction::ImplicitFunction(ImplicitShape shape) : shape_(std::move(shape)) {
  const auto& prog = shape_.program();
  if (prog.empty()) throw InvalidArgument("implicit function: empty shape");
  // Stack sizes and bounds by one symbolic pass over the program.
  std::vector<Box3> boxes;
  std::vector<RigidTransform> frames{RigidTransform()};
  for (const auto& in : prog) {
    switch (in.code) {
      case ImplicitInstruction::Code::Primitive: {
        const RigidTransform& T = frames.back();
        const Vec3 h = primitive_half_extents(in);
        const Vec3 c = T.translation;
        const Vec3 e = T.rotation.cwiseAbs() * h;
        Box3 b;
        b.extend(c - e);
        b.extend(c + e);
        boxes.push_back(b);
        break;
      }
      case ImplicitInstruction::Code::Operation: {
        Box3 acc = boxes[boxes.size() - in.arity];
        for (std::size_t i = boxes.size() - in.arity + 1; i < boxes.size(); ++i) {
          if (in.operation == CsgOperation::Union) {
            if (!boxes[i].empty()) {
              acc.extend(boxes[i].lo);
              acc.extend(boxes[i].hi);
            }
          } else if (in.operation == CsgOperation::Intersection) {
            acc.lo = acc.lo.cwiseMax(boxes[i].lo);
            acc.hi = acc.hi.cwiseMin(boxes[i].hi);
          }
        }
        boxes.resize(boxes.size() - in.arity);
        boxes.push_back(acc);
        break;
      }
      case ImplicitInstruction::Code::PushPlacement:
        frames.push_back(frames.back() * in.placement);
        break;
      case ImplicitInstruction::Code::PopPlacement:
        frames.pop_back();
        break;
    }
    max_values_ = std::max(max_values_, boxes.size());
    max_points_ = std::max(max_points_, frames.size());
  }
  bounds_ = boxes.back();
  if (bounds_.empty()) bounds_ = Box3();
  const double diag = bounds_.empty() ? 1.0 : bounds_.diagonal();
  default_step_ = 1e-6 * (diag > 0 ? diag : 1.0);
}

double ImplicitFunction::value(const Vec3& p) const {
  const auto& prog = shape_.program();
  if (prog.size() == 1) return eval_primitive(prog[0], p);

  // Explicit stacks: small ones live on the call stack, large ones on the heap (never recursion).
  constexpr std::size_t kInline = 48;
  double values_inline[kInline];
  Vec3 points_inline[kInline];
  std::vector<double> values_heap;
  std::vector<Vec3> points_heap;
  double* values = values_inline;
  Vec3* points = points_inline;
  if (max_values_ > kInline) {
    values_heap.resize(max_values_);
    values = values_heap.data();
  }
  if (max_points_ > kInline) {
    points_heap.resize(max_points_);
    points = points_heap.data();
  }
  std::size_t nv = 0, np = 1;
  points[0] = p;
  for (const auto& in : prog) {
    switch (in.code) {
      case ImplicitInstruction::Code::Primitive:
        values[nv++] = eval_primitive(in, points[np - 1]);
        break;
      case ImplicitInstruction::Code::Operation: {
        const std::size_t first = nv - in.arity;
        double acc = values[first];
        for (std::size_t i = first + 1; i < nv; ++i) {
          switch (in.operation) {
            case CsgOperation::Union: acc = std::min(acc, values[i]); break;
            case CsgOperation::Intersection: acc = std::max(acc, values[i]); break;
            case CsgOperation::Difference: acc = std::max(acc, -values[i]); break;
          }
        }
        nv = first;
        values[nv++] = acc;
        break;
      }
      case ImplicitInstruction::Code::PushPlacement:
        points[np] = in.placement.to_local(points[np - 1]);
        ++np;
        break;
      case ImplicitInstruction::Code::PopPlacement:
        --np;
        break;
    }
  }
  return values[0];
}

Vec3 ImplicitFunction::gradient(const Vec3& p, double step) const {
  const double h = step > 0.0 ? step : default_step_;
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 q1 = p, q0 = p;
    q1[a] += h;
    q0[a] -= h;
    g[a] = (value(q1) - value(q0)) / (2.0 * h);
  }
  return g;
}

double ImplicitFunction::first_order_distance(const Vec3& p) const {
  const double v = value(p);
  const double g = gradient(p).norm();
  // A 1-Lipschitz function has |grad| <= 1; dividing by it only lengthens |v| towards the true distance.
  constexpr double kFlatGradient = 1e-3;  // below this the surface is too far or creased for a first-order step
  return g > kFlatGradient ? v / std::max(g, 1.0e-300) : v;
}

// ---------------------------------------------------------------------------------------------- solid

ImplicitSolid::ImplicitSolid(ImplicitShape shape, ImplicitQuadratureOptions quadrature)
    : function_(std::move(shape)), quadrature_(quadrature) {}

namespace {
PointClass classify_value(double d, double tol) {
  if (d > tol) return PointClass::Outside;
  if (d < -tol) return PointClass::Inside;
  return PointClass::Boundary;
}
constexpr std::size_t kParallelGrain = 2048;
}  // namespace

void ImplicitSolid::classify(const double* xyz, std::size_t n, double tol, PointClass* out) const {
  if (!(tol >= 0.0) || !std::isfinite(tol)) throw InvalidArgument("classify: tolerance must be finite and >= 0");
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kParallelGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3 p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      const double v = function_.value(p);
      // |v| <= distance: |v| > tol already decides; near the surface use the first-order distance.
      out[i] = std::abs(v) > tol ? classify_value(v, tol) : classify_value(function_.first_order_distance(p), tol);
    }
  });
}

void ImplicitSolid::classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                                      double tol, PointClass* out) const {
  if (!(tol >= 0.0) || !std::isfinite(tol)) throw InvalidArgument("classify: tolerance must be finite and >= 0");
  classify_pulled_back(stack, xyz, n, 4096, out, [&] {
    return [&](const Vec3& x, kernel::InverseStatus) {
      const double v = function_.value(x);
      if (tol == 0.0) return classify_value(v, 0.0);
      // First-order distance in the deformed space: psi = phi∘F^-1, grad psi = J^-T grad phi.
      const Mat3 J = stack.jacobian(x);
      const Vec3 g = J.transpose().partialPivLu().solve(function_.gradient(x));
      const double gn = g.norm();
      return classify_value(gn > 0.0 ? v / gn : v, tol);
    };
  });
}

double ImplicitSolid::deformed_distance(const kernel::DeformationStack& stack, const Vec3& y) const {
  const kernel::InverseResult r = stack.inverse(y);
  if (!r.ok()) return std::numeric_limits<double>::infinity();
  const double v = function_.value(r.point);
  const Mat3 J = stack.jacobian(r.point);
  const Vec3 g = J.transpose().partialPivLu().solve(function_.gradient(r.point));
  const double gn = g.norm();
  return gn > 0.0 ? v / gn : v;
}

std::vector<Vec3> implicit_surface_samples(const ImplicitFunction& f, int cells_across) {
  const Box3& b = f.bounds();
  if (b.empty()) return {};
  const Vec3 ext = b.hi - b.lo;
  const double cell = std::max(ext.maxCoeff(), 1e-300) / std::max(cells_across, 1);
  const Eigen::Vector3i n = (ext / cell).array().ceil().cast<int>().cwiseMax(1);
  const Vec3 lo = 0.5 * (b.lo + b.hi) - 0.5 * cell * n.cast<double>();
  // Coarse-to-fine descent: only cells that may meet the surface (|phi(c)| <= half diagonal) are split.
  struct C {
    Vec3 lo;
    double size;
  };
  const int coarse = 8;
  const double top = cell * coarse;
  std::vector<C> work;
  for (int i = 0; i < (n.x() + coarse - 1) / coarse; ++i)
    for (int j = 0; j < (n.y() + coarse - 1) / coarse; ++j)
      for (int k = 0; k < (n.z() + coarse - 1) / coarse; ++k) work.push_back({lo + top * Vec3(i, j, k), top});
  std::vector<Vec3> out;
  while (!work.empty()) {
    const C c = work.back();
    work.pop_back();
    const Vec3 centre = c.lo + Vec3::Constant(0.5 * c.size);
    const double r = 0.5 * std::sqrt(3.0) * c.size;
    if (std::abs(f.value(centre)) > f.lipschitz() * r) continue;
    if (c.size > cell * 1.5) {
      const double h = 0.5 * c.size;
      for (int q = 0; q < 8; ++q) work.push_back({c.lo + h * Vec3(q & 1, (q >> 1) & 1, (q >> 2) & 1), h});
      continue;
    }
    Vec3 p = centre;
    for (int it = 0; it < 6; ++it) {
      const double v = f.value(p);
      const Vec3 g = f.gradient(p);
      const double g2 = g.squaredNorm();
      if (g2 <= 1e-12) break;
      p -= v * g / g2;
    }
    constexpr double kOnSurface = 1e-6;  // relative to the cell size: Newton reached the zero set
    if (std::abs(f.value(p)) <= kOnSurface * cell) out.push_back(p);
  }
  return out;
}

namespace {
constexpr int kHullCellsAcross = 64;
}

std::vector<Vec3> ImplicitSolid::hull_samples() const { return implicit_surface_samples(function_, kHullCellsAcross); }

HullCover ImplicitSolid::hull_cover() const {
  // Finer than hull_samples(): the radius, times the earlier stages' Lipschitz bound, is the margin a global box
  // must leave. A surface point lies in some kept cell, whose Newton point is taken to be within the cell's
  // diagonal of it.
  constexpr int kCoverCellsAcross = 4 * kHullCellsAcross;
  HullCover c;
  c.points = implicit_surface_samples(function_, kCoverCellsAcross);
  const Box3& b = function_.bounds();
  const double cell = b.empty() ? 0.0 : (b.hi - b.lo).maxCoeff() / kCoverCellsAcross;
  c.radius = std::sqrt(3.0) * cell;
  return c;
}

}  // namespace ffd::solids
