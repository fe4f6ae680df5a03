// The path certificate of an edit (edit.hpp, docs/certificates.md "Edits as paths").
//
// Along P(t) = (1 - t) P_a + t P_b each column of the lattice Jacobian is linear in t, so det J is a cubic in t whose
// Bernstein coefficients on [0, 1] are the blossom values
//   b_0 = det[a a a],  b_1 = (det[b a a] + det[a b a] + det[a a b]) / 3,
//   b_2 = (det[a b b] + det[b a b] + det[b b a]) / 3,  b_3 = det[b b b]
// (det[x y z]: the s-column of lattice x, t of y, u of z), each a trivariate Bernstein polynomial in stu. Together
// they are the tensor Bernstein form of det J in (s, t, u, path t): all coefficients positive (minus a rounding bound)
// proves det J > 0 on the box for every t of the interval. Otherwise the box of (s, t, u, path t) is halved, along the
// direction whose neighbouring coefficients differ most, by de Casteljau, depth first with the earlier half of the path first.
// Corner coefficients of b_0 and b_3 are true values of det J at the interval's ends: one <= 0 is a fold.
//
// t* is the largest fraction such that every sub-box meeting [0, t*) was proven positive: a sub-box that folds at its
// start, or cannot be decided within the budget, lowers t* to its start; one that folds only at its end lowers it to
// that end and is halved. Sub-boxes starting at or after t* are not examined.
#include "det_polynomial.hpp"

#include "ffd/kernel/stages/bernstein/edit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ffd::kernel {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
using P3 = BernsteinPoly3;

struct PathBox {
  std::array<P3, 4> b;    // Bernstein coefficients in the path parameter, each a polynomial in stu
  std::array<P3, 4> abs;  // their rounding companions
  Vec3 lo, hi;            // stu sub-box
  double t0, t1;          // path interval
  int depth_stu, depth_t;
};

P3 lin(const P3& a, double wa, const P3& b, double wb) { return P3::sum(a.scaled(wa), b.scaled(wb)); }

PathBox initial_box(const BernsteinLattice& a, const BernsteinLattice& b) {
  PathBox box;
  detail::path_det_blossom(a, b, box.b, box.abs);
  box.lo = Vec3::Zero();
  box.hi = Vec3::Ones();
  box.t0 = 0.0;
  box.t1 = 1.0;
  box.depth_stu = box.depth_t = 0;
  return box;
}

// de Casteljau halving of a cubic with polynomial coefficients.
void split_cubic(const std::array<P3, 4>& c, std::array<P3, 4>& left, std::array<P3, 4>& right) {
  const P3 c01 = lin(c[0], 0.5, c[1], 0.5), c12 = lin(c[1], 0.5, c[2], 0.5), c23 = lin(c[2], 0.5, c[3], 0.5);
  const P3 c012 = lin(c01, 0.5, c12, 0.5), c123 = lin(c12, 0.5, c23, 0.5);
  const P3 mid = lin(c012, 0.5, c123, 0.5);
  left = {c[0], c01, c012, mid};
  right = {mid, c123, c23, c[3]};
}

void split_path(const PathBox& box, PathBox& left, PathBox& right) {
  left = right = PathBox{{}, {}, box.lo, box.hi, box.t0, box.t1, box.depth_stu, box.depth_t + 1};
  split_cubic(box.b, left.b, right.b);
  split_cubic(box.abs, left.abs, right.abs);
  const double mid = 0.5 * (box.t0 + box.t1);
  left.t1 = mid;
  right.t0 = mid;
}

void split_stu(const PathBox& box, int dir, PathBox& left, PathBox& right) {
  left = right = PathBox{{}, {}, box.lo, box.hi, box.t0, box.t1, box.depth_stu + 1, box.depth_t};
  for (int k = 0; k < 4; ++k) {
    std::tie(left.b[k], right.b[k]) = box.b[k].split(dir, 0.5);
    std::tie(left.abs[k], right.abs[k]) = box.abs[k].split(dir, 0.5);
  }
  const double mid = 0.5 * (box.lo[dir] + box.hi[dir]);
  left.hi[dir] = mid;
  right.lo[dir] = mid;
}

// The direction whose halving helps most: the largest difference of neighbouring coefficients along it (the
// coefficients are those of the sub-box reparametrised to the unit box, so they already scale with its widths).
// 0, 1, 2: s, t, u; 3: the path parameter.
int split_direction(const PathBox& box) {
  double var[4] = {0, 0, 0, 0};
  for (int k = 0; k < 4; ++k) {
    const P3& p = box.b[k];
    const Degree& d = p.degree();
    for (int i = 0; i <= d[0]; ++i)
      for (int j = 0; j <= d[1]; ++j)
        for (int l = 0; l <= d[2]; ++l) {
          const double c = p(i, j, l);
          if (i < d[0]) var[0] = std::max(var[0], std::abs(p(i + 1, j, l) - c));
          if (j < d[1]) var[1] = std::max(var[1], std::abs(p(i, j + 1, l) - c));
          if (l < d[2]) var[2] = std::max(var[2], std::abs(p(i, j, l + 1) - c));
          if (k < 3) var[3] = std::max(var[3], std::abs(box.b[k + 1](i, j, l) - c));
        }
  }
  int best = 3;
  for (int a = 0; a < 3; ++a)
    if (var[a] > var[best]) best = a;
  return best;
}

}  // namespace

