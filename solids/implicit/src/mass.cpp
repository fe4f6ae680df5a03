// Mass properties of a deformed implicit solid (docs/design.md §5): ∫_{F(Ω)} g dy = ∫_Ω g(F(x)) det J(x) dx with
// g in {1, y, y y^T}, by globally adaptive cubature over an octree of the source bounds.
//
// Cells are classified with the Lipschitz bound of phi (|phi(c)| > L * half diagonal: no surface inside):
// - outside: nothing to integrate;
// - inside: tensor Gauss-Legendre rules of two orders; the higher is the value, their difference the estimate;
// - boundary: a height-function rule after Saye (SIAM J. Sci. Comput. 37, 2015): the axis along which phi
//   varies fastest is the "height"; the base rectangle is split along the zero curves of phi on the cell's two
//   height faces, the base's base interval at the roots on the cell's edges, and on the resulting Gauss points
//   the roots of phi along each height line split it into inside/outside pieces integrated with 1D Gauss. The
//   estimate compares it with a lower-order rule and with a Lobatto-based rule whose lines lie on the cell's
//   side faces (Gauss lines never do, so both Gauss orders can miss a crease next to a face together);
//   a cell where no line meets the surface is decided by nested Lipschitz tests on sub-cells instead.
// The cell with the largest estimate is split into eight until the summed estimate meets the tolerance or a
// resource guard stops it; the reported error is the summed estimate (including cells left at maximum depth).
#include "ffd/kernel/quadrature.hpp"
#include "ffd/solids/implicit/solid.hpp"
#include "ffd/solids/core/validity.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <queue>
#include <vector>

namespace ffd::solids {
namespace {

struct GaussRule {
  std::vector<double> x;  // nodes on [0, 1]
  std::vector<double> w;  // weights summing to 1
};

GaussRule make_gauss(int n) {
  const kernel::LineRule& g = kernel::gauss_legendre_01(n);
  return {g.nodes, g.weights};
}

/// 5-point Gauss-Lobatto rule on [0, 1] (nodes include both ends; exact to degree 7).
const GaussRule& lobatto5() {
  static const GaussRule r = [] {
    GaussRule g;
    const double a = std::sqrt(3.0 / 7.0);
    for (double z : {-1.0, -a, 0.0, a, 1.0}) g.x.push_back(0.5 * (1.0 + z));
    for (double w : {1.0 / 10.0, 49.0 / 90.0, 32.0 / 45.0, 49.0 / 90.0, 1.0 / 10.0}) g.w.push_back(0.5 * w);
    return g;
  }();
  return r;
}

const GaussRule& gauss(int n) {
  static const std::array<GaussRule, 13> rules = [] {
    std::array<GaussRule, 13> a;
    for (int n = 1; n <= 12; ++n) a[n] = make_gauss(n);
    return a;
  }();
  return rules[std::clamp(n, 1, 12)];
}

/// Orders of the paired rules: the value uses kHigh, the estimate |Q_high - Q_low|.
constexpr int kHigh = 5;
constexpr int kLow = 4;
/// Sign samples per height line before root refinement (a line is split into this many segments).
constexpr int kLineSegments = 8;

struct Cell {
  Vec3 lo, hi;
  int depth = 0;
  Moments value;
  double error = 0.0;     // combined metric (volume units)
  double error_m0 = 0.0;  // volume part
  enum Kind : unsigned char { Outside, Inside, Boundary } kind = Outside;
};

struct ErrorLess {
  bool operator()(const Cell& a, const Cell& b) const { return a.error < b.error; }
};

Moments diff(const Moments& a, const Moments& b) {
  Moments d;
  d.m0 = a.m0 - b.m0;
  d.m1 = a.m1 - b.m1;
  d.m2 = a.m2 - b.m2;
  return d;
}

class Integrator {
 public:
  Integrator(const ImplicitFunction& f, const kernel::DeformationStack& stack, double length_scale)
      : f_(f), stack_(stack), ell_(length_scale) {}

