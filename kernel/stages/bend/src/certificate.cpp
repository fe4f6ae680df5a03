// The bend's certificate for a box holding the solid (bend.hpp, BendStage::certify_within; docs/stack-format.md
// "bend"). With σ the sign of θ, σd is the distance toward the centre of curvature and det J = 1 - |κ(z)| σd.
//
// 1. det J. The box meets the slab in a polytope; over it |κ| <= k* (the profile's largest p' over the box's z
//    range) and σd <= D (the box's largest σd, at a corner). k* max(D, 0) < 1 proves det J >= 1 - k* max(D, 0) > 0
//    (rule "bend_near_side"). Otherwise the box's z range in the slab is halved (rule "bend_det_subdivision") until
//    each piece is proven the same way, or a point of a piece — the vertex of largest σd, or the largest σd on the
//    plane where κ peaks — has det J <= 0: a fold there. The vertices of box ∩ {z1 <= z <= z2} are the box's corners
//    between the planes and the crossings of its twelve edges with them.
// 2. Injectivity, when k* D < 1 (every point of the box within the reach 1/k* of the bent axis): the part of the bend
//    a z window sees, extended straight beyond it, is a convex curve of curvature <= k*; if it turns by less than
//    180° it has no double normal, so its reach is 1/k* and a point at distance < 1/k* projects onto it uniquely
//    (on the convex side, onto the convex region it bounds): the map is injective on the box points of the window.
//    A box whose own window turns by less than 180° is done. Otherwise the box is cut into its part below the slab
//    (the identity), pieces of its part in the slab (each turning by at most 180°/32) and its part above (a rigid
//    motion), and every two of them whose common window turns by 180° or more must have images shown apart in the
//    bending plane (rule "tail_separation": a separating direction between the images of the tails' vertices and
//    padded segments covering each slab piece's image: |c(z) - c(z_m)| <= |z - z_m| and |n(z) - n(z_m)| <=
//    |φ(z) - φ(z_m)|). What is not shown is searched for a witness: points of the box (a grid, random points, random
//    points of the parts not shown apart) with a second preimage in it (not_injective); otherwise undecided, saying
//    which parts may meet.
#include "ffd/kernel/stages/bend/bend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

