// The certificate of the skin stage with a lattice weight field (skin_lattice.hpp; docs/certificates.md "Skinning").
//
// 1. det J (LBS). Inside the weight box F = Σ_j w_j T_j x is a Bernstein lattice of degree (l+1, m+1, n+1)
//    (SkinLatticeStage::lbs_lattice), so det J is the lattice's det J polynomial of degree (3l+2, 3m+2, 3n+2), with
//    the kernel's rounding companion (BernsteinLattice::det_jacobian_polynomial). The net itself is computed with
//    rounding: each control point within δ of the exact one, so each column entry of the Jacobian's difference nets
//    within ε_D = 2 (maxdeg + 1) δ, and — every coefficient of det J being a convex combination of triple products of
//    column entries bounded by D_max — each coefficient within 6 ((D_max + ε_D)³ - D_max³) / |det M| of the exact
//    map's. That margin is added to the kernel's bound (eps (base + 2 depth (maxdeg + 1)) max |abs|, as in
//    kernel/stages/bernstein/src/certificate.cpp). All coefficients above the bound proves det J > 0 on a sub-box;
//    otherwise it is halved by de Casteljau. With a solid's box, sub-boxes whose corners' bounding box in the solid
//    box's coordinates misses [0, 1]³ are dropped (a convex sub-box then misses the solid's box). A corner coefficient
//    at or below the bound whose point lies in the solid's box is a Fold (det J there is that coefficient, within the bound).
// 2. Outside the weight box the field is the clamped boundary's. When every boundary control point is one bone's
//    (weight 1), the map is that bone's rigid motion on the box's boundary and everywhere outside the box. Then, with
//    det J > 0 on the whole closed box, the map is a bijection of space: the box's boundary goes rigidly onto
//    T(∂box), so the degree of F|box is 1 on T(box) and 0 outside, every preimage counts +1, and outside the box F is
//    T itself (rule "skin_lattice_rigid_boundary").
//    Otherwise, for a solid's box inside the weight box, injectivity on the box is the Bernstein lattice
//    certificate's (boundary_embedding and the rest, kernel/stages/bernstein) applied to the LBS lattice; a solid
//    reaching beyond the box of such a field is undecided.
// 3. DQS is rational in the weights. det J is probed on a grid of the solid's box (a sample at or below its rounding
//    is a Fold, a true value); det J > 0 is proven where J = R (I + E) has ‖E‖ <= Σ_j |∂F/∂w_j| |∇w_j| < 1 (bounds
//    per sub-box, halved adaptively: a sufficient condition for slowly varying weights, dqs_pass), and with a
//    one-bone boundary on the whole box the argument of 2 makes it Valid; otherwise Undecided.
#include "ffd/kernel/stages/skin/skin_lattice.hpp"

#include "ffd/kernel/bernstein/basis.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace ffd::kernel {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Slack (solid box coordinates) of "inside the solid's box" for a fold's point, and of the pruning test.
constexpr double kInsideSlack = 1e-9;
// Rounding of one det J sample, in ulps of 1 + |J|_F³ (as certificate.cpp of the axis field).
constexpr double kSampleUlps = 64.0;
// Grid of the DQS probe and of the interior samples of min_det_found, per direction.
constexpr int kProbeGrid = 9;

struct DetBox {
  BernsteinPoly3 det, abs;
  Vec3 lo, hi;
  int depth;
};

struct DetPass {
  bool proven = false;
  bool budget = false;
  std::vector<Fold> folds;
  double lower = std::numeric_limits<double>::infinity();
  double min_found = std::numeric_limits<double>::infinity();
  long boxes = 0;
};

int widest(const Vec3& lo, const Vec3& hi) {
  int best = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[best] - lo[best] + 1e-15) best = a;
  return best;
}

