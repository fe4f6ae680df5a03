// Validity certificate of a Bernstein stage (docs/design.md §2).
//
// 1. det J > 0: all Bernstein coefficients of det J (minus a rigorous rounding bound) positive ⇒ positive on
//    the box (convex hull). Otherwise adaptive de Casteljau subdivision until each sub-box is certified, or a
//    sub-box corner coefficient — a true value of det J — is <= 0 (a fold, reported in world coordinates),
//    or the depth/box budget is spent (undecided).
// 2. Injectivity: a local lattice (rest layers on every face) has the identity as boundary map, so det J > 0
//    makes it a bijection of the box. A global lattice is certified when ‖J A⁻¹ − I‖ ≤ k < 1 on the box for
//    its least-squares affine part A (then |F(x)-F(x')| >= (1-k) σmin(A) |x-x'|); the entries of J A⁻¹ − I are
//    Bernstein polynomials whose coefficient hulls bound the norm, refined by subdivision. That rule cannot
//    hold once the frame turns by more than about 60 degrees (a 90-degree bend or twist), so when it fails the
//    boundary-embedding rule runs (boundary_embedding.hpp): det J > 0 and an embedded boundary image make F
//    injective on the box. It either proves the embedding, or finds two boundary points with one image
//    (not_injective), or runs out of budget; then a search for two preimages of sampled boundary images may
//    still prove non-injectivity. docs/certificates.md says which rule decides which case.
#include "boundary_embedding.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <vector>

namespace ffd::kernel {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Shares of the whole certificate's progress (CertifyOptions::progress): det J > 0, the near-affine rule, the
// boundary embedding, the witness search. A certificate that stops early jumps to 1.
constexpr double kDetShare = 0.3, kNearAffineEnd = 0.4, kEmbeddingShare = 0.5, kWitnessStart = 0.9;

// Progress of one certificate through its phases, through ProgressReporter on the thread that called certify (the
// certificate runs on it; nothing here is called from a TBB worker). Each phase maps its own fraction of work into
// its share [offset, offset + span]; values never decrease; Cancelled is thrown as soon as the hook asks.
class Phases {
 public:
  explicit Phases(const ProgressFn& fn) : reporter_(fn, 1), active_(static_cast<bool>(fn)) {}
  bool active() const { return active_; }
  void at(double offset, double span, double fraction) {
    if (!active_) return;
    const double f = std::min(1.0, offset + span * std::clamp(fraction, 0.0, 1.0));
    if (f <= last_) return;
    last_ = f;
    reporter_.report(f);
    reporter_.throw_if_cancelled();
  }

 private:
  ProgressReporter reporter_;
  bool active_;
  double last_ = -1.0;
};

struct DetBox {
  BernsteinPoly3 det, abs;
  Vec3 lo, hi;
  int depth;
};

int split_direction(const Degree& d, const Vec3& lo, const Vec3& hi, int depth) {
  // Cycle through the directions that have a positive degree, widest (in stu) first.
  int best = -1;
  double width = -1.0;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) continue;
    const double w = hi[a] - lo[a];
    if (w > width + 1e-15) best = a, width = w;
  }
  return best < 0 ? depth % 3 : best;
}

