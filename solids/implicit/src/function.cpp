// Evaluation of implicit shapes: an explicit value stack and point stack, so CSG depth never touches the call
// stack; bounds, gradients and the first-order distance.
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

}  // namespace ffd::solids
