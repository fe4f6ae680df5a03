// Exact path (see exact.hpp). The batch and integrand loops (flush, integrate_lattice_poly) stay together in this
// one translation unit, compiled at -O3 (solids/mesh/CMakeLists.txt), so they inline into the triangle loop.
#include "exact.hpp"

#include "clip.hpp"

#include "ffd/solids/mesh/quadrature.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <limits>

namespace ffd::solids::detail::mass {
namespace {

/// Quadrature points gathered before a batch evaluation.
constexpr int kBatch = 1024;

struct ExactContext {
  const TriangleMesh* mesh = nullptr;
  const LocalPolynomial* poly = nullptr;  // null: no polynomial stage (the identity everywhere)
  const std::vector<Vec3>* stu = nullptr; // per vertex, when poly
  Vec3 r = Vec3::Zero();
  bool adapt = true;
  std::array<const TriangleRule*, kMaxTriangleRuleDegree + 1> rules{};
};

// Point buffer of the lattice part, handed to the evaluation core's fused surface moments in batches.
struct Batch {
  std::vector<double> s, t, u, w, ns, nt, nu;
  int n = 0;
  int capacity = 0;  // points gathered before an evaluation
  explicit Batch(int largest_rule) : capacity(std::max(kBatch, largest_rule)) {
    for (auto* v : {&s, &t, &u, &w, &ns, &nt, &nu}) v->resize(static_cast<std::size_t>(capacity));
  }
};

void flush(const LocalPolynomial& lp, Batch& b, Sums& sums) {
  if (b.n == 0) return;
  double acc[kernel::bernstein::kSurfaceMoments] = {};
  lp.surface_moments({b.s.data(), b.t.data(), b.u.data(), b.w.data(), b.ns.data(), b.nt.data(), b.nu.data()},
                     static_cast<std::size_t>(b.n), acc);
  Sums part;
  for (int q = 0; q < 10; ++q) part.m[q] = acc[q];
  part.abs_v = acc[10];
  sums.add(part);
  sums.points += b.n;
  b.n = 0;
}

// Identity part: y = x, c = e1 × e2 constant; degree <= 3 integrands, the 4-point rule is exact.
void integrate_identity(const ExactContext& ctx, const Vec3& x0, const Vec3& x1, const Vec3& x2, Sums& sums) {
  const TriangleRule& rule = *ctx.rules[3];
  const Vec3 e1 = x1 - x0, e2 = x2 - x0;
  const Vec3 c = e1.cross(e2);
  Sums part;
  for (std::size_t q = 0; q < rule.weights.size(); ++q) {
    const Vec3 y = x0 + rule.points[q][0] * e1 + rule.points[q][1] * e2 - ctx.r;
    part.add_point(0.5 * rule.weights[q], y, c);
  }
  sums.add(part);
  sums.points += rule.weights.size();
  sums.pieces += 1;
  sums.max_degree = std::max(sums.max_degree, 3);
}

// Lattice part of a piece given by convex polygon vertices in stu: fan triangles, sigma coordinates, rule choice.
void integrate_lattice_poly(const ExactContext& ctx, const Poly& poly, Batch& batch, Sums& sums) {
  const LocalPolynomial& lp = *ctx.poly;
  for (int f = 1; f + 1 < poly.n; ++f) {
    const Vec3 sg[3] = {(poly.v[0] - lp.lo()).cwiseProduct(lp.inv_extent()),
                        (poly.v[f] - lp.lo()).cwiseProduct(lp.inv_extent()),
                        (poly.v[f + 1] - lp.lo()).cwiseProduct(lp.inv_extent())};
    const Vec3 e1 = sg[1] - sg[0], e2 = sg[2] - sg[0];
    const Vec3 nsig = e1.cross(e2);
    if (nsig.squaredNorm() == 0.0) continue;  // zero area: no contribution
    const Vec3 cen = (sg[0] + sg[1] + sg[2]) / 3.0;
    Vec3 h = Vec3::Zero();
    for (const Vec3& p : sg) h = h.cwiseMax((p - cen).cwiseAbs());
    int mask = 0;
    for (int d = 0; d < 3; ++d)
      if (h[d] > 0.0) mask |= 1 << d;
    const int p = lp.rule_degree(mask, h.maxCoeff(), ctx.adapt);
    const TriangleRule& rule = *ctx.rules[p];
    const int np = static_cast<int>(rule.weights.size());
    if (batch.n + np > batch.capacity) flush(lp, batch, sums);
    for (int q = 0; q < np; ++q) {
      const Vec3 pt = sg[0] + rule.points[q][0] * e1 + rule.points[q][1] * e2;
      const int i = batch.n++;
      batch.s[i] = pt.x();
      batch.t[i] = pt.y();
      batch.u[i] = pt.z();
      batch.w[i] = 0.5 * rule.weights[q];
      batch.ns[i] = nsig.x();
      batch.nt[i] = nsig.y();
      batch.nu[i] = nsig.z();
    }
    if (p < lp.exact_degree(mask)) sums.rule_bound += kRuleTolerance * lp.volume_integrand_bound() * nsig.norm();
    sums.pieces += 1;
    sums.max_degree = std::max(sums.max_degree, std::max(p, 1));
  }
}

void integrate_exact_triangle(const ExactContext& ctx, std::size_t t, Batch& batch, Sums& sums,
                              std::vector<Poly>& outside) {
  const auto& tri = ctx.mesh->triangles[t];
  const Vec3& x0 = ctx.mesh->vertices[tri[0]];
  const Vec3& x1 = ctx.mesh->vertices[tri[1]];
  const Vec3& x2 = ctx.mesh->vertices[tri[2]];
  if (!ctx.poly) {
    integrate_identity(ctx, x0, x1, x2, sums);
    return;
  }
  const Vec3 st[3] = {(*ctx.stu)[tri[0]], (*ctx.stu)[tri[1]], (*ctx.stu)[tri[2]]};
  bool all_in = true;
  for (const Vec3& p : st) all_in = all_in && kernel::in_unit_cube(p);
  if (all_in) {
    Poly poly;
    for (const Vec3& p : st) poly.push(p);
    integrate_lattice_poly(ctx, poly, batch, sums);
    return;
  }
  for (int d = 0; d < 3; ++d) {
    if ((st[0][d] <= 0 && st[1][d] <= 0 && st[2][d] <= 0) || (st[0][d] >= 1 && st[1][d] >= 1 && st[2][d] >= 1)) {
      integrate_identity(ctx, x0, x1, x2, sums);
      return;
    }
  }
  Poly inside;
  clip_to_unit_box(st, inside, outside);
  if (inside.n) integrate_lattice_poly(ctx, inside, batch, sums);
  const Frame& box = ctx.poly->box();
  for (const Poly& o : outside) {
    const Vec3 w0 = box.to_world(o.v[0]);
    for (int f = 1; f + 1 < o.n; ++f) integrate_identity(ctx, w0, box.to_world(o.v[f]), box.to_world(o.v[f + 1]), sums);
  }
}

}  // namespace

std::optional<ExactPlan> plan_exact(const TriangleMesh& mesh, const kernel::DeformationStack& stack, const Vec3& r) {
  ExactPlan plan;
  if (stack.empty()) return plan;
  if (stack.size() != 1) return std::nullopt;
  const std::optional<kernel::PolynomialPiece> piece = stack.stage(0).polynomial_piece();
  if (!piece) return std::nullopt;
  plan.stu.resize(mesh.vertices.size());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    plan.stu[i] = piece->box.to_local(mesh.vertices[i]);
    lo = lo.cwiseMin(plan.stu[i]);
    hi = hi.cwiseMax(plan.stu[i]);
  }
  lo = lo.cwiseMax(Vec3::Zero());
  hi = hi.cwiseMin(Vec3::Ones());
  if ((lo.array() >= hi.array()).any()) return plan;  // the solid misses the box: the identity everywhere
  plan.poly = LocalPolynomial::build(stack.stage(0), *piece, lo, hi, r);
  if (!plan.poly) return std::nullopt;
  return plan;
}

