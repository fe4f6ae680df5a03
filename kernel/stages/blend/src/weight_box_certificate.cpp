// The weight-box certificate of a blend (blend.hpp, docs/certificates.md "Blend weight boxes").
//
// Over the box w_k = lo_k + τ_k (hi_k - lo_k), τ in [0,1]^K, each column of the lattice Jacobian is affine in τ, so
// it is exactly its own multilinear interpolant: a tensor Bernstein polynomial of degree 1 in every τ_k whose
// coefficients are the column at the box's corners a in {0,1}^K (the difference nets of P at the corner poses).
// det J = Fs · (Ft × Fu) is the product of three of them, so its tensor Bernstein form of degree 3 in every τ_k has,
// by the product rule B^1_a B^1_b B^1_c = B^3_{a+b+c} / Π_k C(3, a_k + b_k + c_k), the coefficients
//
//   c_I = (1 / N_I) Σ_{a + b + c = I} det[Fs(a) Ft(b) Fu(c)],   N_I = Π_k C(3, I_k)  (the number of terms),
//
// each a trivariate Bernstein polynomial in stu of degree (3l-1, 3m-1, 3n-1). For K = 1 it is the blossom of the path
// certificate (kernel/stages/bernstein/src/path_certificate.cpp). All coefficients positive (minus a rounding bound)
// proves det J > 0 for every stu and every pose of the box; otherwise the box of (stu, τ) is halved by de Casteljau
// along the direction whose neighbouring coefficients differ most, depth first. The coefficients at a τ corner
// (every I_k in {0, 3}) and an stu corner are true values of det J at that pose and point: one <= the rounding bound
// is a fold, reported with its pose.
//
// Rounding (the model of the lattice certificate, certificate.cpp): the corner difference nets are formed as
// D = Db + Σ_k w_k Dk from the differences of the base and of the shapes, with |D_computed - D| <= ρ G coefficient-wise,
// G = |Db| + Σ_k max(|lo_k|, |hi_k|) |Dk|, ρ = (K + 4) eps; then every mixed determinant, and so every c_I, is bounded
// in absolute value by the companion C = |det|[G G G] (products of absolute values), and
//   |c_I computed - c_I| <= eps (det_rounding_factor + N_I + 1 + 3.1 (K + 4) + 8) max C
// plus, as in the path certificate, 2 (maxdeg + 1) eps max C per stu halving and 4 eps max C per weight halving.
#include "checks.hpp"

#include "ffd/kernel/stages/blend/blend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>
#include <vector>