// Certifies det J > 0; fills the det-related fields of the report. Progress: the larger of the volume (in stu) of
// the sub-boxes decided and the fraction of the box budget spent.
void certify_det(const BernsteinLattice& L, const CertifyOptions& opt, ValidityReport& rep, Phases& phases) {
  BernsteinPoly3 abs;
  BernsteinPoly3 det = L.det_jacobian_polynomial(&abs);
  const double base = L.det_rounding_factor();
  const Degree d = det.degree();
  const int maxdeg = std::max({d[0], d[1], d[2]});
  const double diam = L.diameter();

  // The smallest det J seen includes an interior grid of 5^3 points: sub-box corners alone would, for a lattice decided
  // at the root, be the box's corners, on rest layers of a local lattice where det J is often exactly 1.
  constexpr int kGrid = 5;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      for (int k = 0; k < kGrid; ++k)
        rep.min_det_found = std::min(rep.min_det_found, det.evaluate(Vec3(i + 0.5, j + 0.5, k + 0.5) / kGrid));
  std::vector<DetBox> stack;
  stack.push_back({std::move(det), std::move(abs), Vec3::Zero(), Vec3::Ones(), 0});
  double lower = std::numeric_limits<double>::infinity();
  bool undecided = false;
  long boxes = 0;
  double decided = 0.0;  // volume of the sub-boxes decided (progress only)
  auto decide = [&](const DetBox& b) {
    if (!phases.active()) return;
    decided += (b.hi - b.lo).prod();
    phases.at(0.0, kDetShare, std::max(decided, double(boxes) / double(std::max(1L, opt.max_boxes))));
  };
  while (!stack.empty()) {
    DetBox b = std::move(stack.back());
    stack.pop_back();
    ++boxes;
    // Rounding bound: the initial computation plus (maxdeg+1) roundings per de Casteljau level.
    const double err = kEps * (base + 2.0 * b.depth * (maxdeg + 1)) * b.abs.max_abs_coefficient();
    const double minc = b.det.min_coefficient();
    // Corner coefficients are true values of det J (up to `err`).
    for (int c = 0; c < 8; ++c) {
      const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1;
      const double v = b.det.corner(ci, cj, ck);
      rep.min_det_found = std::min(rep.min_det_found, v);
    }
    if (minc - err > 0.0) {
      lower = std::min(lower, minc - err);
      decide(b);
      continue;
    }
    // Look for a corner with det J <= 0 (within rounding): a fold.
    double worst = std::numeric_limits<double>::infinity();
    Vec3 worst_stu;
    for (int c = 0; c < 8; ++c) {
      const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1;
      const double v = b.det.corner(ci, cj, ck);
      if (v < worst) {
        worst = v;
        worst_stu = Vec3(ci ? b.hi[0] : b.lo[0], cj ? b.hi[1] : b.lo[1], ck ? b.hi[2] : b.lo[2]);
      }
    }
    if (worst <= err) {
      // The box's minimum coefficient still bounds det J below on it (convex hull property).
      lower = std::min(lower, minc - err);
      const Vec3 x = L.frame().to_world(worst_stu);
      bool dup = false;
      for (Fold& f : rep.folds)
        if ((f.point - x).norm() <= 1e-9 * diam) {
          dup = true;
          f.det = std::min(f.det, worst);
        }
      if (!dup) rep.folds.push_back({x, worst});
      if (static_cast<int>(rep.folds.size()) >= opt.max_folds) break;
      decide(b);
      continue;
    }
    if (b.depth >= opt.max_depth || boxes >= opt.max_boxes) {
      undecided = true;
      lower = std::min(lower, minc - err);
      if (boxes >= opt.max_boxes) break;
      decide(b);
      continue;
    }
    const int dir = split_direction(d, b.lo, b.hi, b.depth);
    auto halves = b.det.split(dir, 0.5);
    auto ahalves = b.abs.split(dir, 0.5);
    Vec3 mid_hi = b.hi, mid_lo = b.lo;
    mid_hi[dir] = mid_lo[dir] = 0.5 * (b.lo[dir] + b.hi[dir]);
    stack.push_back({std::move(halves.second), std::move(ahalves.second), mid_lo, b.hi, b.depth + 1});
    stack.push_back({std::move(halves.first), std::move(ahalves.first), b.lo, mid_hi, b.depth + 1});
  }
  rep.boxes_examined = boxes;
  // Boxes left when a budget ran out bound det J below by their coefficients too.
  for (const DetBox& b : stack)
    lower = std::min(lower, b.det.min_coefficient() -
                                kEps * (base + 2.0 * b.depth * (maxdeg + 1)) * b.abs.max_abs_coefficient());
  if (!stack.empty() && rep.folds.empty()) undecided = true;
  if (!rep.folds.empty()) {
    std::sort(rep.folds.begin(), rep.folds.end(), [](const Fold& a, const Fold& b) { return a.det < b.det; });
    rep.jacobian_positive = false;
    rep.verdict = Verdict::Fold;
    rep.min_det_lower_bound = lower;
    rep.rule = boxes == 1 ? "bernstein_coefficients" : "subdivision";
    std::ostringstream os;
    os << "det J <= 0 at " << rep.folds.size() << " place(s) found";
    rep.detail = os.str();
  } else if (undecided) {
    rep.jacobian_positive = false;
    rep.verdict = Verdict::Undecided;
    rep.min_det_lower_bound = lower;
    rep.rule = "subdivision";
    std::ostringstream os;
    os << "det J > 0 not proven within depth " << opt.max_depth << " / " << opt.max_boxes << " boxes (" << boxes
       << " examined)";
    rep.detail = os.str();
  } else {
    rep.jacobian_positive = true;
    rep.min_det_lower_bound = lower;
    rep.rule = boxes == 1 ? "bernstein_coefficients" : "subdivision";
  }
}