// True when the sub-box [lo, hi] (stu of `weights`) can meet the parallelepiped `solid`.
bool may_meet(const Frame& weights, const Vec3& lo, const Vec3& hi, const Frame& solid) {
  Vec3 mn = Vec3::Constant(std::numeric_limits<double>::infinity()), mx = -mn;
  for (int c = 0; c < 8; ++c) {
    const Vec3 stu((c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]);
    const Vec3 l = solid.to_local(weights.to_world(stu));
    mn = mn.cwiseMin(l);
    mx = mx.cwiseMax(l);
  }
  return (mx.array() >= -kInsideSlack).all() && (mn.array() <= 1.0 + kInsideSlack).all();
}

}  // namespace

struct SkinLatticeCertifier {
  const SkinLatticeStage& s;
  const CertifyOptions& opt;

  double det_at(const Vec3& x, double* rounding) const {
    const Mat3 J = s.jacobian(x);
    const double n = J.norm();
    if (rounding) *rounding = kSampleUlps * kEps * (1.0 + n * n * n);
    return J.determinant();
  }

  // det J > 0 on the weight box (on its part that may meet `solid` when given), by Bernstein coefficients.
  DetPass det_pass(const BernsteinPoly3& det0, const BernsteinPoly3& abs0, double base, double margin,
                   const Frame* solid) const {
    DetPass r;
    const Frame& wf = s.weights().frame();
    const Degree d = det0.degree();
    const int maxdeg = std::max({d[0], d[1], d[2]});
    std::vector<DetBox> stack;
    stack.push_back({det0, abs0, Vec3::Zero(), Vec3::Ones(), 0});
    bool undecided = false;
    while (!stack.empty()) {
      DetBox b = std::move(stack.back());
      stack.pop_back();
      if (solid && !may_meet(wf, b.lo, b.hi, *solid)) continue;
      ++r.boxes;
      const double err = kEps * (base + 2.0 * b.depth * (maxdeg + 1)) * b.abs.max_abs_coefficient() + margin;
      const double minc = b.det.min_coefficient();
      double worst = std::numeric_limits<double>::infinity();
      Vec3 worst_stu = b.lo;
      for (int c = 0; c < 8; ++c) {
        const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1;
        const double v = b.det.corner(ci, cj, ck);
        r.min_found = std::min(r.min_found, v);
        if (v < worst) {
          worst = v;
          worst_stu = Vec3(ci ? b.hi[0] : b.lo[0], cj ? b.hi[1] : b.lo[1], ck ? b.hi[2] : b.lo[2]);
        }
      }
      if (minc - err > 0.0) {
        r.lower = std::min(r.lower, minc - err);
        continue;
      }
      if (worst <= err) {
        // A corner coefficient is det J there (within err): a fold when the point lies in the solid's box.
        const Vec3 x = wf.to_world(worst_stu);
        if (!solid || in_unit_cube(solid->to_local(x), kInsideSlack)) {
          r.lower = std::min(r.lower, minc - err);
          bool dup = false;
          for (Fold& f : r.folds)
            if ((f.point - x).norm() <= 1e-9 * wf.diameter()) dup = true, f.det = std::min(f.det, worst);
          if (!dup) r.folds.push_back({x, worst});
          if (static_cast<int>(r.folds.size()) >= opt.max_folds) break;
          continue;
        }
      }
      if (b.depth >= opt.max_depth || r.boxes >= opt.max_boxes) {
        undecided = true;
        r.lower = std::min(r.lower, minc - err);
        if (r.boxes >= opt.max_boxes) {
          r.budget = true;
          break;
        }
        continue;
      }
      const int dir = widest(b.lo, b.hi);
      auto halves = b.det.split(dir, 0.5);
      auto ahalves = b.abs.split(dir, 0.5);
      Vec3 mid_hi = b.hi, mid_lo = b.lo;
      mid_hi[dir] = mid_lo[dir] = 0.5 * (b.lo[dir] + b.hi[dir]);
      stack.push_back({std::move(halves.second), std::move(ahalves.second), mid_lo, b.hi, b.depth + 1});
      stack.push_back({std::move(halves.first), std::move(ahalves.first), b.lo, mid_hi, b.depth + 1});
    }
    if (!stack.empty()) undecided = true;
    std::sort(r.folds.begin(), r.folds.end(), [](const Fold& a, const Fold& b) { return a.det < b.det; });
    r.proven = !undecided && r.folds.empty();
    return r;
  }

