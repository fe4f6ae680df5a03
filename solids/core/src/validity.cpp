// Containment of a solid in the global stages' boxes, and the one validity verdict and message
// (validity.hpp).
#include "ffd/solids/core/validity.hpp"

#include "ffd/solids/core/triangle_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <utility>

namespace ffd::solids {

namespace {

/// Distances from a point to the faces of a box (a parallelepiped), world units: the local coordinate along an
/// axis times the box's height across it. Negative outside.
class BoxMargin {
 public:
  explicit BoxMargin(const kernel::Frame& box) : box_(box) {
    for (int a = 0; a < 3; ++a) height_[a] = 1.0 / box.inverse_axes().row(a).norm();
  }
  /// Smallest distance to a face; `strict` is false when a local coordinate is within kStrict of 0 or 1.
  double operator()(const Vec3& y, bool& strict) const {
    const Vec3 stu = box_.to_local(y);
    double m = std::numeric_limits<double>::infinity();
    strict = true;
    for (int a = 0; a < 3; ++a) {
      m = std::min(m, std::min(stu[a], 1.0 - stu[a]) * height_[a]);
      strict = strict && stu[a] > kStrict && stu[a] < 1.0 - kStrict;
    }
    if (!std::isfinite(m)) strict = false;
    return m;
  }
  /// A lower bound of the distance from y to the box (0 inside): the largest violation of a slab times its height.
  double distance_lower_bound(const Vec3& y) const {
    const Vec3 stu = box_.to_local(y);
    double d = 0.0;
    for (int a = 0; a < 3; ++a) d = std::max(d, std::max(-stu[a], stu[a] - 1.0) * height_[a]);
    return std::isfinite(d) ? d : 0.0;
  }

