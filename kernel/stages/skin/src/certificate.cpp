// The skin's certificate for a box holding the solid (skin.hpp, SkinStage::certify_within; docs/certificates.md
// "Skinning"). Outside the band det J = 1 (a bone's rigid motion). In the band J = Jw + u gᵀ with g = p'(z) â, so
// det J = det Jw + gᵀ adj(Jw) u is affine in (d, e) for each z (u is affine in x, Jw and g depend on z alone):
//
//   LBS: det J is a polynomial in z of degree 3 (linear profile) or 9 (smooth) on every line z -> (d, e, z);
//   DQS: det J = 1 + gᵀ Rᵀ u with R, t rational in w over n² = |b_r|² > 0, and n⁶ det J is a polynomial of degree 6
//        (linear) or 18 (smooth) on those lines.
//
// 1. det J. The box's part in the band lies in the prism [d_lo, d_hi] × [e_lo, e_hi] × [z1, z2] of the axial frame
//    (the ranges over the vertices of box ∩ band). An affine function of (d, e) is smallest over a rectangle at a
//    corner, so det J > 0 on the prism when the polynomial g_c(z) (n⁶ det J for DQS; n <= 1) of each of its four
//    corner lines is positive on [z1, z2]. g_c is interpolated exactly (up to rounding) at deg + 1 Chebyshev nodes and
//    its Bernstein coefficients on [z1, z2] bound it below (rule "skin_bernstein_det"); the rounding of the samples
//    (64 ulps of 1 + |J|³) times |B⁻¹|∞ (the collocation matrix's inverse) is subtracted first. A piece not proven is
//    halved in z up to options.max_depth / max_boxes. At each node the vertices of box ∩ {z = node} (where det J,
//    affine in (d, e), is smallest on that slice) are probed with the true det J: det J <= 0 there is a Fold.
// 2. Injectivity, once det J > 0 is proven: the box meets one rigid part only (rule "skin_tail_only"); or both bones
//    keep every plane z = const (rotations about axes parallel to the weight axis, no motion along it; rule
//    "skin_plane_preserving"): then LBS and DQS map each plane into itself by one affine map whose in-plane
//    determinant is det J > 0, so distinct points never meet. Otherwise the slice-root rule ("skin_slice_roots"):
//    every plane z = const is mapped by one affine map S_z (x -> Jw(z) x + k(z); bone 0's below the band, bone 1's
//    above), invertible when the bones' relative rotation is below 180° (LBS: σ_min(Jw) >= cos(α/2); DQS: a
//    rotation). For an image point y let h(z) = z(S_z⁻¹ y) - z: its roots are y's preimages, and at a root
//    h' = -det J / det Jw (-1 in the tails). If F(x1) = F(x2) = y for x1, x2 in the box with z1 < z2, both roots have
//    h' < 0, so between them lies a root z3 approached from below, h'(z3⁻) >= 0: a preimage x3 = S_z3⁻¹ y in the
//    band with det J(x3) <= 0. So F is injective on the box when det J > 0 on every x3 = S_z⁻¹ y with y in F(box)
//    and z in the box's band range. That set is covered piece by piece: the band range is cut into n pieces; F(box)
//    is covered by T_0(box below the band), T_1(box above) and, for each band piece, S_m(box ∩ piece) grown by
//    (half its length)·max p'·max |∂F/∂w|; each pulled back by S_zm⁻¹ (zm a piece's middle), grown by the pull-back's
//    1/σ_min and by how far S_z⁻¹ y moves over the piece (bootstrapped: its speed p' |Jw⁻¹ ∂F/∂w| is bounded on a
//    region twice as wide as the move found), and cut by the piece's slab, gives the piece's lateral rectangle, on
//    which det J > 0 is proven by the corner-line Bernstein bound of step 1. n = 16, 64, 256 are tried.
#include "ffd/kernel/stages/skin/skin.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