  // The margin of the net's rounding on det J's coefficients (the header's §1).
  static double net_margin(const BernsteinLattice& L, double delta) {
    const Degree& D = L.degree();
    const int maxdeg = std::max({D[0], D[1], D[2]});
    double dmax = 0.0;
    for (int dir = 0; dir < 3; ++dir)
      for (int i = 0; i <= D[0]; ++i)
        for (int j = 0; j <= D[1]; ++j)
          for (int k = 0; k <= D[2]; ++k) {
            int n[3] = {i, j, k};
            if (n[dir] == D[dir]) continue;
            n[dir] += 1;
            const Vec3 diff = D[dir] * (L.control_point(n[0], n[1], n[2]) - L.control_point(i, j, k));
            dmax = std::max(dmax, diff.cwiseAbs().maxCoeff());
          }
    const double eD = 2.0 * (maxdeg + 1) * delta * (1.0 + 1e-6);
    dmax = dmax * (1.0 + 1e-12) + eD;  // the computed differences' own rounding folded in
    const double grow = 6.0 * (3.0 * dmax * dmax * eD + 3.0 * dmax * eD * eD + eD * eD * eD);
    return grow / std::abs(L.frame().det_axes()) * (1.0 + 1e-6);
  }

  void fill_det(ValidityReport& r, const DetPass& p) const {
    r.boxes_examined += p.boxes;
    r.min_det_found = std::min(r.min_det_found, p.min_found);
    r.min_det_lower_bound = p.lower;
  }

