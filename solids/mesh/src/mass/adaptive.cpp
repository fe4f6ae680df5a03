// Adaptive path (see adaptive.hpp). The rule loop (rule_on) and the subdivision (adapt) stay together in this
// one translation unit.
#include "adaptive.hpp"

#include "clip.hpp"

#include "ffd/solids/mesh/quadrature.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace ffd::solids::detail::mass {
namespace {

struct AdaptiveContext {
  const TriangleMesh* mesh = nullptr;
  const kernel::DeformationStack* stack = nullptr;
  std::optional<kernel::PolynomialPiece> piece;  // first stage, when polynomial: split along its box
  std::vector<kernel::Plane> first_planes;       // else the first stage's kink planes: split along them
  // Per stage: its kinks are its box's faces (a local polynomial stage), or its kink planes (Stage::kink_planes).
  std::vector<char> box_kink;
  std::vector<std::vector<kernel::Plane>> kink_planes;
  std::vector<unsigned> kink_bit;  // per stage: its first bit in the straddle masks
  Vec3 r = Vec3::Zero();
  // The estimate compares a rule of degree p with one of degree p + 2 on the same triangle; triangles whose
  // image crosses a later local stage's box (a kink of the map: C0/C1 there) are subdivided, with low-degree
  // rules past the first levels (a kink gains nothing from high degree).
  const TriangleRule* low = nullptr;
  const TriangleRule* high = nullptr;
  const TriangleRule* kink_low = nullptr;
  const TriangleRule* kink_high = nullptr;
  std::size_t first_kink_stage = 0;  // stages from here on may have a box boundary inside the solid's image
  int max_depth = 10;
  double tol_rel = 1e-10;
  double scale[3] = {1, 1, 1};  // V, |M1|, |M2| scales for the comparisons
  double total_area = 1.0;
};

// Notes on which side of stage k's kinks the point y (in that stage's input space) lies: one bit for a local
// polynomial stage (inside or outside its box), one per plane for a stage with kink planes; a bit seen in both masks
// means the piece straddles that kink. Kinks past the 64th are not watched (their pieces converge by the rules).
void note_side(const AdaptiveContext& ctx, std::size_t k, const Vec3& y, std::uint64_t& in_mask,
               std::uint64_t& out_mask) {
  unsigned bit = ctx.kink_bit[k];
  if (ctx.box_kink[k]) {
    if (bit < 64) (kernel::in_unit_cube(ctx.stack->stage(k).region().to_local(y)) ? in_mask : out_mask) |= 1ull << bit;
    return;
  }
  for (const kernel::Plane& p : ctx.kink_planes[k]) {
    if (bit < 64) ((p.normal.dot(y) >= p.offset) ? in_mask : out_mask) |= 1ull << bit;
    ++bit;
  }
}

// The rule on a triangle through the stages one by one (chain rule), noting in `straddle` whether the
// intermediate images of the points fall on both sides of a later stage's kink (box boundary or kink plane).
Sums rule_on(const AdaptiveContext& ctx, const TriangleRule& rule, const Vec3& x0, const Vec3& x1, const Vec3& x2,
             bool& straddle) {
  Sums s;
  const Vec3 e1 = x1 - x0, e2 = x2 - x0;
  const std::size_t ns = ctx.stack->size();
  std::uint64_t in_mask = 0, out_mask = 0;  // per kink (note_side): seen on its one side / its other side
  Vec3 y, y2;
  Mat3 J, Jk;
  for (std::size_t q = 0; q < rule.weights.size(); ++q) {
    y = x0 + rule.points[q][0] * e1 + rule.points[q][1] * e2;
    J = Mat3::Identity();
    for (std::size_t k = 0; k < ns; ++k) {
      const kernel::Stage& st = ctx.stack->stage(k);
      if (k >= ctx.first_kink_stage) note_side(ctx, k, y, in_mask, out_mask);
      st.map_and_jacobian(y, y2, Jk);
      J = Jk * J;
      y = y2;
    }
    const Vec3 c = (J * e1).cross(J * e2);
    s.add_point(0.5 * rule.weights[q], y - ctx.r, c);
  }
  // The vertices and edge midpoints too: a box face that cuts the triangle separates its vertices, while it
  // can slip between the quadrature points near a corner.
  if (ns > ctx.first_kink_stage) {
    const Vec3 extra[6] = {x0, x1, x2, x0 + 0.5 * e1, x0 + 0.5 * e2, x0 + 0.5 * (e1 + e2)};
    for (const Vec3& p : extra) {
      y = p;
      for (std::size_t k = 0; k < ns; ++k) {
        const kernel::Stage& st = ctx.stack->stage(k);
        if (k >= ctx.first_kink_stage) note_side(ctx, k, y, in_mask, out_mask);
        if (k + 1 < ns) y = st.map(y);
      }
    }
  }
  straddle = (in_mask & out_mask) != 0;
  s.points = rule.weights.size();
  s.pieces = 1;
  return s;
}

double level_difference(const AdaptiveContext& ctx, const Sums& a, const Sums& b) {
  double d = std::abs(a.value(0) - b.value(0)) / ctx.scale[0];
  for (int i = 1; i <= 3; ++i) d = std::max(d, std::abs(a.value(i) - b.value(i)) / ctx.scale[1]);
  for (int i = 4; i <= 9; ++i) d = std::max(d, std::abs(a.value(i) - b.value(i)) / ctx.scale[2]);
  return d;
}

// Returns the finer rule's sums with the estimate |Q_p - Q_{p+2}| of the volume in adapt_error; subdivides
// (1 -> 4, tolerance shared by area) while the rules disagree or the triangle straddles a kink.
Sums adapt(const AdaptiveContext& ctx, const Vec3& x0, const Vec3& x1, const Vec3& x2, double tol, int depth,
           bool kink_parent) {
  const bool kink_rules = kink_parent && depth > 2;
  bool straddle_a = false, straddle_b = false;
  const Sums a = rule_on(ctx, kink_rules ? *ctx.kink_low : *ctx.low, x0, x1, x2, straddle_a);
  Sums b = rule_on(ctx, kink_rules ? *ctx.kink_high : *ctx.high, x0, x1, x2, straddle_b);
  const bool straddle = straddle_a || straddle_b;
  const double diff = level_difference(ctx, a, b);
  if ((!straddle && diff <= tol) || depth >= ctx.max_depth) {
    // At a kink the two rules see the same jump, so their difference understates the error of a leaf that still
    // straddles it (seen by a factor up to ~1.5 in tests): widen that estimate.
    constexpr double kKinkSafety = 4.0;
    b.adapt_error = std::abs(a.value(0) - b.value(0)) * (straddle ? kKinkSafety : 1.0);
    b.points += a.points;
    b.max_depth = depth;
    return b;
  }
  const Vec3 m01 = 0.5 * (x0 + x1), m12 = 0.5 * (x1 + x2), m20 = 0.5 * (x2 + x0);
  const Vec3 kids[4][3] = {{x0, m01, m20}, {m01, x1, m12}, {m20, m12, x2}, {m12, m20, m01}};
  Sums out;
  out.points = a.points + b.points;
  for (int i = 0; i < 4; ++i) {
    Sums k = adapt(ctx, kids[i][0], kids[i][1], kids[i][2], 0.25 * tol, depth + 1, straddle);
    out.add(k);
  }
  return out;
}

template <class F>
void for_each_adaptive_piece(const AdaptiveContext& ctx, std::size_t t, std::vector<Poly>& outside, F&& f) {
  const auto& tri = ctx.mesh->triangles[t];
  const Vec3& x0 = ctx.mesh->vertices[tri[0]];
  const Vec3& x1 = ctx.mesh->vertices[tri[1]];
  const Vec3& x2 = ctx.mesh->vertices[tri[2]];
  if (!ctx.piece) {
    if (ctx.first_planes.empty()) {
      f(x0, x1, x2);
      return;
    }
    const Vec3 tri[3] = {x0, x1, x2};
    split_by_planes(tri, ctx.first_planes, outside);
    for (const Poly& p : outside)
      for (int k = 1; k + 1 < p.n; ++k) f(p.v[0], p.v[k], p.v[k + 1]);
    return;
  }
  const Frame& box = ctx.piece->box;
  const Vec3 st[3] = {box.to_local(x0), box.to_local(x1), box.to_local(x2)};
  bool all_in = true;
  for (const Vec3& p : st) all_in = all_in && kernel::in_unit_cube(p);
  if (all_in) {
    f(x0, x1, x2);
    return;
  }
  Poly inside;
  clip_to_unit_box(st, inside, outside);
  auto fan = [&](const Poly& p) {
    const Vec3 w0 = box.to_world(p.v[0]);
    for (int k = 1; k + 1 < p.n; ++k) f(w0, box.to_world(p.v[k]), box.to_world(p.v[k + 1]));
  };
  if (inside.n) fan(inside);
  for (const Poly& o : outside) fan(o);
}

}  // namespace