  void add_point(const Vec3& x, double w, Moments& acc) const {
    Vec3 y;
    Mat3 J;
    if (stack_.empty()) {
      y = x;
      J.setIdentity();
    } else {
      stack_.map_and_jacobian(x, y, J);
    }
    const double d = w * J.determinant();
    acc.m0 += d;
    acc.m1 += d * y;
    acc.m2.noalias() += (d * y) * y.transpose();
  }

  Moments tensor(const Vec3& lo, const Vec3& hi, int n) const {
    const GaussRule& g = gauss(n);
    const Vec3 e = hi - lo;
    const double vol = e.prod();
    Moments acc;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          add_point(lo + Vec3(g.x[i] * e.x(), g.x[j] * e.y(), g.x[k] * e.z()), vol * g.w[i] * g.w[j] * g.w[k], acc);
    return acc;
  }

  /// Height-function rule of order n (Saye's dimension reduction, one level per axis). The height axis k3
  /// carries the roots of phi; the base rectangle is split along the zero curves of phi restricted to the
  /// cell's two k3-faces (so the base integrand is smooth on every piece), and the base's own base interval
  /// is split at the roots of those curves' restrictions to the rectangle's edges.
  /// `base` is the rule on the two base levels, `line` the rule along the height lines.
  Moments height(const Vec3& lo, const Vec3& hi, int k3, const Vec3& centre, const GaussRule& base,
                 const GaussRule& line, int& surface_hits) const {
    const GaussRule& g = base;
    const int n = static_cast<int>(base.x.size());
    // Second height axis: the one along which the face functions vary fastest at the face centres.
    const int b1 = (k3 + 1) % 3, b2 = (k3 + 2) % 3;
    Vec3 cb = centre, ct = centre;
    cb[k3] = lo[k3];
    ct[k3] = hi[k3];
    const double step = 1e-4 * (hi - lo).norm();
    const Vec3 gb = f_.gradient(cb, step), gt = f_.gradient(ct, step);
    const int k2 = std::abs(gb[b1]) + std::abs(gt[b1]) >= std::abs(gb[b2]) + std::abs(gt[b2]) ? b1 : b2;
    const int k1 = k2 == b1 ? b2 : b1;

    Moments acc;
    double br1[4 * kLineSegments + 2];
    int n1 = 0;
    br1[n1++] = lo[k1];
    // Level 1: roots along k1 of phi on the four edges (k3 in {lo,hi}) x (k2 in {lo,hi}).
    for (int e = 0; e < 4; ++e) {
      Vec3 p = centre;
      p[k3] = (e & 1) ? hi[k3] : lo[k3];
      p[k2] = (e & 2) ? hi[k2] : lo[k2];
      n1 = append_roots([&](double t) { Vec3 q = p; q[k1] = t; return f_.value(q); }, lo[k1], hi[k1], br1, n1);
    }
    br1[n1++] = hi[k1];
    std::sort(br1, br1 + n1);
    for (int i1 = 0; i1 + 1 < n1; ++i1) {
      const double a0 = br1[i1], a1 = br1[i1 + 1];
      if (!(a1 > a0)) continue;
      for (int q1 = 0; q1 < n; ++q1) {
        const double x1 = a0 + g.x[q1] * (a1 - a0);
        const double w1 = g.w[q1] * (a1 - a0);
        // Level 2: roots along k2 of phi on the two k3-faces, at this x1.
        double br2[2 * kLineSegments + 2];
        int n2 = 0;
        br2[n2++] = lo[k2];
        for (int e = 0; e < 2; ++e) {
          Vec3 p = centre;
          p[k1] = x1;
          p[k3] = e ? hi[k3] : lo[k3];
          n2 = append_roots([&](double t) { Vec3 q = p; q[k2] = t; return f_.value(q); }, lo[k2], hi[k2], br2, n2);
        }
        br2[n2++] = hi[k2];
        std::sort(br2, br2 + n2);
        for (int i2 = 0; i2 + 1 < n2; ++i2) {
          const double c0 = br2[i2], c1 = br2[i2 + 1];
          if (!(c1 > c0)) continue;
          for (int q2 = 0; q2 < n; ++q2) {
            Vec3 p = centre;
            p[k1] = x1;
            p[k2] = c0 + g.x[q2] * (c1 - c0);
            const double w12 = w1 * g.w[q2] * (c1 - c0);
            // Level 3: roots of phi along k3; inside pieces get the 1D rule.
            auto phi_at = [&](double t) { Vec3 q = p; q[k3] = t; return f_.value(q); };
            double br3[kLineSegments + 2];
            int n3 = 0;
            br3[n3++] = lo[k3];
            n3 = append_roots(phi_at, lo[k3], hi[k3], br3, n3);
            surface_hits += n3 - 1;
            br3[n3++] = hi[k3];
            for (int i3 = 0; i3 + 1 < n3; ++i3) {
              const double u0 = br3[i3], u1 = br3[i3 + 1];
              if (!(u1 > u0) || !(phi_at(0.5 * (u0 + u1)) < 0.0)) continue;
              for (std::size_t q3 = 0; q3 < line.x.size(); ++q3) {
                Vec3 x = p;
                x[k3] = u0 + line.x[q3] * (u1 - u0);
                add_point(x, w12 * line.w[q3] * (u1 - u0), acc);
              }
            }
          }
        }
      }
    }
    return acc;
  }