  ValidityReport run(const Frame* solid) const {
    ValidityReport r;
    const SkinWeightLattice& W = s.weights();
    const Frame& wf = W.frame();
    const int owner = W.boundary_bone();
    if (s.rigid()) {
      r.verdict = Verdict::Valid;
      r.rule = "skin_rigid";
      r.detail = "every bone is the same rigid motion";
      r.min_det_lower_bound = 1.0 - 1e-12;
      r.min_det_found = 1.0;
      r.jacobian_positive = r.injective = true;
      return r;
    }
    if (!solid && owner < 0) {
      r.verdict = Verdict::Undecided;
      r.rule = "skin_needs_solid";
      r.detail = "det J of a blend of different bones changes sign far enough from the bones' pivots; the certificate "
                 "for a solid (certify_within a box holding it, ffd check --solid) decides";
      return r;
    }
    // How the solid's box sits in the weight box.
    bool inside = true, meets = true;
    if (solid) {
      Vec3 mn = Vec3::Constant(std::numeric_limits<double>::infinity()), mx = -mn;
      for (int c = 0; c < 8; ++c) {
        const Vec3 l = wf.to_local(solid->to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)));
        mn = mn.cwiseMin(l);
        mx = mx.cwiseMax(l);
      }
      inside = (mn.array() >= 0.0).all() && (mx.array() <= 1.0).all();
      meets = may_meet(wf, Vec3::Zero(), Vec3::Ones(), *solid);
    }
    if (solid && !meets && owner >= 0) {
      r.verdict = Verdict::Valid;
      r.rule = "skin_lattice_outside_rigid";
      r.detail = "the solid's box misses the weight box; outside it the field is bone " + std::to_string(owner) +
                 "'s alone (every boundary control point), a rigid motion";
      r.min_det_lower_bound = 1.0 - 1e-12;
      r.min_det_found = 1.0;
      r.jacobian_positive = r.injective = true;
      return r;
    }
    if (s.method() == SkinMethod::DualQuaternion) return dqs(solid);

    double delta = 0.0;
    const BernsteinLattice L = s.lbs_lattice(&delta);
    BernsteinPoly3 abs;
    const BernsteinPoly3 det = L.det_jacobian_polynomial(&abs);
    const double base = L.det_rounding_factor(), margin = net_margin(L, delta);
    // Interior samples of the true det J for the report's smallest value seen.
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int k = 0; k < 5; ++k) {
          const Vec3 x = wf.to_world(Vec3(i + 0.5, j + 0.5, k + 0.5) / 5.0);
          if (!solid || in_unit_cube(solid->to_local(x))) r.min_det_found = std::min(r.min_det_found, det_at(x, nullptr));
        }
    const DetPass a = det_pass(det, abs, base, margin, solid);
    fill_det(r, a);
    std::ostringstream detail;
    if (!a.folds.empty()) {
      r.verdict = Verdict::Fold;
      r.folds = a.folds;
      r.rule = "skin_lattice_bernstein_det";
      detail << "det J <= 0 at " << a.folds.size() << " place(s) of the solid's box in the weight box (det J = "
             << a.folds.front().det << ")";
      r.detail = detail.str();
      return r;
    }
    if (!a.proven) {
      r.verdict = Verdict::Undecided;
      r.rule = "skin_lattice_bernstein_det(undecided)";
      detail << "det J > 0 not proven within depth " << opt.max_depth << " / " << opt.max_boxes << " boxes ("
             << a.boxes << " examined); lower bound " << a.lower;
      r.detail = detail.str();
      return r;
    }
    if (owner >= 0) {
      // Injectivity needs det J > 0 on the whole closed box (the degree argument counts every preimage in it).
      DetPass whole = a;
      if (solid) {
        whole = det_pass(det, abs, base, margin, nullptr);
        r.boxes_examined += whole.boxes;
        r.min_det_found = std::min(r.min_det_found, whole.min_found);
      }
      if (whole.proven) {
        r.verdict = Verdict::Valid;
        r.rule = "skin_lattice_bernstein_det+skin_lattice_rigid_boundary";
        // Outside the box det J = 1 (a rotation; 1 - 1e-12 allows for its rounding).
        r.min_det_lower_bound = std::min(whole.lower, 1.0 - 1e-12);
        r.jacobian_positive = r.injective = true;
        detail << "det J >= " << r.min_det_lower_bound << " on the weight box; every boundary control point is bone "
               << owner << "'s, so the map is its rigid motion on the boundary and outside the box";
        r.detail = detail.str();
        return r;
      }
      r.verdict = Verdict::Undecided;
      r.jacobian_positive = true;
      r.min_det_lower_bound = std::min(a.lower, 1.0 - 1e-12);
      r.rule = "skin_lattice_bernstein_det+skin_lattice_rigid_boundary(undecided)";
      detail << "det J > 0 proven on the solid's part of the weight box (>= " << a.lower
             << "), not on the whole box, which the boundary-degree argument for injectivity needs"
             << (whole.folds.empty() ? "" : " (det J <= 0 in the box outside the solid's box)");
      r.detail = detail.str();
      return r;
    }
    if (!inside) {
      r.verdict = Verdict::Undecided;
      r.jacobian_positive = false;
      r.rule = "skin_lattice_bernstein_det+outside_box(undecided)";
      detail << "det J > 0 proven on the solid's part of the weight box (>= " << a.lower
             << "); the solid's box reaches beyond the weight box, where the field is the clamped boundary's and its "
                "boundary control points are not one bone's: no bound there";
      r.detail = detail.str();
      return r;
    }
    // The solid's box is inside the weight box: the Bernstein lattice certificate of the LBS polynomial decides
    // injectivity on the whole box (and det J > 0 there, proven again with the net's margin).
    const BernsteinStage lattice_stage(L);
    const ValidityReport lr = lattice_stage.certify(opt);
    r.patches_examined = lr.patches_examined;
    r.patch_pairs_examined = lr.patch_pairs_examined;
    r.injectivity_seconds = lr.injectivity_seconds;
    if (lr.verdict == Verdict::Valid && lr.injective) {
      const DetPass whole = det_pass(det, abs, base, margin, nullptr);
      r.boxes_examined += whole.boxes;
      if (whole.proven) {
        r.verdict = Verdict::Valid;
        r.rule = "skin_lattice_bernstein_det+lattice_" + lr.rule;
        r.min_det_lower_bound = whole.lower;
        r.jacobian_positive = r.injective = true;
        detail << "det J >= " << whole.lower << " on the weight box, which holds the solid's box; injective on it by "
               << "the Bernstein lattice certificate of the LBS polynomial (" << lr.rule << ")";
        r.detail = detail.str();
        return r;
      }
    }
    r.verdict = Verdict::Undecided;
    r.jacobian_positive = true;
    r.rule = "skin_lattice_bernstein_det+injectivity(not shown)";
    detail << "det J >= " << a.lower << " on the solid's part of the weight box; the LBS polynomial's lattice "
           << "certificate says " << to_string(lr.verdict) << " (" << lr.rule << ") on the whole box";
    r.detail = detail.str();
    return r;
  }

  // DQS: J = R (I + E), E = Σ_{j>0} (Rᵀ u_j) g_jᵀ with u_j = ∂F/∂w_j - ∂F/∂w_0 and g_j = ∇w_j, so
  // ‖E‖₂ <= e = Σ_j |u_j| |g_j|, and e < 1 gives det J = det (I + E) >= (1 - e)³ > 0 (every eigenvalue of I + E is
  // within e of 1). |u_j| <= SkinLatticeStage::dfdw_bound over a sub-box's corners; |g_j| <= |M⁻ᵀ|_F times the norm of
  // the largest |coefficient| of the three derivative polynomials of w_j on the sub-box (split by de Casteljau).
  struct GradPass {
    bool proven = false;
    double lower = std::numeric_limits<double>::infinity();
    long boxes = 0;
  };
  GradPass dqs_pass(const Frame* solid) const {
    const SkinWeightLattice& W = s.weights();
    const Frame& wf = W.frame();
    const Degree& d = W.degree();
    const int nb = s.num_bones();
    const auto at = [&](int i, int j, int k) { return (i * (d[1] + 1) + j) * (d[2] + 1) + k; };
    struct GBox {
      std::vector<BernsteinPoly3> g;  // (bone - 1) * 3 + direction
      Vec3 lo, hi;
      int depth;
    };
    GBox root{{}, Vec3::Zero(), Vec3::Ones(), 0};
    for (int b = 1; b < nb; ++b)
      for (int dir = 0; dir < 3; ++dir) {
        Degree dd = d;
        dd[dir] -= 1;
        BernsteinPoly3 p(dd);
        for (int i = 0; i <= dd[0]; ++i)
          for (int j = 0; j <= dd[1]; ++j)
            for (int k = 0; k <= dd[2]; ++k) {
              int n[3] = {i, j, k};
              n[dir] += 1;
              p(i, j, k) = d[dir] * (W.value(at(n[0], n[1], n[2]), b) - W.value(at(i, j, k), b));
            }
        root.g.push_back(std::move(p));
      }
    const double minv = wf.inverse_axes().norm() * (1.0 + 1e-12);
    const int max_depth = std::min(opt.max_depth, 15);
    const long max_boxes = std::min(opt.max_boxes, 20000L);
    GradPass r;
    std::vector<GBox> stack{std::move(root)};
    while (!stack.empty()) {
      GBox b = std::move(stack.back());
      stack.pop_back();
      if (solid && !may_meet(wf, b.lo, b.hi, *solid)) continue;
      ++r.boxes;
      std::array<Vec3, 8> corners;
      for (int c = 0; c < 8; ++c)
        corners[c] = wf.to_world(Vec3((c & 1) ? b.hi[0] : b.lo[0], (c & 2) ? b.hi[1] : b.lo[1], (c & 4) ? b.hi[2] : b.lo[2]));
      double e = 0.0;
      for (int j = 1; j < nb; ++j) {
        double g2 = 0.0;
        for (int dir = 0; dir < 3; ++dir) {
          const double m = b.g[(j - 1) * 3 + dir].max_abs_coefficient();
          g2 += m * m;
        }
        e += s.dfdw_bound(j, corners) * std::sqrt(g2) * minv;
      }
      e *= 1.0 + 1e-9;  // the rounding of the sums above
      if (e < 1.0) {
        r.lower = std::min(r.lower, (1.0 - e) * (1.0 - e) * (1.0 - e) * (1.0 - 1e-12));
        continue;
      }
      if (b.depth >= max_depth || r.boxes >= max_boxes) return r;  // not proven
      const int dir = widest(b.lo, b.hi);
      GBox lo{{}, b.lo, b.hi, b.depth + 1}, hi{{}, b.lo, b.hi, b.depth + 1};
      lo.hi[dir] = hi.lo[dir] = 0.5 * (b.lo[dir] + b.hi[dir]);
      for (const BernsteinPoly3& p : b.g) {
        if (p.degree()[dir] == 0) {  // constant along dir: both halves are the polynomial itself
          lo.g.push_back(p);
          hi.g.push_back(p);
          continue;
        }
        auto h = p.split(dir, 0.5);
        lo.g.push_back(std::move(h.first));
        hi.g.push_back(std::move(h.second));
      }
      stack.push_back(std::move(hi));
      stack.push_back(std::move(lo));
    }
    r.proven = true;
    return r;
  }

  ValidityReport dqs(const Frame* solid) const {
    ValidityReport r;
    std::ostringstream detail;
    if (solid) {
      for (int i = 0; i < kProbeGrid; ++i)
        for (int j = 0; j < kProbeGrid; ++j)
          for (int k = 0; k < kProbeGrid; ++k) {
            const Vec3 x = solid->to_world(Vec3(i, j, k) / double(kProbeGrid - 1));
            double rounding = 0.0;
            const double v = det_at(x, &rounding);
            r.min_det_found = std::min(r.min_det_found, v);
            if (v <= rounding && static_cast<int>(r.folds.size()) < opt.max_folds) r.folds.push_back({x, v});
          }
      if (!r.folds.empty()) {
        std::sort(r.folds.begin(), r.folds.end(), [](const Fold& a, const Fold& b) { return a.det < b.det; });
        r.verdict = Verdict::Fold;
        r.rule = "skin_lattice_dqs_samples";
        detail << "det J <= 0 at " << r.folds.size() << " sample(s) of the solid's box (det J = " << r.folds.front().det
               << ")";
        r.detail = detail.str();
        return r;
      }
    }
    const int owner = s.weights().boundary_bone();
    // The rigid-boundary argument needs det J > 0 on the whole box; otherwise the solid's part is enough.
    const GradPass p = dqs_pass(owner >= 0 ? nullptr : solid);
    r.boxes_examined = p.boxes;
    if (p.proven && owner >= 0) {
      r.verdict = Verdict::Valid;
      r.rule = "skin_lattice_dqs_gradient_bound+skin_lattice_rigid_boundary";
      r.min_det_lower_bound = std::min(p.lower, 1.0 - 1e-12);
      r.jacobian_positive = r.injective = true;
      detail << "det J >= " << r.min_det_lower_bound << " on the weight box (Σ |∂F/∂w_j| |∇w_j| < 1 on " << p.boxes
             << " sub-boxes); every boundary control point is bone " << owner
             << "'s, so the map is its rigid motion on the boundary and outside the box";
      r.detail = detail.str();
      return r;
    }
    r.verdict = Verdict::Undecided;
    if (p.proven) {
      r.rule = "skin_lattice_dqs_gradient_bound+injectivity(not shown)";
      detail << "det J >= " << p.lower << " on the solid's part of the weight box; the boundary control points are "
             << "not one bone's and no injectivity rule for dual-quaternion lattice skins is implemented";
    } else {
      r.rule = "skin_lattice_dqs_gradient_bound(undecided)";
      detail << "dual-quaternion skinning with lattice weights is rational in the weights: det J > 0 is proven only "
             << "where Σ |∂F/∂w_j| |∇w_j| < 1, and that failed within " << p.boxes << " sub-boxes";
      if (solid) detail << "; det J >= " << r.min_det_found << " on " << kProbeGrid * kProbeGrid * kProbeGrid
                        << " samples of the solid's box (not a proof)";
    }
    r.detail = detail.str();
    return r;
  }
};

ValidityReport SkinLatticeStage::certify(const CertifyOptions& options) const {
  return SkinLatticeCertifier{*this, options}.run(nullptr);
}

ValidityReport SkinLatticeStage::certify_within(const Frame& box, const CertifyOptions& options) const {
  return SkinLatticeCertifier{*this, options}.run(&box);
}

}  // namespace ffd::kernel