Sums exact_sums(const TriangleMesh& mesh, const ExactPlan& plan, const Vec3& r, bool adapt_degree,
                kernel::ProgressReporter& progress) {
  ExactContext ctx;
  ctx.mesh = &mesh;
  ctx.poly = plan.poly ? &*plan.poly : nullptr;
  ctx.stu = &plan.stu;
  ctx.r = r;
  ctx.adapt = adapt_degree;
  int max_needed = 3;
  if (ctx.poly)
    for (int mask = 0; mask < 8; ++mask) max_needed = std::max(max_needed, ctx.poly->exact_degree(mask));
  if (max_needed > kMaxTriangleRuleDegree)
    throw kernel::InvalidArgument("mesh_mass_properties: lattice degree too high for the exact rules");
  int largest_rule = 0;
  for (int d = 0; d <= max_needed; ++d) {
    ctx.rules[d] = &triangle_rule(d);
    largest_rule = std::max(largest_rule, static_cast<int>(ctx.rules[d]->weights.size()));
  }
  constexpr std::size_t kGrain = 512;
  // The body runs on TBB workers: it reads ctx, the plan and the mesh, and counts through `progress`.
  const Sums total = reduce_triangles(mesh.triangles.size(), kGrain, [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
    if (progress.cancelled()) return acc;
    Batch batch(largest_rule);
    std::vector<Poly> outside;
    outside.reserve(8);
    for (std::size_t t = range.begin(); t != range.end(); ++t) integrate_exact_triangle(ctx, t, batch, acc, outside);
    if (ctx.poly) flush(*ctx.poly, batch, acc);
    progress.advance(range.size());
    return acc;
  });
  progress.throw_if_cancelled();
  return total;
}

}  // namespace ffd::solids::detail::mass