namespace ffd::kernel {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
using P3 = BernsteinPoly3;
using Column = std::array<P3, 3>;

// The three coordinate components of d * (net_{i+1} - net_i) along `dir` (degree drops by one there).
Column difference_net(const std::vector<Vec3>& net, const Degree& d, int dir) {
  Degree dd = d;
  dd[dir] -= 1;
  Column comp{P3(dd), P3(dd), P3(dd)};
  auto at = [&](int i, int j, int k) -> const Vec3& { return net[(i * (d[1] + 1) + j) * (d[2] + 1) + k]; };
  for (int i = 0; i <= dd[0]; ++i)
    for (int j = 0; j <= dd[1]; ++j)
      for (int k = 0; k <= dd[2]; ++k) {
        int n[3] = {i, j, k};
        n[dir] += 1;
        const Vec3 diff = d[dir] * (at(n[0], n[1], n[2]) - at(i, j, k));
        for (int c = 0; c < 3; ++c) comp[c](i, j, k) = diff[c];
      }
  return comp;
}

// a + f b, component-wise on the coefficients (same degrees); |.| of b when `absolute`.
void add_scaled(Column& a, const Column& b, double f, bool absolute) {
  for (int c = 0; c < 3; ++c) {
    std::vector<double>& x = a[c].coeffs();
    const std::vector<double>& y = b[c].coeffs();
    for (std::size_t p = 0; p < x.size(); ++p) x[p] += f * (absolute ? std::abs(y[p]) : y[p]);
  }
}

Column absolute_of(const Column& a) {
  Column r = a;
  for (P3& p : r)
    for (double& v : p.coeffs()) v = std::abs(v);
  return r;
}

P3 add(const P3& a, const P3& b) { return P3::sum(a, b); }
P3 sub(const P3& a, const P3& b) { return P3::sum(a, b.scaled(-1.0)); }

// b × c; with sums in place of differences when `absolute` (the companion of columns of absolute values).
Column cross_of(const Column& b, const Column& c, bool absolute) {
  auto cross_c = [&](int p, int q) {
    const P3 x = P3::product(b[p], c[q]);
    const P3 y = P3::product(b[q], c[p]);
    return absolute ? add(x, y) : sub(x, y);
  };
  return {cross_c(1, 2), cross_c(2, 0), cross_c(0, 1)};
}

P3 dot_of(const Column& a, const Column& bc, double scale) {
  return add(add(P3::product(a[0], bc[0]), P3::product(a[1], bc[1])), P3::product(a[2], bc[2])).scaled(scale);
}

// A sub-box of (stu, τ): the 4^K coefficient polynomials (index Σ_k I_k 4^k) and the companion of stu only.
struct WeightBox {
  std::vector<P3> c;
  P3 abs;
  Vec3 lo, hi;                  // stu sub-box
  std::vector<double> t0, t1;   // τ sub-box, per active shape
  int depth_stu = 0, depth_w = 0;
};

int pow4(int k) { return 1 << (2 * k); }

// Splits along τ_k at 1/2: de Casteljau on each line of 4 coefficients along k.
void split_weight(const WeightBox& box, int k, int K, WeightBox& left, WeightBox& right) {
  left = right = WeightBox{box.c, box.abs, box.lo, box.hi, box.t0, box.t1, box.depth_stu, box.depth_w + 1};
  const int stride = pow4(k);
  const int n = pow4(K);
  auto lin = [](const P3& a, const P3& b) { return P3::sum(a.scaled(0.5), b.scaled(0.5)); };
  for (int base = 0; base < n; ++base) {
    if ((base / stride) % 4 != 0) continue;  // the start of a line along k
    const P3& c0 = box.c[base];
    const P3& c1 = box.c[base + stride];
    const P3& c2 = box.c[base + 2 * stride];
    const P3& c3 = box.c[base + 3 * stride];
    const P3 c01 = lin(c0, c1), c12 = lin(c1, c2), c23 = lin(c2, c3);
    const P3 c012 = lin(c01, c12), c123 = lin(c12, c23);
    const P3 mid = lin(c012, c123);
    left.c[base + stride] = c01;
    left.c[base + 2 * stride] = c012;
    left.c[base + 3 * stride] = mid;
    right.c[base] = mid;
    right.c[base + stride] = c123;
    right.c[base + 2 * stride] = c23;
  }
  const double m = 0.5 * (box.t0[k] + box.t1[k]);
  left.t1[k] = m;
  right.t0[k] = m;
}

void split_stu(const WeightBox& box, int dir, WeightBox& left, WeightBox& right) {
  left = right = WeightBox{{}, {}, box.lo, box.hi, box.t0, box.t1, box.depth_stu + 1, box.depth_w};
  left.c.resize(box.c.size());
  right.c.resize(box.c.size());
  for (std::size_t q = 0; q < box.c.size(); ++q) std::tie(left.c[q], right.c[q]) = box.c[q].split(dir, 0.5);
  std::tie(left.abs, right.abs) = box.abs.split(dir, 0.5);
  const double m = 0.5 * (box.lo[dir] + box.hi[dir]);
  left.hi[dir] = m;
  right.lo[dir] = m;
}

// 0..2: s, t, u; 3 + k: τ_k. The largest difference of neighbouring coefficients along it.
int split_direction(const WeightBox& box, int K) {
  std::vector<double> var(3 + K, 0.0);
  const int n = pow4(K);
  for (int q = 0; q < n; ++q) {
    const P3& p = box.c[q];
    const Degree& d = p.degree();
    for (int i = 0; i <= d[0]; ++i)
      for (int j = 0; j <= d[1]; ++j)
        for (int l = 0; l <= d[2]; ++l) {
          const double v = p(i, j, l);
          if (i < d[0]) var[0] = std::max(var[0], std::abs(p(i + 1, j, l) - v));
          if (j < d[1]) var[1] = std::max(var[1], std::abs(p(i, j + 1, l) - v));
          if (l < d[2]) var[2] = std::max(var[2], std::abs(p(i, j, l + 1) - v));
        }
    for (int k = 0; k < K; ++k) {
      if ((q / pow4(k)) % 4 == 3) continue;
      const std::vector<double>& a = p.coeffs();
      const std::vector<double>& b = box.c[q + pow4(k)].coeffs();
      for (std::size_t e = 0; e < a.size(); ++e) var[3 + k] = std::max(var[3 + k], std::abs(b[e] - a[e]));
    }
  }
  return static_cast<int>(std::max_element(var.begin(), var.end()) - var.begin());
}

std::string interval_string(double lo, double hi) {
  std::ostringstream out;
  out.precision(6);
  out << "[" << lo << ", " << hi << "]";
  return out.str();
}

std::string box_string(const std::vector<WeightInterval>& box) {
  std::string s = "[";
  for (std::size_t k = 0; k < box.size(); ++k) s += (k ? ", " : "") + interval_string(box[k].lo, box[k].hi);
  return s + "]";
}

}  // namespace