// Entries of E = G B - I as Bernstein polynomials of degree (l,m,n), G = [Fs Ft Fu], B = M^-1 A^-1.
std::array<BernsteinPoly3, 9> near_affine_entries(const BernsteinLattice& L, const Mat3& B) {
  const Degree& deg = L.degree();
  std::array<std::array<BernsteinPoly3, 3>, 3> G;  // G[dir][comp], elevated to deg
  for (int dir = 0; dir < 3; ++dir) {
    Degree dd = deg;
    dd[dir] -= 1;
    for (int c = 0; c < 3; ++c) G[dir][c] = BernsteinPoly3(dd);
    for (int i = 0; i <= dd[0]; ++i)
      for (int j = 0; j <= dd[1]; ++j)
        for (int k = 0; k <= dd[2]; ++k) {
          int n[3] = {i, j, k};
          n[dir] += 1;
          const Vec3 diff = deg[dir] * (L.control_point(n[0], n[1], n[2]) - L.control_point(i, j, k));
          for (int c = 0; c < 3; ++c) G[dir][c](i, j, k) = diff[c];
        }
    for (int c = 0; c < 3; ++c) G[dir][c] = G[dir][c].elevated(deg);
  }
  std::array<BernsteinPoly3, 9> E;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      BernsteinPoly3 e(deg);
      for (std::size_t q = 0; q < e.coeffs().size(); ++q) {
        double v = (r == c) ? -1.0 : 0.0;  // Bernstein coefficients of the constant -δ are all -δ
        for (int dir = 0; dir < 3; ++dir) v += G[dir][r].coeffs()[q] * B(dir, c);
        e.coeffs()[q] = v;
      }
      E[3 * r + c] = std::move(e);
    }
  return E;
}

// Proves sup ‖E‖_2 < 1 on the box by coefficient hulls (Frobenius bound) with adaptive subdivision.
// Returns the proven bound (or +inf with `proven` false).
double near_affine_bound(const std::array<BernsteinPoly3, 9>& E0, int max_depth, long max_boxes, bool& proven) {
  struct Item {
    std::array<BernsteinPoly3, 9> E;
    Vec3 lo, hi;
    int depth;
  };
  std::vector<Item> stack;
  stack.push_back({E0, Vec3::Zero(), Vec3::Ones(), 0});
  double worst = 0.0;
  long boxes = 0;
  proven = true;
  const Degree d = E0[0].degree();
  while (!stack.empty()) {
    Item it = std::move(stack.back());
    stack.pop_back();
    ++boxes;
    double fro2 = 0.0;
    for (const auto& e : it.E) fro2 += e.max_abs_coefficient() * e.max_abs_coefficient();
    const double bound = std::sqrt(fro2) * (1.0 + 1e-12);
    if (bound < 1.0) {
      worst = std::max(worst, bound);
      continue;
    }
    if (it.depth >= max_depth || boxes >= max_boxes) {
      proven = false;
      return std::numeric_limits<double>::infinity();
    }
    const int dir = split_direction(d, it.lo, it.hi, it.depth);
    Item a{{}, it.lo, it.hi, it.depth + 1}, b{{}, it.lo, it.hi, it.depth + 1};
    for (int q = 0; q < 9; ++q) {
      auto h = it.E[q].split(dir, 0.5);
      a.E[q] = std::move(h.first);
      b.E[q] = std::move(h.second);
    }
    a.hi[dir] = b.lo[dir] = 0.5 * (it.lo[dir] + it.hi[dir]);
    stack.push_back(std::move(a));
    stack.push_back(std::move(b));
  }
  return worst;
}