namespace ffd::kernel {

namespace {

constexpr double kPi = 3.14159265358979323846;
// The twelve edges of a parallelepiped whose corners are indexed by bits (s, t, u).
constexpr int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                               {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
// Rounding of one det J sample, in ulps of 1 + |J|_F³ (a 3×3 determinant of entries computed in a few operations).
constexpr double kSampleUlps = 64.0;
// How far a bone's rotation may move the weight axis, or its translation move along it, and still count as plane
// preserving (relative; rounding of the rotation matrices).
constexpr double kPlaneSlack = 1e-12;

using Corners = std::array<Vec3, 8>;

// The vertices of box ∩ {z1 <= z <= z2} in local coordinates (empty when they do not meet).
std::vector<Vec3> band_vertices(const Corners& c, double z1, double z2) {
  std::vector<Vec3> v;
  for (const Vec3& p : c)
    if (p.z() >= z1 && p.z() <= z2) v.push_back(p);
  for (const auto& e : kEdges) {
    const Vec3& p = c[e[0]];
    const Vec3& q = c[e[1]];
    for (const double z0 : {z1, z2}) {
      if ((p.z() < z0 && q.z() > z0) || (p.z() > z0 && q.z() < z0)) {
        Vec3 x = p + ((z0 - p.z()) / (q.z() - p.z())) * (q - p);
        x.z() = z0;
        v.push_back(x);
      }
    }
  }
  return v;
}

std::string format_point(const Vec3& p) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

// Chebyshev nodes on [0, 1] and the inverse of the Bernstein collocation matrix there: c = Binv g maps samples
// g(t_k) of a polynomial of degree <= N to its Bernstein coefficients on [0, 1].
struct Collocation {
  int degree = 0;
  std::vector<double> nodes;
  Eigen::MatrixXd inverse;
  double inverse_norm = 0.0;  // |Binv|∞
  explicit Collocation(int n) : degree(n), nodes(n + 1) {
    Eigen::MatrixXd B(n + 1, n + 1);
    for (int k = 0; k <= n; ++k) {
      nodes[k] = 0.5 - 0.5 * std::cos((2.0 * k + 1.0) * kPi / (2.0 * (n + 1)));
      double binom = 1.0;
      for (int i = 0; i <= n; ++i) {
        B(k, i) = binom * std::pow(nodes[k], i) * std::pow(1.0 - nodes[k], n - i);
        binom = binom * (n - i) / (i + 1);
      }
    }
    inverse = B.fullPivLu().inverse();
    inverse_norm = inverse.cwiseAbs().rowwise().sum().maxCoeff();
  }
};

}  // namespace

// The det J bound and fold search of one box (see above); a friend of SkinStage for its blend.
struct SkinCertifier {
  const SkinStage& s;
  const Frame& box;
  Corners corners;  // local (d, e, z)
  double d_lo, d_hi, e_lo, e_hi;
  const Collocation& col;

  // n⁶ det J (DQS) or det J (LBS) at local (d, e, z) of the closed band, and a bound of its rounding.
  double sample(const Vec3& l, double& err) const {
    const Vec3 x = s.frame_.to_world(l);
    Mat3 J;
    Vec3 y;
    s.map_and_jacobian(x, y, J);
    const double jn = J.norm();
    err = std::max(err, kSampleUlps * std::numeric_limits<double>::epsilon() * (1.0 + jn * jn * jn));
    double g = s.det_jacobian(x);
    if (s.method_ == SkinMethod::DualQuaternion) {
      const double w = s.profile_.value(l.z());
      const double n2 = ((1.0 - w) * s.q_[0].r + w * s.q_[1].r).squaredNorm();
      g *= n2 * n2 * n2;
    }
    return g;
  }

  // Whether det J > 0 is proven on the prism [d_lo, d_hi] × [e_lo, e_hi] × [z1, z2] of the closed band (the
  // corner-line bound, halving z up to `depth` times).
  bool det_positive_on(double dl, double dh, double el, double eh, double z1, double z2, int depth) const {
    const int degree = col.degree;
    std::vector<double> g(degree + 1);
    const double lines[4][2] = {{dl, el}, {dh, el}, {dl, eh}, {dh, eh}};
    double lb = std::numeric_limits<double>::infinity();
    for (const auto& line : lines) {
      double err = 0.0;
      for (int k = 0; k <= degree; ++k) g[k] = sample(Vec3(line[0], line[1], z1 + (z2 - z1) * col.nodes[k]), err);
      const Eigen::VectorXd coeff = col.inverse * Eigen::Map<const Eigen::VectorXd>(g.data(), degree + 1);
      lb = std::min(lb, coeff.minCoeff() - col.inverse_norm * err * (1.0 + 1e-6));
    }
    if (lb > 0.0) return true;
    if (depth <= 0) return false;
    const double mid = 0.5 * (z1 + z2);
    return det_positive_on(dl, dh, el, eh, z1, mid, depth - 1) && det_positive_on(dl, dh, el, eh, mid, z2, depth - 1);
  }