namespace ffd::kernel {

namespace {

using Vec2 = Eigen::Vector2d;

constexpr double kPi = 3.14159265358979323846;
// Turning below which a window counts as under 180°, relative (rounding of φ).
constexpr double kHalfTurnSlack = 1e-9;
// Slab pieces per half turn in the separation test, and their most.
constexpr int kPiecesPerHalfTurn = 32;
constexpr int kMaxPieces = 4096;
// Fixed directions tried as separating axes, besides those the shapes' own points give.
constexpr int kFixedAxes = 64;
// Random points of the box, and of each part not shown apart, searched for a witness of non-injectivity.
constexpr int kWitnessRandomSamples = 2048;

// The twelve edges of a parallelepiped whose corners are indexed by bits (s, t, u).
constexpr int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                               {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

using Corners = std::array<Vec3, 8>;

// The vertices of box ∩ {z1 <= z <= z2} in local coordinates (empty when they do not meet); z1 may be -inf, z2 +inf.
std::vector<Vec3> slab_vertices(const Corners& c, double z1, double z2) {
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

// A convex shape of the bending plane: the hull of `points` grown by `radius`, covering the image of a part of the
// box whose tangent angles lie in [phi_lo, phi_hi].
struct Shape {
  std::vector<Vec2> points;
  double radius = 0.0;
  double phi_lo = 0.0, phi_hi = 0.0;
  // The part's range of z in the stage's input.
  double z_lo = 0.0, z_hi = 0.0;
  std::string label;
};

// Whether some direction separates the two grown hulls (a sufficient test: the directions tried are the normals of
// the shapes' point pairs, the line between their centroids and kFixedAxes fixed ones).
bool separated(const Shape& A, const Shape& B, double pad) {
  std::vector<Vec2> axes;
  for (const Shape* s : {&A, &B})
    for (std::size_t i = 0; i < s->points.size(); ++i)
      for (std::size_t j = i + 1; j < s->points.size(); ++j) {
        const Vec2 e = s->points[j] - s->points[i];
        axes.emplace_back(-e.y(), e.x());
        axes.push_back(e);
      }
  Vec2 ca = Vec2::Zero(), cb = Vec2::Zero();
  for (const Vec2& p : A.points) ca += p / double(A.points.size());
  for (const Vec2& p : B.points) cb += p / double(B.points.size());
  axes.push_back(cb - ca);
  for (int k = 0; k < kFixedAxes; ++k) axes.emplace_back(std::cos(k * kPi / kFixedAxes), std::sin(k * kPi / kFixedAxes));
  for (Vec2 u : axes) {
    const double n = u.norm();
    if (!(n > 0.0)) continue;
    u /= n;
    double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo, b_lo = a_lo, b_hi = -a_lo;
    for (const Vec2& p : A.points) {
      a_lo = std::min(a_lo, p.dot(u));
      a_hi = std::max(a_hi, p.dot(u));
    }
    for (const Vec2& p : B.points) {
      b_lo = std::min(b_lo, p.dot(u));
      b_hi = std::max(b_hi, p.dot(u));
    }
    if (a_hi + A.radius + pad < b_lo - B.radius || b_hi + B.radius + pad < a_lo - A.radius) return true;
  }
  return false;
}

std::string format_point(const Vec3& p) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

}  // namespace

ValidityReport BendStage::certify_within(const Frame& box, const CertifyOptions& options) const {
  if (theta_ == 0.0) return certify(options);
  ValidityReport r;
  const double a = profile_.a(), b = profile_.b(), L = profile_.length();
  const double sigma = theta_ > 0 ? 1.0 : -1.0, abs_theta = std::abs(theta_);
  Corners corners;
  double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo, D = -z_lo, scale = L;
  for (int c = 0; c < 8; ++c) {
    corners[c] = frame_.to_local(box.to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)));
    z_lo = std::min(z_lo, corners[c].z());
    z_hi = std::max(z_hi, corners[c].z());
    D = std::max(D, sigma * corners[c].x());
    scale = std::max(scale, corners[c].norm());
  }
  const double za = std::max(z_lo, a), zb = std::min(z_hi, b);
  std::ostringstream detail;
  detail.precision(6);
  if (!(za < zb)) {
    r.verdict = Verdict::Valid;
    r.rule = "bend_tail_only";
    r.detail = z_hi <= a ? "the box lies below the slab, where the bend is the identity"
                        : "the box lies above the slab, where the bend is a rigid motion";
    r.min_det_lower_bound = 1.0 - kProceduralBoundSlack;
    r.min_det_found = 1.0;
    r.jacobian_positive = true;
    r.injective = true;
    return r;
  }
  const double k_star = abs_theta * profile_.max_derivative(za, zb);
  const bool near_side = k_star * std::max(D, 0.0) < 1.0 - kProceduralBoundSlack;
  const auto det_at = [&](const Vec3& l) { return 1.0 - abs_theta * profile_.derivative(l.z()) * sigma * l.x(); };