// The certificate proper; the caller reports the end.
ValidityReport certify_stage(const BernsteinStage& stage, const CertifyOptions& options, Phases& phases) {
  const BernsteinLattice& lattice = stage.lattice();
  const bool local = !stage.is_global();
  ValidityReport rep;
  certify_det(lattice, options, rep, phases);
  if (!rep.jacobian_positive) return rep;

  if (local) {
    rep.injective = true;
    rep.verdict = Verdict::Valid;
    rep.rule += "+rest_boundary";
    return rep;
  }

  // Global lattice: near-affine rule.
  Mat3 A;
  Vec3 b;
  lattice.affine_part(A, b);
  bool proven = false;
  double k = std::numeric_limits<double>::infinity();
  if (std::abs(A.determinant()) > 0.0 && A.allFinite()) {
    const Mat3 B = lattice.frame().inverse_axes() * A.inverse();
    k = near_affine_bound(near_affine_entries(lattice, B), std::min(options.max_depth, 15), 4096, proven);
  }
  phases.at(kDetShare, kNearAffineEnd - kDetShare, 1.0);
  if (proven) {
    rep.injective = true;
    rep.verdict = Verdict::Valid;
    rep.rule += "+jacobian_near_affine";
    std::ostringstream os;
    os << "||J A^-1 - I|| <= " << k << " < 1 on the box";
    rep.detail = os.str();
    return rep;
  }

  // The boundary embedding: proves injectivity for large bends and twists, or finds a boundary collision.
  detail::EmbeddingOptions eo;
  eo.max_pairs = options.max_patch_pairs;
  if (phases.active()) eo.progress = [&phases](double f) { phases.at(kNearAffineEnd, kEmbeddingShare, f); };
  detail::EmbeddingResult emb;
  emb.detail = "boundary embedding not tried";
  if (options.boundary_embedding) emb = detail::certify_boundary_embedding(lattice, eo);
  rep.patches_examined = emb.patches;
  rep.patch_pairs_examined = emb.pairs_examined;
  rep.injectivity_seconds = emb.seconds;
  auto cost = [&emb] {
    std::ostringstream os;
    os << emb.pairs_examined << " patch pairs, " << emb.patches << " patches, " << emb.seconds * 1e3 << " ms";
    return os.str();
  };
  if (emb.verdict == detail::EmbeddingVerdict::Embedded) {
    rep.injective = true;
    rep.verdict = Verdict::Valid;
    rep.rule += "+boundary_embedding";
    rep.detail = "the boundary's image is embedded (" + cost() + "), and det J > 0: injective on the box";
    return rep;
  }
  if (emb.verdict == detail::EmbeddingVerdict::Collision) {
    const Vec3 a = lattice.frame().to_world(emb.witness_a), b = lattice.frame().to_world(emb.witness_b);
    rep.verdict = Verdict::NotInjective;
    rep.injective = false;
    rep.rule += "+boundary_embedding";
    rep.injectivity_witness = std::make_pair(a, b);
    std::ostringstream os;
    os << "two boundary points map to the same image (" << lattice.map_local(emb.witness_a).transpose() << "; "
       << cost() << ")";
    rep.detail = os.str();
    return rep;
  }

  // Look for a witness of non-injectivity: two preimages of one image of a boundary sample.
  const int ns = std::max(2, options.witness_samples);
  const double samples = 6.0 * (ns + 1) * (ns + 1);
  for (int face = 0; face < 6; ++face)
    for (int a = 0; a <= ns; ++a)
      for (int c = 0; c <= ns; ++c) {
        phases.at(kWitnessStart, 1.0 - kWitnessStart, ((face * (ns + 1) + a) * (ns + 1) + c) / samples);
        Vec3 stu;
        const int dir = face / 2;
        stu[dir] = face % 2;
        stu[(dir + 1) % 3] = double(a) / ns;
        stu[(dir + 2) % 3] = double(c) / ns;
        const Vec3 y = lattice.map_local(stu);
        const std::vector<Vec3> pre = stage.all_preimages(y);
        if (pre.size() >= 2) {
          rep.verdict = Verdict::NotInjective;
          rep.injective = false;
          rep.rule += "+witness_two_preimages";
          rep.injectivity_witness = std::make_pair(pre[0], pre[1]);
          std::ostringstream os;
          os << "two points map to the same image (" << y.transpose() << ")";
          rep.detail = os.str();
          return rep;
        }
      }
  rep.verdict = Verdict::Undecided;
  rep.rule += options.boundary_embedding ? "+jacobian_near_affine(failed)+boundary_embedding(undecided)+witness_search(none)"
                                         : "+jacobian_near_affine(failed)+witness_search(none)";
  rep.detail = "det J > 0 proven, but injectivity of this global lattice could not be decided: the near-affine "
               "bound ||J A^-1 - I|| < 1 does not hold, " +
               (options.boundary_embedding ? emb.detail + " (" + cost() + ")" : emb.detail) +
               ", and no two preimages were found";
  return rep;
}

}  // namespace

ValidityReport BernsteinStage::certify(const CertifyOptions& options) const {
  Phases phases(options.progress);
  ValidityReport rep = certify_stage(*this, options, phases);
  phases.at(0.0, 1.0, 1.0);
  return rep;
}

}  // namespace ffd::kernel