  // The plane map S_z of the band (z in [a, b]): x -> A x + k, world components.
  void slice(double z, Mat3& A, Vec3& k) const { s.blend_at(Vec3::Zero(), s.profile_.value(z), &k, &A, nullptr); }

  // The slice-root rule (see above) with n pieces of [za, zb]; `sigma` a lower bound of σ_min(Jw) on the band.
  bool slice_roots(double za, double zb, int n, double sigma, int depth) const;

  // The true det J at a world point of the box, nudged into the open band toward `toward` (local) when it lies on a
  // band plane; nullopt when no nudge gets it inside.
  std::optional<Fold> probe(const Vec3& l, const Vec3& toward) const {
    for (const double lambda : {0.0, 1e-9, 1e-6, 1e-3, 0.5}) {
      const Vec3 world = s.frame_.to_world(l + lambda * (toward - l));
      const double z = s.frame_.axial(world);
      if (!(z > s.profile_.a() && z < s.profile_.b())) continue;
      return Fold{world, s.jacobian(world).determinant()};
    }
    return std::nullopt;
  }
};

bool SkinCertifier::slice_roots(double za, double zb, int n, double sigma, int depth) const {
  const AxialFrame& f = s.frame_;
  const TrimProfile& pr = s.profile_;
  const double inf = std::numeric_limits<double>::infinity();
  // A source: world corners of a parallelepiped X (the axial prism of a part of the box), the affine map A, k it
  // moves by, and the growth covering the part's true image.
  struct Source {
    std::array<Vec3, 8> world;
    Mat3 A;
    Vec3 k;
    double grow;
  };
  const auto prism_of = [&](double z1, double z2, std::array<Vec3, 8>& world) {
    const std::vector<Vec3> v = band_vertices(corners, z1, z2);
    if (v.empty()) return false;
    Vec3 lo = Vec3::Constant(inf), hi = Vec3::Constant(-inf);
    for (const Vec3& p : v) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    for (int c = 0; c < 8; ++c)
      world[c] = f.to_world(Vec3(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z()));
    return true;
  };
  std::vector<Source> sources;
  Source src;
  if (prism_of(-inf, pr.a(), src.world)) {
    src.A = s.R_[0];
    src.k = s.c_[0];
    src.grow = 0.0;
    sources.push_back(src);
  }
  if (prism_of(pr.b(), inf, src.world)) {
    src.A = s.R_[1];
    src.k = s.c_[1];
    src.grow = 0.0;
    sources.push_back(src);
  }
  const double piece = (zb - za) / n;
  for (int i = 0; i < n; ++i) {
    const double s1 = za + piece * i, s2 = i + 1 == n ? zb : za + piece * (i + 1);
    if (!prism_of(s1, s2, src.world)) continue;
    slice(0.5 * (s1 + s2), src.A, src.k);
    src.grow = 0.5 * (s2 - s1) * pr.max_derivative(s1, s2) * s.dfdw_bound(src.world) * (1.0 + 1e-9);
    sources.push_back(src);
  }
  for (int j = 0; j < n; ++j) {
    const double z1 = za + piece * j, z2 = j + 1 == n ? zb : za + piece * (j + 1), zm = 0.5 * (z1 + z2);
    Mat3 A;
    Vec3 k;
    slice(zm, A, k);
    const Mat3 Ainv = A.inverse();
    const double pmax = pr.max_derivative(z1, z2);
    // The pulled-back parallelepipeds (local corners) and their growth by the sources' own.
    std::vector<std::array<Vec3, 8>> Q(sources.size());
    std::vector<double> grow(sources.size());
    Vec3 lo = Vec3::Constant(inf), hi = Vec3::Constant(-inf);
    for (std::size_t i = 0; i < sources.size(); ++i) {
      for (int c = 0; c < 8; ++c) {
        const Vec3 x = Ainv * (sources[i].A * sources[i].world[c] + sources[i].k - k);
        Q[i][c] = f.to_local(x);
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
      }
      grow[i] = sources[i].grow / sigma;
    }
    // How far S_z⁻¹ y moves for z in the piece: speed <= max p' · |∂F/∂w| / σ on a region, bootstrapped.
    double g_max = 0.0;
    for (double gr : grow) g_max = std::max(g_max, gr);
    const auto speed_on = [&](double margin) {
      std::array<Vec3, 8> w;
      for (int c = 0; c < 8; ++c)  // the world box of the pulled-back corners, grown by margin + g_max
        w[c] = Vec3(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z()) +
               (margin + g_max) * Vec3(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
      return pmax * s.dfdw_bound(w) / sigma;
    };
    const double move0 = 0.5 * (z2 - z1) * speed_on(0.0);
    const double move = 0.5 * (z2 - z1) * speed_on(2.0 * move0 + 1e-300);
    if (!(move <= 2.0 * move0 + 1e-300) || !std::isfinite(move)) return false;
    // The lateral rectangle of the piece.
    double dl = inf, dh = -inf, el = inf, eh = -inf;
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const double r = (grow[i] + move) * (1.0 + 1e-9) + 1e-12 * (1.0 + hi.norm() + lo.norm());
      for (const Vec3& v : band_vertices(Q[i], z1 - r, z2 + r)) {
        dl = std::min(dl, v.x() - r);
        dh = std::max(dh, v.x() + r);
        el = std::min(el, v.y() - r);
        eh = std::max(eh, v.y() + r);
      }
    }
    if (!(dl <= dh)) continue;  // no preimage of F(box) on this piece's planes
    if (!det_positive_on(dl, dh, el, eh, z1, z2, depth)) return false;
  }
  return true;
}

ValidityReport SkinStage::certify_within(const Frame& box, const CertifyOptions& options) const {
  if (rigid_) return certify(options);
  ValidityReport r;
  const double a = profile_.a(), b = profile_.b();
  Corners corners;
  double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
  for (int c = 0; c < 8; ++c) {
    corners[c] = frame_.to_local(box.to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)));
    z_lo = std::min(z_lo, corners[c].z());
    z_hi = std::max(z_hi, corners[c].z());
  }
  const double za = std::max(z_lo, a), zb = std::min(z_hi, b);
  std::ostringstream detail;
  detail.precision(6);
  if (!(za < zb)) {
    r.verdict = Verdict::Valid;
    r.rule = "skin_tail_only";
    r.detail = z_hi <= a ? "the box lies below the band, where the skin is bone 0's rigid motion"
                        : "the box lies above the band, where the skin is bone 1's rigid motion";
    r.min_det_lower_bound = 1.0 - kProceduralBoundSlack;
    r.min_det_found = 1.0;
    r.jacobian_positive = true;
    r.injective = true;
    return r;
  }