PathCertificate certify_path(const BernsteinLattice& from, const BernsteinLattice& to, const PathOptions& options) {
  PathCertificate cert;
  PathBox root = initial_box(from, to);  // throws on a frame or degree mismatch
  const Degree d = root.b[0].degree();
  const int maxdeg = std::max({d[0], d[1], d[2]});
  const double base = from.det_rounding_factor();
  const Frame& frame = from.frame();

  ProgressReporter reporter(options.progress, 1);
  double last_progress = -1.0;
  double decided = 0.0;  // measure of the (s, t, u, path t) sub-boxes decided
  auto report = [&] {
    if (!options.progress) return;
    const double f = std::min(1.0, std::max(decided, double(cert.boxes_examined) / double(std::max(1L, options.max_boxes))));
    if (f <= last_progress) return;
    last_progress = f;
    reporter.report(f);
    reporter.throw_if_cancelled();
  };

  double limit = 1.0;  // t*: every sub-box meeting [0, limit) is proven, so far
  bool undecided = false, budget_spent = false;
  double lower = std::numeric_limits<double>::infinity();
  std::vector<PathBox> stack;
  stack.push_back(std::move(root));
  while (!stack.empty()) {
    PathBox box = std::move(stack.back());
    stack.pop_back();
    if (box.t0 >= limit) continue;  // beyond t*: not needed
    ++cert.boxes_examined;
    const int depth = box.depth_stu + box.depth_t;
    // Rounding: the blossom products and averages, (maxdeg+1) roundings per stu halving, 3 per path halving.
    double maxabs = 0.0, minc = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
      maxabs = std::max(maxabs, box.abs[k].max_abs_coefficient());
      minc = std::min(minc, box.b[k].min_coefficient());
    }
    const double err = kEps * (base + 8.0 + 2.0 * box.depth_stu * (maxdeg + 1) + 4.0 * box.depth_t) * maxabs;
    if (minc - err > 0.0) {
      lower = std::min(lower, minc - err);
      decided += (box.hi - box.lo).prod() * (box.t1 - box.t0);
      report();
      continue;
    }
    // A corner of the first or last coefficient polynomial at or below rounding: a fold at that end of the interval.
    double worst = std::numeric_limits<double>::infinity(), worst_t = box.t1;
    Vec3 worst_stu = Vec3::Zero();
    for (int end = 0; end < 2; ++end) {
      const P3& p = box.b[end == 0 ? 0 : 3];
      for (int c = 0; c < 8; ++c) {
        const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1;
        const double v = p.corner(ci, cj, ck);
        const double t = end == 0 ? box.t0 : box.t1;
        if (v <= err && (t < worst_t || (t == worst_t && v < worst))) {
          worst = v;
          worst_t = t;
          worst_stu = Vec3(ci ? box.hi[0] : box.lo[0], cj ? box.hi[1] : box.lo[1], ck ? box.hi[2] : box.lo[2]);
        }
      }
    }
    if (worst <= err) {
      if (!cert.fold_t || worst_t < *cert.fold_t || (worst_t == *cert.fold_t && worst < cert.fold->det)) {
        cert.fold_t = worst_t;
        cert.fold = Fold{frame.to_world(worst_stu), worst};
      }
      limit = std::min(limit, worst_t);
      if (worst_t <= box.t0) continue;  // folds where the interval starts: nothing of it can be proven
      // folds only at its end: the earlier part may still be proven
    }
    if (depth >= options.max_depth || cert.boxes_examined >= options.max_boxes) {
      undecided = true;
      budget_spent = budget_spent || cert.boxes_examined >= options.max_boxes;
      limit = std::min(limit, box.t0);
      continue;
    }
    PathBox first, second;
    const int dir = split_direction(box);
    if (dir == 3) {
      split_path(box, first, second);
    } else {
      split_stu(box, dir, first, second);
    }
    // Depth first, the earlier part of the path on top.
    stack.push_back(std::move(second));
    stack.push_back(std::move(first));
  }

  cert.t_star = limit;
  if (limit > 0.0) cert.min_det_lower_bound = lower;
  std::ostringstream why;
  if (limit >= 1.0 && !cert.fold_t && !undecided) {
    cert.verdict = Verdict::Valid;
    why << "det J > 0 proven on the whole box for every t in [0, 1] (" << cert.boxes_examined << " sub-boxes)";
  } else if (cert.fold_t) {
    cert.verdict = Verdict::Fold;
    why << "det J = " << cert.fold->det << " at t = " << *cert.fold_t << "; det J > 0 proven for t in [0, " << limit << "]";
    if (budget_spent) why << " (between them the budget of " << options.max_boxes << " sub-boxes ran out)";
  } else {
    cert.verdict = Verdict::Undecided;
    why << "det J > 0 proven for t in [0, " << limit << "]; the rest was not decided within "
        << (budget_spent ? std::to_string(options.max_boxes) + " sub-boxes" : "depth " + std::to_string(options.max_depth));
  }
  cert.detail = why.str();
  if (options.progress) {
    reporter.report(1.0);
    reporter.throw_if_cancelled();
  }
  return cert;
}

}  // namespace ffd::kernel
