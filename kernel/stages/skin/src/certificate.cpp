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
//    determinant is det J > 0, so distinct points never meet. Otherwise the certificate says Undecided: det J > 0
//    is proven and reported, injectivity is not.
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
  r.verdict = Verdict::Undecided;
  r.rule = "skin_bernstein_det+injectivity(not shown)";
  detail << "; injectivity is not shown: the bones move planes across the weight axis (a bend), and the skin has no "
            "rule yet that proves the bent parts' images apart";
  r.detail = detail.str();
  return r;
}

}  // namespace ffd::kernel