 private:
  // Strictly inside: a small relative margin so points on a face count as crossing.
  static constexpr double kStrict = 1e-9;
  kernel::Frame box_;
  double height_[3];
};

/// The worst outcome over many patches: a point outside wins over an undecided patch, which wins over a fit;
/// within each, the smaller margin.
struct FitOutcome {
  bool outside = false;
  bool undecided = false;
  double margin = std::numeric_limits<double>::infinity();
  Vec3 witness = Vec3::Zero();
  /// One evaluated image point: outside, undecided (too close to show more) or inside by `margin`.
  static FitOutcome at(double margin, const Vec3& witness, bool outside, bool undecided) {
    FitOutcome o;
    o.outside = outside;
    o.undecided = undecided;
    o.margin = margin;
    o.witness = witness;
    return o;
  }
  void merge(const FitOutcome& o) {
    const auto rank = [](const FitOutcome& f) { return f.outside ? 2 : f.undecided ? 1 : 0; };
    if (rank(o) > rank(*this) || (rank(o) == rank(*this) && o.margin < margin)) {
      outside = o.outside;
      undecided = o.undecided;
      witness = o.witness;
    }
    margin = std::min(margin, o.margin);
  }
};

double longest_edge(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::sqrt(std::max({(a - b).squaredNorm(), (b - c).squaredNorm(), (c - a).squaredNorm()}));
}

/// Image of a source point under stages [0, k).
Vec3 map_prefix(const kernel::DeformationStack& stack, std::size_t k, Vec3 x) {
  for (std::size_t j = 0; j < k; ++j) x = stack.stage(j).map(x);
  return x;
}

/// A source triangle (a, b, c) with images (A, B, C) under stages [0, k): inside when every point's image is,
/// shown by halving until the vertices' margins exceed L times the covering radius (longest edge / sqrt 3: every
/// point of a triangle is that close to a vertex); subdivisions share the budget.
void check_triangle(const kernel::DeformationStack& stack, std::size_t k, double L, const BoxMargin& margin,
                    const Vec3 (&x)[3], const Vec3 (&y)[3], int depth, std::atomic<long>& budget, FitOutcome& out) {
  double m = std::numeric_limits<double>::infinity();
  int worst = 0;
  for (int v = 0; v < 3; ++v) {
    bool strict = true;
    const double mv = margin(y[v], strict);
    if (!strict) {
      out.merge(FitOutcome::at(mv, y[v], true, false));
      return;
    }
    if (mv < m) m = mv, worst = v;
  }
  if (m > L * longest_edge(x[0], x[1], x[2]) / std::sqrt(3.0)) {
    out.merge(FitOutcome::at(m, y[worst], false, false));
    return;
  }
  if (depth >= kFitMaxDepth || budget.fetch_sub(3) <= 0) {
    out.merge(FitOutcome::at(m, y[worst], false, true));
    return;
  }
  const Vec3 mx[3] = {0.5 * (x[0] + x[1]), 0.5 * (x[1] + x[2]), 0.5 * (x[2] + x[0])};
  const Vec3 my[3] = {map_prefix(stack, k, mx[0]), map_prefix(stack, k, mx[1]), map_prefix(stack, k, mx[2])};
  const Vec3 cx[4][3] = {{x[0], mx[0], mx[2]}, {mx[0], x[1], mx[1]}, {mx[2], mx[1], x[2]}, {mx[0], mx[1], mx[2]}};
  const Vec3 cy[4][3] = {{y[0], my[0], my[2]}, {my[0], y[1], my[1]}, {my[2], my[1], y[2]}, {my[0], my[1], my[2]}};
  for (int q = 0; q < 4 && !out.outside; ++q) check_triangle(stack, k, L, margin, cx[q], cy[q], depth + 1, budget, out);
}

/// The smallest box with the directions of `orient`'s axes that holds every point within `margin` of `points`.
kernel::Frame oriented_bounds(const kernel::Frame& orient, const std::vector<Vec3>& points, double margin) {
  Mat3 U = orient.axes();
  for (int k = 0; k < 3; ++k) U.col(k).normalize();
  const Mat3 Ui = U.inverse();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& p : points) {
    const Vec3 c = Ui * p;
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  for (int k = 0; k < 3; ++k) {
    // A point of the ball of radius `margin` moves coordinate k by at most |row k of U^-1| margin.
    const double m = Ui.row(k).norm() * margin;
    lo[k] -= m;
    hi[k] += m;
    // Never a flat box (the points of a planar solid with no margin): a relative sliver.
    const double floor = 1e-9 * (1.0 + std::abs(lo[k]) + std::abs(hi[k]));
    if (hi[k] - lo[k] < floor) hi[k] = lo[k] + floor;
  }
  return kernel::Frame(U * lo, U * (hi - lo).asDiagonal());
}

}  // namespace

std::vector<StageFit> check_solid_fits(const Solid& solid, const kernel::DeformationStack& stack) {
  return check_solid_fits(solid.hull_cover(), stack);
}

std::vector<StageFit> check_solid_fits(const HullCover& cover, const kernel::DeformationStack& stack) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "batch maps read Vec3 arrays as packed doubles");
  const TriangleMesh* mesh = cover.mesh;
  // Images under the stages so far: of the mesh's vertices, or of the sample points.
  std::vector<Vec3> images = mesh ? mesh->vertices : cover.points;
  const std::size_t items = mesh ? mesh->triangles.size() : cover.points.size();
  // Per triangle or sample: the Lipschitz bound of the stages so far on its neighbourhood, 0 while every stage
  // was the identity there (a flat triangle then stays flat, and a box is convex). A local stage counts only
  // where it can reach: its bound multiplies in when the item's image could meet its box.
  std::vector<double> lip(items, 0.0);
  const auto anchor = [&](std::size_t i) -> const Vec3& { return mesh ? images[mesh->triangles[i][0]] : images[i]; };
  const auto reach = [&](std::size_t i) {  // every point of item i is within reach(i) of its anchor (source space)
    if (!mesh) return cover.radius;
    const auto& t = mesh->triangles[i];
    return longest_edge(mesh->vertices[t[0]], mesh->vertices[t[1]], mesh->vertices[t[2]]);
  };
  std::vector<StageFit> fits;
  for (std::size_t s = 0; s < stack.size(); ++s) {
    const kernel::Stage& st = stack.stage(s);
    const BoxMargin region(st.region());
    StageFit f;
    f.stage = s;
    f.global = st.is_global();
    if (f.global) {
      FitOutcome total;
      if (mesh) {
        // The subdivision budget: enough for a few thousand triangles grazing a face to depth ~10.
        std::atomic<long> budget{std::max<long>(4000000, 8 * static_cast<long>(items))};
        tbb::combinable<FitOutcome> outcomes;
        std::atomic<bool> outside{false};
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items, 1024), [&](const auto& r) {
          FitOutcome& o = outcomes.local();
          for (std::size_t t = r.begin(); t != r.end() && !outside; ++t) {
            const auto& tri = mesh->triangles[t];
            const Vec3 x[3] = {mesh->vertices[tri[0]], mesh->vertices[tri[1]], mesh->vertices[tri[2]]};
            const Vec3 y[3] = {images[tri[0]], images[tri[1]], images[tri[2]]};
            check_triangle(stack, s, lip[t], region, x, y, 0, budget, o);
            if (o.outside) outside = true;
          }
        });
        outcomes.combine_each([&](const FitOutcome& o) { total.merge(o); });
      } else {
        for (std::size_t i = 0; i < items; ++i) {
          bool strict = true;
          const double m = region(images[i], strict);
          total.merge(FitOutcome::at(m, images[i], !strict, strict && !(m > std::max(lip[i], 1.0) * cover.radius)));
        }
      }
      f.fits = !total.outside && !total.undecided;
      f.undecided = !total.outside && total.undecided;
      f.witness = total.witness;
      f.margin = total.margin;
    }
    double L = st.lipschitz_bound();
    if (st.needs_solid() || !std::isfinite(L)) {
      // A triangle still flat (lip 0: affine so far) lies in the hull of its vertices' images; any other item within
      // max(lip, 1) reach(i) of its anchor's image (a vertex's, for a triangle; the sample's, for a point cover).
      double margin = 0.0;
      for (std::size_t i = 0; i < items; ++i)
        if (!mesh || lip[i] > 0.0) margin = std::max(margin, std::max(lip[i], 1.0) * reach(i));
      f.domain = oriented_bounds(st.region(), images, margin);
      if (!std::isfinite(L)) L = st.lipschitz_bound_within(*f.domain);
    }
    fits.push_back(f);
    // Only a polynomial stage is the identity outside its box (PolynomialPiece): an item that stays outside keeps
    // its bound (0: still flat). Any other stage (a procedural one moves its tails, and its region is the slab cut
    // across the axis) multiplies every item's bound.
    const bool identity_outside = !f.global && st.polynomial_piece().has_value();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items, 4096), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const double now = std::max(lip[i], 1.0);
        if (identity_outside && region.distance_lower_bound(anchor(i)) > now * reach(i)) continue;  // identity there
        lip[i] = now * L;
      }
    });
    st.map(reinterpret_cast<const double*>(images.data()), reinterpret_cast<double*>(images.data()), images.size());
  }
  return fits;
}