AdaptiveSums adaptive_sums(const TriangleMesh& mesh, const kernel::DeformationStack& stack, const Vec3& r,
                           double image_diagonal, const MassOptions& options, const MeshMassTuning& tuning,
                           kernel::ProgressReporter& progress) {
  constexpr std::size_t kGrain = 512;
  AdaptiveContext ctx;
  ctx.mesh = &mesh;
  ctx.stack = &stack;
  ctx.piece = stack.stage(0).polynomial_piece();
  ctx.r = r;
  const int p = tuning.adaptive_rule_degree;
  ctx.low = &triangle_rule(p);
  ctx.high = &triangle_rule(std::min(p + 2, kMaxTriangleRuleDegree));
  ctx.kink_low = &triangle_rule(3);
  ctx.kink_high = &triangle_rule(5);
  unsigned bits = 0;
  for (std::size_t k = 0; k < stack.size(); ++k) {
    const kernel::Stage& st = stack.stage(k);
    ctx.box_kink.push_back(!st.is_global() && st.polynomial_piece().has_value());
    ctx.kink_planes.push_back(ctx.box_kink.back() ? std::vector<kernel::Plane>{} : st.kink_planes());
    ctx.kink_bit.push_back(bits);
    bits += ctx.box_kink.back() ? 1u : static_cast<unsigned>(ctx.kink_planes.back().size());
  }
  // The first stage's box, or its kink planes, are split along exactly (planes in the source space); later
  // stages' kinks are curved there, and the pieces that straddle them are subdivided.
  if (!ctx.piece && ctx.kink_planes[0].size() <= kMaxSplitPlanes) ctx.first_planes = ctx.kink_planes[0];
  ctx.first_kink_stage = ctx.piece || !ctx.first_planes.empty() ? 1 : 0;
  ctx.max_depth = tuning.max_adaptive_depth;
  ctx.tol_rel = options.relative_tolerance;
  double total_area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    total_area += 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  ctx.total_area = total_area > 0 ? total_area : 1.0;
  // The finer rule on every piece gives the scales the comparisons are measured against. The bodies below run
  // on TBB workers: they read ctx, the stack and the mesh, and count through `progress`.
  const Sums level0 = reduce_triangles(mesh.triangles.size(), kGrain, [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
    std::vector<Poly> outside;
    bool straddle = false;
    for (std::size_t t = range.begin(); t != range.end(); ++t)
      for_each_adaptive_piece(ctx, t, outside, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
        acc.add(rule_on(ctx, *ctx.high, a, b, c, straddle));
      });
    return acc;
  });
  const double R = std::max(image_diagonal, 1e-300);
  const double vscale = std::max(std::abs(level0.value(0)), 1e-300);
  ctx.scale[0] = vscale;
  ctx.scale[1] = vscale * R;
  ctx.scale[2] = vscale * R * R;
  AdaptiveSums out;
  out.total = reduce_triangles(mesh.triangles.size(), 16, [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
    if (progress.cancelled()) return acc;
    std::vector<Poly> outside;
    for (std::size_t t = range.begin(); t != range.end(); ++t) {
      for_each_adaptive_piece(ctx, t, outside, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
        const double area = 0.5 * (b - a).cross(c - a).norm();
        const double tol = ctx.tol_rel * area / ctx.total_area;
        acc.add(adapt(ctx, a, b, c, tol, 0, false));
      });
    }
    progress.advance(range.size());
    return acc;
  });
  progress.throw_if_cancelled();
  out.max_rule_degree = ctx.high->degree;
  return out;
}

}  // namespace ffd::solids::detail::mass