  void evaluate(Cell& c) const {
    const Vec3 centre = 0.5 * (c.lo + c.hi);
    const double r = 0.5 * (c.hi - c.lo).norm();
    const double v = f_.value(centre);
    const double L = f_.lipschitz();
    Moments hi, lo;
    if (v > L * r) {
      c.kind = Cell::Outside;
      c.value = Moments();
      c.error = c.error_m0 = 0.0;
      return;
    }
    if (v < -L * r) {
      c.kind = Cell::Inside;
      hi = tensor(c.lo, c.hi, kHigh);
      lo = tensor(c.lo, c.hi, kLow);
    } else {
      c.kind = Cell::Boundary;
      const Vec3 g = f_.gradient(centre, 1e-4 * r);
      int ax = 0;
      g.cwiseAbs().maxCoeff(&ax);
      int hits = 0;
      hi = height(c.lo, c.hi, ax, centre, gauss(kHigh), gauss(kHigh), hits);
      lo = height(c.lo, c.hi, ax, centre, gauss(kLow), gauss(kLow), hits);
      if (hits == 0) {
        // No height line met the surface, yet the Lipschitz bound allows it here: a small cap between the
        // lines, or no surface at all. Finer Lipschitz tests on nested 4x4x4 sub-cells (three levels) decide
        // most of the cell; each undecided sub-cell counts half, with half its integral as the estimate (its
        // true share lies between none and all of it), and the cell is split further if that is too much.
        constexpr int kSub = 4;
        constexpr int kLevels = 3;
        struct Sub {
          Vec3 lo, size;
          int level;
        };
        std::vector<Sub> work{{c.lo, c.hi - c.lo, 0}};
        Moments certain, undecided;
        while (!work.empty()) {
          const Sub w = work.back();
          work.pop_back();
          const Vec3 sub = w.size / kSub;
          const double rs = 0.5 * sub.norm();
          for (int i = 0; i < kSub; ++i)
            for (int j = 0; j < kSub; ++j)
              for (int k = 0; k < kSub; ++k) {
                const Vec3 slo = w.lo + sub.cwiseProduct(Vec3(i, j, k));
                const double vs = f_.value(slo + 0.5 * sub);
                if (vs < -L * rs)
                  certain += tensor(slo, slo + sub, w.level == 0 ? 2 : 1);
                else if (!(vs > L * rs)) {
                  if (w.level + 1 < kLevels)
                    work.push_back({slo, sub, w.level + 1});
                  else
                    add_point(slo + 0.5 * sub, 0.5 * sub.prod(), undecided);
                }
              }
        }
        c.value = certain;
        c.value += undecided;
        c.error_m0 = std::abs(undecided.m0);
        c.error = c.error_m0 + undecided.m1.norm() / ell_ + undecided.m2.norm() / (ell_ * ell_);
        return;
      }
      // A third rule puts Lobatto nodes on the base levels: its lines run along the cell's side faces, so a
      // crease or a strongly curved patch in the thin strip beside them, which no Gauss line of either order
      // passes through, still shows up as a difference. The estimate is the larger difference.
      const Moments lob = height(c.lo, c.hi, ax, centre, lobatto5(), gauss(kLow), hits);
      if (std::abs(diff(hi, lob).m0) > std::abs(diff(hi, lo).m0)) lo = lob;
    }
    c.value = hi;
    const Moments d = diff(hi, lo);
    c.error_m0 = std::abs(d.m0);
    c.error = c.error_m0 + d.m1.norm() / ell_ + d.m2.norm() / (ell_ * ell_);
  }