  // 1. det J over box ∩ band.
  const bool smooth = profile_.kind() == ProfileKind::Smooth;
  const int degree = method_ == SkinMethod::Linear ? (smooth ? 9 : 3) : (smooth ? 18 : 6);
  const Collocation col(degree);
  const std::vector<Vec3> verts = band_vertices(corners, za, zb);
  double d_lo = std::numeric_limits<double>::infinity(), d_hi = -d_lo, e_lo = d_lo, e_hi = -d_lo;
  for (const Vec3& v : verts) {
    d_lo = std::min(d_lo, v.x());
    d_hi = std::max(d_hi, v.x());
    e_lo = std::min(e_lo, v.y());
    e_hi = std::max(e_hi, v.y());
  }
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& v : verts) centroid += v / double(verts.size());
  const SkinCertifier cert{*this, box, corners, d_lo, d_hi, e_lo, e_hi, col};

  struct Piece {
    double z1, z2;
    int depth;
  };
  std::vector<Piece> todo{{za, zb, 0}};
  std::optional<Fold> fold;
  bool undecided = false;
  double det_lb = std::numeric_limits<double>::infinity();
  const double lines[4][2] = {{d_lo, e_lo}, {d_hi, e_lo}, {d_lo, e_hi}, {d_hi, e_hi}};
  std::vector<double> g(degree + 1);
  while (!todo.empty() && !fold) {
    const Piece p = todo.back();
    todo.pop_back();
    ++r.boxes_examined;
    double piece_lb = std::numeric_limits<double>::infinity();
    for (const auto& line : lines) {
      double err = 0.0;
      for (int k = 0; k <= degree; ++k) g[k] = cert.sample(Vec3(line[0], line[1], p.z1 + (p.z2 - p.z1) * col.nodes[k]), err);
      const Eigen::VectorXd coeff = col.inverse * Eigen::Map<const Eigen::VectorXd>(g.data(), degree + 1);
      piece_lb = std::min(piece_lb, coeff.minCoeff() - col.inverse_norm * err * (1.0 + 1e-6));
    }
    // True det J where it is smallest on the slices at the nodes: the slice polygons' vertices.
    for (int k = 0; k <= degree && !fold; ++k) {
      const double zk = p.z1 + (p.z2 - p.z1) * col.nodes[k];
      for (const Vec3& v : band_vertices(corners, zk, zk)) {
        const std::optional<Fold> f = cert.probe(v, centroid);
        if (!f) continue;
        r.min_det_found = std::min(r.min_det_found, f->det);
        if (f->det <= 0.0) {
          fold = f;
          break;
        }
      }
    }
    if (fold) break;
    if (piece_lb > 0.0) {
      // DQS: det J = g / n⁶ >= min g / max n⁶, and n² = |b_r|² is convex in w (monotone in z): largest at an end.
      if (method_ == SkinMethod::DualQuaternion) {
        double n6 = 0.0;
        for (const double z : {p.z1, p.z2}) {
          const double w = profile_.value(z);
          const double n2 = ((1.0 - w) * q_[0].r + w * q_[1].r).squaredNorm();
          n6 = std::max(n6, n2 * n2 * n2);
        }
        piece_lb /= std::min(1.0, n6) * (1.0 + 1e-12);
      }
      det_lb = std::min(det_lb, piece_lb);
      continue;
    }
    if (p.depth >= options.max_depth || r.boxes_examined >= options.max_boxes) {
      undecided = true;
      continue;
    }
    const double mid = 0.5 * (p.z1 + p.z2);
    todo.push_back({p.z1, mid, p.depth + 1});
    todo.push_back({mid, p.z2, p.depth + 1});
  }
  if (z_lo < a || z_hi > b) r.min_det_found = std::min(r.min_det_found, 1.0);
  if (fold) {
    r.verdict = Verdict::Fold;
    r.folds.push_back(*fold);
    r.rule = "skin_bernstein_det+slice_vertices";
    detail << "det J = " << fold->det << " <= 0 at " << format_point(fold->point) << " (" << to_string(method_)
           << " blend, band [" << a << ", " << b << "]): the blend folds the solid there";
    r.detail = detail.str();
    return r;
  }
  if (undecided) {
    r.verdict = Verdict::Undecided;
    r.rule = "skin_bernstein_det(undecided)";
    detail << "det J could not be shown positive on the box within " << options.max_depth << " halvings / "
           << options.max_boxes << " pieces, nor a point with det J <= 0 found";
    r.detail = detail.str();
    return r;
  }
  r.jacobian_positive = true;
  r.min_det_lower_bound = std::min(1.0 - kProceduralBoundSlack, det_lb);

  // 2. Injectivity.
  const Vec3& ax = frame_.axis();
  bool plane_preserving = true;
  for (int j = 0; j < 2; ++j) {
    const double scale = 1.0 + c_[j].norm() + std::abs(ax.dot(frame_.origin()));
    if (!((R_[j].transpose() * ax - ax).norm() <= kPlaneSlack && std::abs(ax.dot(c_[j])) <= kPlaneSlack * scale))
      plane_preserving = false;
  }
  detail << "det J >= " << r.min_det_lower_bound << " on the box (" << r.boxes_examined << " pieces of the band)";
  if (plane_preserving) {
    r.verdict = Verdict::Valid;
    r.injective = true;
    r.rule = "skin_bernstein_det+skin_plane_preserving";
    detail << "; both bones keep every plane across the weight axis, so each is mapped into itself by one map of "
              "positive determinant";
    r.detail = detail.str();
    return r;
  }
  // The slice-root rule needs every plane map invertible: the bones' relative rotation below 180° (LBS).
  double sigma = 1.0;
  if (method_ == SkinMethod::Linear) {
    const double cos_alpha = std::clamp(0.5 * ((R_[0].transpose() * R_[1]).trace() - 1.0), -1.0, 1.0);
    sigma = std::sqrt(std::max(0.0, 0.5 * (1.0 + cos_alpha))) * (1.0 - 1e-9) - 1e-12;
  }
  if (sigma > 1e-6) {
    for (const int n : {16, 64, 256}) {
      if (cert.slice_roots(za, zb, n, sigma, 4)) {
        r.verdict = Verdict::Valid;
        r.injective = true;
        r.rule = "skin_bernstein_det+skin_slice_roots";
        detail << "; every preimage in the band of the box's image (covered in " << n
               << " pieces) has det J > 0, so no two points of the box share an image";
        r.detail = detail.str();
        return r;
      }
    }
  }
  r.verdict = Verdict::Undecided;
  r.rule = "skin_bernstein_det+injectivity(not shown)";
  detail << "; injectivity is not shown: the bones move planes across the weight axis (a bend) and the slice-root "
            "rule found no proof (det J may not be positive where other parts of the solid's image pull back to)";
  r.detail = detail.str();
  return r;
}

}  // namespace ffd::kernel