std::string describe_misfit(const StageFit& f) {
  if (!f.undecided) return "a point of the solid's image at " + format_point(f.witness) + " is not strictly inside";
  char m[32];
  std::snprintf(m, sizeof m, "%.3g", f.margin);
  return "the solid's image comes within " + std::string(m) + " of the box's faces near " + format_point(f.witness) +
         ", too close to show it stays inside; enlarge the box";
}

namespace {

std::string stage_label(const kernel::DeformationStack& stack, std::size_t i) {
  const std::string& name = stack.stage(i).name();
  return "stage " + std::to_string(i) + (name.empty() ? "" : " (\"" + name + "\")");
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string SolidValidity::first_problem(const kernel::DeformationStack& stack) const {
  for (std::size_t i = 0; i < verdicts.size(); ++i) {
    if (verdicts[i] == kernel::Verdict::Valid) continue;
    std::string s = stage_label(stack, i) + ": " + std::string(kernel::to_string(verdicts[i]));
    const kernel::ValidityReport& r = certificate.stages[i];
    if (r.verdict != kernel::Verdict::Valid) {
      if (!r.folds.empty())
        s += " at " + format_point(r.folds.front().point) + ", det J = " + format_number(r.folds.front().det);
      else if (r.injectivity_witness)
        s += ": " + format_point(r.injectivity_witness->first) + " and " + format_point(r.injectivity_witness->second) +
             " have the same image";
      if (!r.rule.empty()) s += " (rule: " + r.rule + ")";
    } else if (i < fits.size() && !fits[i].fits) {
      s += ": " + describe_misfit(fits[i]);
    }
    return s;
  }
  return {};
}

std::string SolidValidity::message(const kernel::DeformationStack& stack) const {
  if (valid()) return {};
  if (certificate.verdict != kernel::Verdict::Valid) return "the stack is not certified valid (" + first_problem(stack) + ")";
  for (const StageFit& f : fits)
    if (!f.fits) return "the solid crosses the box of global " + stage_label(stack, f.stage) + " (" + describe_misfit(f) + ")";
  return "the stack is not certified valid (" + first_problem(stack) + ")";
}

namespace {

SolidValidity combine(kernel::StackReport certificate, std::vector<StageFit> fits) {
  SolidValidity v;
  v.certificate = std::move(certificate);
  v.fits = std::move(fits);
  v.verdict = v.certificate.verdict;
  for (std::size_t i = 0; i < v.certificate.stages.size(); ++i) {
    kernel::Verdict s = v.certificate.stages[i].verdict;
    if (i < v.fits.size() && !v.fits[i].fits) s = kernel::worse(s, kernel::Verdict::SolidOutsideLattice);
    v.verdicts.push_back(s);
    v.verdict = kernel::worse(v.verdict, s);
  }
  return v;
}

}  // namespace

namespace {

/// The stages that need the solid, certified within the box of its image (StageFit::domain) instead of alone.
void certify_within_domains(const kernel::DeformationStack& stack, const std::vector<StageFit>& fits,
                            const kernel::CertifyOptions& options, kernel::StackReport& certificate) {
  bool changed = false;
  for (std::size_t i = 0; i < fits.size() && i < certificate.stages.size(); ++i) {
    const kernel::Stage& st = stack.stage(i);
    if (!st.needs_solid() || !fits[i].domain) continue;
    kernel::CertifyOptions o = options;
    o.progress = nullptr;  // the stack's certificate has reported its progress already; this one is closed form
    certificate.stages[i] = st.certify_within(*fits[i].domain, o);
    changed = true;
  }
  if (!changed) return;
  certificate.verdict = kernel::Verdict::Valid;
  for (const kernel::ValidityReport& r : certificate.stages) certificate.verdict = kernel::worse(certificate.verdict, r.verdict);
}

}  // namespace

SolidValidity certify_for(const kernel::DeformationStack& stack, const Solid* solid,
                          const kernel::CertifyOptions& options) {
  kernel::StackReport certificate = stack.certify(options);
  std::vector<StageFit> fits = solid ? check_solid_fits(*solid, stack) : std::vector<StageFit>{};
  certify_within_domains(stack, fits, options, certificate);
  return combine(std::move(certificate), std::move(fits));
}

SolidValidity certify_for(const kernel::DeformationStack& stack, const HullCover& cover) {
  kernel::StackReport certificate = stack.certify();
  std::vector<StageFit> fits = check_solid_fits(cover, stack);
  certify_within_domains(stack, fits, {}, certificate);
  return combine(std::move(certificate), std::move(fits));
}

void require_certified(const kernel::DeformationStack& stack, const Solid& solid) {
  if (stack.empty()) return;
  SolidValidity v = certify_for(stack, &solid);
  if (!v.valid()) {
    const std::string message = v.message(stack);
    throw InvalidDeformation(std::move(v), message);
  }
}

void require_certified(const kernel::DeformationStack& stack, const HullCover& cover) {
  if (stack.empty()) return;
  SolidValidity v = certify_for(stack, cover);
  if (!v.valid()) {
    const std::string message = v.message(stack);
    throw InvalidDeformation(std::move(v), message);
  }
}

}  // namespace ffd::solids