 private:
  /// Appends to br[] (from index nb) the sign changes of fn on (t0, t1), sampled on kLineSegments segments and
  /// refined; returns the new count. Roots come out in increasing order.
  template <class Fn>
  static int append_roots(const Fn& fn, double t0, double t1, double* br, int nb) {
    double tp = t0, vp = fn(t0);
    for (int s = 1; s <= kLineSegments; ++s) {
      const double t = t0 + (t1 - t0) * s / kLineSegments;
      const double v = fn(t);
      if ((vp < 0.0) != (v < 0.0)) br[nb++] = root(fn, tp, t, vp, v);
      tp = t;
      vp = v;
    }
    return nb;
  }

  template <class Fn>
  static double root(const Fn& fn, double a, double b, double fa, double fb) {
    // Illinois variant of regula falsi: superlinear, always bracketing.
    const double tol = 1e-15 * std::max(std::abs(a), std::abs(b)) + 1e-300;
    int side = 0;
    double c = a;
    for (int it = 0; it < 100 && std::abs(b - a) > tol; ++it) {
      c = (fa * b - fb * a) / (fa - fb);
      if (!(c > std::min(a, b) && c < std::max(a, b))) c = 0.5 * (a + b);
      const double fc = fn(c);
      if (fc == 0.0) return c;
      if ((fc < 0.0) == (fb < 0.0)) {
        b = c;
        fb = fc;
        if (side == -1) fa *= 0.5;
        side = -1;
      } else {
        a = c;
        fa = fc;
        if (side == 1) fb *= 0.5;
        side = 1;
      }
    }
    return c;
  }

  const ImplicitFunction& f_;
  const kernel::DeformationStack& stack_;
  double ell_;
};

}  // namespace

MassProperties ImplicitSolid::mass_properties(const kernel::DeformationStack& stack, const MassOptions& options) const {
  return mass_properties(stack, options, nullptr);
}

MassProperties ImplicitSolid::mass_properties(const kernel::DeformationStack& stack, const MassOptions& options,
                                              ImplicitQuadratureReport* report) const {
  if (!std::isfinite(options.density)) throw kernel::InvalidArgument("mass properties: density must be finite");
  const Box3 b = function_.bounds();
  ImplicitQuadratureReport rep;
  if (b.empty()) {
    MassProperties mp = mass_properties_from_moments(Moments(), options.density);
    mp.method = "adaptive_octree_quadrature";
    rep.converged = true;
    if (report) *report = rep;
    return mp;
  }
  // The one contract of operations on deformed solids (ffd/solids/core/validity.hpp, docs/design.md §5).
  if (!options.assume_valid) require_certified(stack, *this);
  const ImplicitQuadratureOptions& q = quadrature_;
  // Slightly enlarged bounds, so the surface never lies exactly on the domain's faces.
  const Vec3 pad = Vec3::Constant(1e-6 * b.diagonal());
  const Vec3 lo = b.lo - pad, hi = b.hi + pad;
  const Vec3 ext = hi - lo;
  const double cell = ext.maxCoeff() / std::max(1, q.initial_cells);
  const Eigen::Vector3i n = (ext / cell).array().ceil().cast<int>().cwiseMax(1);
  const Vec3 step(ext.x() / n.x(), ext.y() / n.y(), ext.z() / n.z());
  const double ell = std::max(b.diagonal(), std::max(b.lo.norm(), b.hi.norm()));
  Integrator integ(function_, stack, ell);

  std::vector<Cell> initial;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        Cell c;
        c.lo = lo + step.cwiseProduct(Vec3(i, j, k));
        c.hi = c.lo + step;
        initial.push_back(c);
      }
  tbb::parallel_for(std::size_t(0), initial.size(), [&](std::size_t i) { integ.evaluate(initial[i]); });
  rep.cells_evaluated += initial.size();