  // 1. det J over box ∩ slab.
  std::string rule;
  double det_lb = std::numeric_limits<double>::infinity();
  {
    struct Piece {
      double z1, z2;
      int depth;
    };
    std::vector<Piece> todo{{za, zb, 0}};
    bool undecided = false;
    std::optional<Fold> fold;
    while (!todo.empty() && !fold) {
      const Piece p = todo.back();
      todo.pop_back();
      ++r.boxes_examined;
      const std::vector<Vec3> verts = slab_vertices(corners, p.z1, p.z2);
      if (verts.empty()) continue;
      // True values of det J where it is smallest for this piece: the vertex of largest σd, and the largest σd on
      // the plane where κ peaks (the slab's middle, or the piece's end nearest it).
      const Vec3* worst = &verts.front();
      for (const Vec3& v : verts)
        if (sigma * v.x() > sigma * worst->x()) worst = &v;
      std::vector<Vec3> probes{*worst};
      const double z_peak = std::clamp(0.5 * (a + b), p.z1, p.z2);
      const std::vector<Vec3> slice = slab_vertices(corners, z_peak, z_peak);
      if (!slice.empty())
        probes.push_back(*std::max_element(slice.begin(), slice.end(),
                                           [&](const Vec3& u, const Vec3& v) { return sigma * u.x() < sigma * v.x(); }));
      Vec3 centroid = Vec3::Zero();
      for (const Vec3& v : verts) centroid += v / double(verts.size());
      for (const Vec3& probe : probes) {
        // A probe on a trim plane (a vertex of the clipped box) takes the tail's side there once it is a world point
        // again (J = I below a; above b rounding may put it): it moves toward the piece's centroid until its world
        // point is strictly inside the slab, so the fold reported is where Stage::jacobian says det J <= 0.
        for (const double lambda : {0.0, 1e-6, 1e-4, 1e-2, 0.5}) {
          const Vec3 world = frame_.to_world(probe + lambda * (centroid - probe));
          const Vec3 q = frame_.to_local(world);
          if (!(q.z() > a && q.z() < b)) continue;
          const double det = det_at(q);
          r.min_det_found = std::min(r.min_det_found, det);
          if (det <= 0.0 && !fold) fold = Fold{world, det};
          break;
        }
      }
      if (fold) break;
      const double km = abs_theta * profile_.max_derivative(p.z1, p.z2), dm = std::max(0.0, sigma * worst->x());
      if (km * dm < 1.0 - kProceduralBoundSlack) {
        det_lb = std::min(det_lb, 1.0 - km * dm);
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
    rule = near_side ? "bend_near_side" : "bend_near_side(failed)+bend_det_subdivision";
    if (fold) {
      r.verdict = Verdict::Fold;
      r.folds.push_back(*fold);
      r.rule = rule;
      detail << "det J = 1 - κ d = " << fold->det << " <= 0 at " << format_point(fold->point)
             << ": the box reaches past the centre of curvature (σd up to " << D << ", R_min = " << min_radius()
             << ")";
      r.detail = detail.str();
      return r;
    }
    if (undecided) {
      r.verdict = Verdict::Undecided;
      r.rule = rule + "(undecided)";
      detail << "det J = 1 - κ d could not be shown positive within " << options.max_depth << " halvings / "
             << options.max_boxes << " pieces: the box comes to the centre of curvature (σd up to " << D
             << ", R_min = " << min_radius() << ")";
      r.detail = detail.str();
      return r;
    }
  }
  r.jacobian_positive = true;
  r.min_det_lower_bound = std::min(1.0, det_lb) - kProceduralBoundSlack;

  // 2. Injectivity.
  const double turning = std::abs(tangent_angle(zb) - tangent_angle(za));
  const double half_turn = kPi * (1.0 - kHalfTurnSlack);
  std::string failed;
  std::vector<std::pair<double, double>> suspects;  // z ranges of the parts not shown apart
  if (near_side) {
    if (turning < half_turn) {
      r.verdict = Verdict::Valid;
      r.injective = true;
      r.rule = rule;
      detail << "σd <= " << D << " < 1/max κ = " << 1.0 / k_star << " on the box, whose part of the bend turns by "
             << turning * 180.0 / kPi << " degrees (< 180)";
      r.detail = detail.str();
      return r;
    }
    std::vector<Shape> shapes;
    if (z_lo < a) {
      Shape s;
      for (const Vec3& v : slab_vertices(corners, -std::numeric_limits<double>::infinity(), a))
        s.points.emplace_back(v.x(), v.z());
      s.z_lo = z_lo;
      s.z_hi = a;
      s.label = "the part below the slab";
      shapes.push_back(std::move(s));
    }
    const int pieces =
        std::clamp(static_cast<int>(std::ceil(turning / kPi * kPiecesPerHalfTurn)), 1, kMaxPieces);
    for (int j = 0; j < pieces; ++j) {
      const double z1 = za + (zb - za) * (double(j) / pieces), z2 = j + 1 == pieces ? zb : za + (zb - za) * (double(j + 1) / pieces);
      const std::vector<Vec3> verts = slab_vertices(corners, z1, z2);
      if (verts.empty()) continue;
      double dl = std::numeric_limits<double>::infinity(), dh = -dl;
      for (const Vec3& v : verts) {
        dl = std::min(dl, v.x());
        dh = std::max(dh, v.x());
      }
      const double zm = 0.5 * (z1 + z2), pm = tangent_angle(zm);
      const Vec2 cm = axis_curve(zm), nm(std::cos(pm), -std::sin(pm));
      Shape s;
      s.points = {cm + dl * nm, cm + dh * nm};
      s.radius = 0.5 * (z2 - z1) +
                 std::max(std::abs(dl), std::abs(dh)) *
                     std::max(std::abs(tangent_angle(z1) - pm), std::abs(tangent_angle(z2) - pm));
      s.phi_lo = std::min(tangent_angle(z1), tangent_angle(z2));
      s.phi_hi = std::max(tangent_angle(z1), tangent_angle(z2));
      s.z_lo = z1;
      s.z_hi = z2;
      std::ostringstream label;
      label.precision(6);
      label << "the slab piece z in [" << z1 << ", " << z2 << "]";
      s.label = label.str();
      shapes.push_back(std::move(s));
    }
    if (z_hi > b) {
      Shape s;
      const double c = std::cos(theta_), sn = std::sin(theta_);
      for (const Vec3& v : slab_vertices(corners, b, std::numeric_limits<double>::infinity()))
        s.points.push_back(end_ + (v.z() - b) * Vec2(sn, c) + v.x() * Vec2(c, -sn));
      s.phi_lo = s.phi_hi = theta_;
      s.z_lo = b;
      s.z_hi = z_hi;
      s.label = "the part above the slab";
      shapes.push_back(std::move(s));
    }
    // Rounding of the images (a few ulps of the coordinates), so that touching covers never count as apart.
    const double pad = 64.0 * std::numeric_limits<double>::epsilon() * scale;
    for (std::size_t i = 0; i < shapes.size() && failed.empty(); ++i)
      for (std::size_t j = i + 1; j < shapes.size() && failed.empty(); ++j) {
        const double window = std::max(shapes[i].phi_hi, shapes[j].phi_hi) - std::min(shapes[i].phi_lo, shapes[j].phi_lo);
        if (window < half_turn) continue;
        if (!separated(shapes[i], shapes[j], pad)) {
          failed = shapes[i].label + " and " + shapes[j].label;
          suspects = {{shapes[i].z_lo, shapes[i].z_hi}, {shapes[j].z_lo, shapes[j].z_hi}};
        }
      }
    if (failed.empty()) {
      r.verdict = Verdict::Valid;
      r.injective = true;
      r.rule = rule + "+tail_separation";
      detail << "σd <= " << D << " < 1/max κ = " << 1.0 / k_star << " on the box; its part of the bend turns by "
             << turning * 180.0 / kPi << " degrees and the images of its " << shapes.size()
             << " parts that could meet are shown apart";
      r.detail = detail.str();
      return r;
    }
    rule += "+tail_separation(failed)";
  }

  // Not proven: look for a point of the box with a second preimage in the box, among a grid of the box, random
  // points of it and random points of the parts that were not shown apart (a deterministic sequence).
  const double apart = 1e-6 * std::max(L, box.diameter());
  const auto try_witness = [&](const Vec3& x) {
    for (const Vec3& p : all_preimages(map(x)))
      if ((p - x).norm() > apart && in_unit_cube(box.to_local(p), 1e-9)) {
        r.injectivity_witness = std::make_pair(x, p);
        return true;
      }
    return false;
  };
  const int n = std::clamp(options.witness_samples, 2, 16);
  for (int i = 0; i <= n && !r.injectivity_witness; ++i)
    for (int j = 0; j <= n && !r.injectivity_witness; ++j)
      for (int k = 0; k <= n && !r.injectivity_witness; ++k)
        try_witness(box.to_world(Vec3(double(i) / n, double(j) / n, double(k) / n)));
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto unit = [&state] {  // splitmix64, as a double in [0, 1)
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (int i = 0; i < kWitnessRandomSamples && !r.injectivity_witness; ++i)
    try_witness(box.to_world(Vec3(unit(), unit(), unit())));
  for (const auto& range : suspects) {
    int taken = 0;
    for (int i = 0; i < 64 * kWitnessRandomSamples && taken < kWitnessRandomSamples && !r.injectivity_witness; ++i) {
      const Vec3 x = box.to_world(Vec3(unit(), unit(), unit()));
      const double z = frame_.axial(x);
      if (z < range.first || z > range.second) continue;
      ++taken;
      try_witness(x);
    }
  }
  if (r.injectivity_witness) {
    r.verdict = Verdict::NotInjective;
    r.rule = rule + "+witness_two_preimages";
    detail << "two points of the box have one image: " << format_point(r.injectivity_witness->first) << " and "
           << format_point(r.injectivity_witness->second);
    r.detail = detail.str();
    return r;
  }
  r.verdict = Verdict::Undecided;
  r.rule = rule + "+witness_search(none)";
  if (!near_side) {
    detail << "det J > 0 on the box, but it reaches σd = " << D << ", beyond 1/max κ = " << 1.0 / k_star
           << " where the bend is proven injective";
  } else {
    detail << "the images of " << failed << " may meet (the bend turns by " << turning * 180.0 / kPi
           << " degrees over the box)";
  }
  r.detail = detail.str();
  return r;
}

}  // namespace ffd::kernel