WeightBoxCertificate certify_weight_box(const BernsteinLattice& base, const std::vector<BlendShape>& shapes,
                                        const std::vector<WeightInterval>& box, const CertifyOptions& options) {
  detail::check_blend_shapes(base, shapes);
  detail::check_weight_box(box, shapes.size());
  WeightBoxCertificate cert;
  const int Ktotal = static_cast<int>(shapes.size());
  // The shapes whose interval has width: the others are fixed at lo and enter every corner alike.
  std::vector<int> active;
  for (int k = 0; k < Ktotal; ++k)
    if (box[k].hi > box[k].lo) active.push_back(k);
  const int K = static_cast<int>(active.size());
  if (K > kMaxWeightBoxShapes) {
    cert.verdict = Verdict::Undecided;
    cert.failed_box = box;
    cert.detail = "not decided: " + std::to_string(K) + " weights vary over the box, the weight-box certificate takes at "
                  "most " + std::to_string(kMaxWeightBoxShapes) + " (fix the others with lo = hi)";
    return cert;
  }

  const Degree& deg = base.degree();
  const double inv_det_m = 1.0 / base.frame().det_axes();
  const int ncorners = 1 << K;

  // Columns at the 2^K corner poses and the one companion column G per direction.
  std::array<std::vector<Column>, 3> col;
  std::array<Column, 3> G;
  for (int dir = 0; dir < 3; ++dir) {
    const Column db = difference_net(base.control_points(), deg, dir);
    std::vector<Column> dk;
    dk.reserve(Ktotal);
    for (int k = 0; k < Ktotal; ++k) dk.push_back(difference_net(shapes[k].displacements, deg, dir));
    Column fixed = db;  // the base plus the fixed shapes at lo
    G[dir] = absolute_of(db);
    for (int k = 0; k < Ktotal; ++k) {
      add_scaled(G[dir], dk[k], std::max(std::abs(box[k].lo), std::abs(box[k].hi)), true);
      if (box[k].hi <= box[k].lo && box[k].lo != 0.0) add_scaled(fixed, dk[k], box[k].lo, false);
    }
    col[dir].assign(ncorners, fixed);
    for (int a = 0; a < ncorners; ++a)
      for (int q = 0; q < K; ++q) {
        const double w = (a >> q) & 1 ? box[active[q]].hi : box[active[q]].lo;
        if (w != 0.0) add_scaled(col[dir][a], dk[active[q]], w, false);
      }
  }

  WeightBox root;
  root.lo = Vec3::Zero();
  root.hi = Vec3::Ones();
  root.t0.assign(K, 0.0);
  root.t1.assign(K, 1.0);
  root.abs = dot_of(G[0], cross_of(G[1], G[2], true), std::abs(inv_det_m));
  const int ncoef = pow4(K);
  root.c.assign(ncoef, P3(root.abs.degree()));
  std::vector<int> terms(ncoef, 0);
  {
    std::vector<Column> tu(static_cast<std::size_t>(ncorners) * ncorners);
    for (int b = 0; b < ncorners; ++b)
      for (int c = 0; c < ncorners; ++c) tu[b * ncorners + c] = cross_of(col[1][b], col[2][c], false);
    for (int a = 0; a < ncorners; ++a)
      for (int b = 0; b < ncorners; ++b)
        for (int c = 0; c < ncorners; ++c) {
          int I = 0;
          for (int q = 0; q < K; ++q) I += (((a >> q) & 1) + ((b >> q) & 1) + ((c >> q) & 1)) * pow4(q);
          const P3 det = dot_of(col[0][a], tu[b * ncorners + c], inv_det_m);
          std::vector<double>& acc = root.c[I].coeffs();
          for (std::size_t e = 0; e < acc.size(); ++e) acc[e] += det.coeffs()[e];
          ++terms[I];
        }
  }
  int max_terms = 1;
  for (int I = 0; I < ncoef; ++I) {
    root.c[I] = root.c[I].scaled(1.0 / terms[I]);
    max_terms = std::max(max_terms, terms[I]);
  }

  const Degree d = root.abs.degree();
  const int maxdeg = std::max({d[0], d[1], d[2]});
  const double base_factor = base.det_rounding_factor() + max_terms + 1 + 3.1 * (Ktotal + 4) + 8.0;
  const Frame& frame = base.frame();
  auto pose_of = [&](const WeightBox& b, unsigned corner) {
    std::vector<double> w(Ktotal);
    for (int k = 0; k < Ktotal; ++k) w[k] = box[k].lo;
    for (int q = 0; q < K; ++q) {
      const double t = (corner >> q) & 1 ? b.t1[q] : b.t0[q];
      const WeightInterval& iv = box[active[q]];
      w[active[q]] = t >= 1.0 ? iv.hi : iv.lo + t * (iv.hi - iv.lo);
    }
    return w;
  };
  auto sub_box = [&](const WeightBox& b) {
    std::vector<WeightInterval> s = box;
    for (int q = 0; q < K; ++q) {
      const WeightInterval& iv = box[active[q]];
      s[active[q]] = {iv.lo + b.t0[q] * (iv.hi - iv.lo), b.t1[q] >= 1.0 ? iv.hi : iv.lo + b.t1[q] * (iv.hi - iv.lo)};
    }
    return s;
  };

  ProgressReporter reporter(options.progress, 1);
  double last_progress = -1.0, decided = 0.0;
  auto report = [&] {
    if (!options.progress) return;
    const double f = std::min(1.0, std::max(decided, double(cert.boxes_examined) / double(std::max(1L, options.max_boxes))));
    if (f <= last_progress) return;
    last_progress = f;
    reporter.report(f);
    reporter.throw_if_cancelled();
  };
  auto volume = [&](const WeightBox& b) {
    double v = (b.hi - b.lo).prod();
    for (int q = 0; q < K; ++q) v *= b.t1[q] - b.t0[q];
    return v;
  };

  double lower = std::numeric_limits<double>::infinity();
  bool undecided = false, budget_spent = false;
  std::vector<WeightBox> stack;
  stack.push_back(std::move(root));
  while (!stack.empty()) {
    WeightBox b = std::move(stack.back());
    stack.pop_back();
    ++cert.boxes_examined;
    const double err = kEps * (base_factor + 2.0 * b.depth_stu * (maxdeg + 1) + 4.0 * b.depth_w) * b.abs.max_abs_coefficient();
    double minc = std::numeric_limits<double>::infinity();
    for (const P3& p : b.c) minc = std::min(minc, p.min_coefficient());
    if (minc - err > 0.0) {
      lower = std::min(lower, minc - err);
      decided += volume(b);
      report();
      continue;
    }
    // The τ corners (every I_k in {0, 3}) at the stu corners: true values of det J, up to err.
    double worst = std::numeric_limits<double>::infinity();
    unsigned worst_corner = 0;
    Vec3 worst_stu = Vec3::Zero();
    for (unsigned corner = 0; corner < static_cast<unsigned>(ncorners); ++corner) {
      int I = 0;
      for (int q = 0; q < K; ++q) I += ((corner >> q) & 1) * 3 * pow4(q);
      for (int s = 0; s < 8; ++s) {
        const int ci = s & 1, cj = (s >> 1) & 1, ck = (s >> 2) & 1;
        const double v = b.c[I].corner(ci, cj, ck);
        if (v < worst) {
          worst = v;
          worst_corner = corner;
          worst_stu = Vec3(ci ? b.hi[0] : b.lo[0], cj ? b.hi[1] : b.lo[1], ck ? b.hi[2] : b.lo[2]);
        }
      }
    }
    if (worst <= err) {
      cert.verdict = Verdict::Fold;
      cert.fold_weights = pose_of(b, worst_corner);
      cert.fold = Fold{frame.to_world(worst_stu), worst};
      cert.failed_box = sub_box(b);
      cert.failed_stu_lo = b.lo;
      cert.failed_stu_hi = b.hi;
      break;
    }
    if (b.depth_stu + b.depth_w >= options.max_depth || cert.boxes_examined >= options.max_boxes) {
      if (!undecided) {
        cert.failed_box = sub_box(b);
        cert.failed_stu_lo = b.lo;
        cert.failed_stu_hi = b.hi;
      }
      undecided = true;
      if (cert.boxes_examined >= options.max_boxes) {
        budget_spent = true;
        break;
      }
      continue;
    }
    WeightBox first, second;
    const int dir = split_direction(b, K);
    if (dir >= 3) {
      split_weight(b, dir - 3, K, first, second);
    } else {
      split_stu(b, dir, first, second);
    }
    stack.push_back(std::move(second));
    stack.push_back(std::move(first));
  }

  std::ostringstream why;
  why.precision(6);
  if (cert.verdict == Verdict::Fold) {
    why << "fold: det J = " << cert.fold->det << " at the pose (";
    for (int k = 0; k < Ktotal; ++k) why << (k ? ", " : "") << (*cert.fold_weights)[k];
    why << ") at x = (" << cert.fold->point[0] << ", " << cert.fold->point[1] << ", " << cert.fold->point[2]
        << "), in the sub-box of weights " << box_string(cert.failed_box) << " (" << cert.boxes_examined
        << " sub-boxes)";
  } else if (undecided) {
    cert.verdict = Verdict::Undecided;
    why << "not decided within "
        << (budget_spent ? std::to_string(options.max_boxes) + " sub-boxes" : "depth " + std::to_string(options.max_depth))
        << ": the sub-box of weights " << box_string(cert.failed_box) << " at stu [" << cert.failed_stu_lo.transpose()
        << "] to [" << cert.failed_stu_hi.transpose() << "]";
  } else {
    cert.verdict = Verdict::Valid;
    cert.min_det_lower_bound = lower;
    cert.failed_box.clear();
    why << "det J > 0 proven for every pose in the box " << box_string(box) << " (det J >= " << lower << ", "
        << cert.boxes_examined << " sub-boxes)";
  }
  cert.detail = why.str();
  if (options.progress) {
    reporter.report(1.0);
    reporter.throw_if_cancelled();
  }
  return cert;
}

}  // namespace ffd::kernel