  std::priority_queue<Cell, std::vector<Cell>, ErrorLess> heap;
  Moments finished;  // cells no longer refined
  double finished_err = 0.0, finished_err_m0 = 0.0;
  auto count = [&](const Cell& c) {
    if (c.kind == Cell::Inside) ++rep.inside_cells;
    if (c.kind == Cell::Boundary) ++rep.boundary_cells;
  };
  Moments total;
  double total_err = 0.0;
  auto file = [&](const Cell& c) {
    count(c);
    total += c.value;
    total_err += c.error;
    if (c.error > 0.0)
      heap.push(c);
    else
      finished += c.value;
  };
  for (const Cell& c : initial) file(c);

  const double tol_rel = std::max(q.relative_tolerance, options.relative_tolerance);
  std::vector<Cell> batch, children;
  while (!heap.empty()) {
    const double target = tol_rel * std::abs(total.m0);
    if (total_err <= target) {
      rep.converged = true;
      break;
    }
    if (rep.cells_evaluated >= q.max_cells) break;
    if (options.progress && !options.progress(std::min(1.0, double(rep.cells_evaluated) / double(q.max_cells))))
      throw Cancelled();
    // Split the worst cells, several at a time so both cores have work.
    const std::size_t want = std::clamp<std::size_t>(heap.size() / 8, 8, 512);
    batch.clear();
    while (!heap.empty() && batch.size() < want) {
      Cell c = heap.top();
      heap.pop();
      total = diff(total, c.value);
      total_err -= c.error;
      if (c.depth >= q.max_depth) {
        // Unresolved: its value and estimate stay in the result.
        ++rep.unresolved_cells;
        finished += c.value;
        finished_err += c.error;
        finished_err_m0 += c.error_m0;
        total += c.value;
        total_err += c.error;
        continue;
      }
      batch.push_back(c);
    }
    children.resize(8 * batch.size());
    for (std::size_t p = 0; p < batch.size(); ++p) {
      const Vec3 mid = 0.5 * (batch[p].lo + batch[p].hi);
      for (int o = 0; o < 8; ++o) {
        Cell& ch = children[8 * p + o];
        for (int a = 0; a < 3; ++a) {
          const bool upper = (o >> a) & 1;
          ch.lo[a] = upper ? mid[a] : batch[p].lo[a];
          ch.hi[a] = upper ? batch[p].hi[a] : mid[a];
        }
        ch.depth = batch[p].depth + 1;
      }
    }
    tbb::parallel_for(std::size_t(0), children.size(), [&](std::size_t i) { integ.evaluate(children[i]); });
    rep.cells_evaluated += children.size();
    for (const Cell& c : children) file(c);
  }
  // Final sums from scratch (no drift from the running subtraction).
  Moments sum = finished;
  double err_m0 = finished_err_m0;
  while (!heap.empty()) {
    sum += heap.top().value;
    err_m0 += heap.top().error_m0;
    heap.pop();
  }
  (void)finished_err;
  MassProperties mp = mass_properties_from_moments(sum, options.density);
  mp.method = "adaptive_octree_quadrature";
  // Floor: rounding of the summed cell values.
  constexpr double kRoundingFloor = 1e-14;
  mp.error_estimate = sum.m0 != 0.0 ? std::max(err_m0 / std::abs(sum.m0), kRoundingFloor) : err_m0;
  rep.error_estimate_abs = err_m0;
  if (report) *report = rep;
  return mp;
}

}  // namespace ffd::solids
