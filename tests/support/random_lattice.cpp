// Random and constructed lattices (see random_lattice.hpp). Rest positions and the bar's centreline are
// computed here from the formulas (P0_ijk = X0 + (i/l) S + (j/m) T + (k/n) U), not through the kernel.
#include "support/random_lattice.hpp"

#include "support/reference_ffd.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <stdexcept>

namespace ffd::test {
namespace {

Vec3 rest_point(const kernel::Frame& frame, const kernel::Degree& d, int i, int j, int k) {
  const Vec3 stu(static_cast<double>(i) / d[0], static_cast<double>(j) / d[1], static_cast<double>(k) / d[2]);
  return frame.origin() + frame.axes() * stu;
}

std::vector<Vec3> rest_points(const kernel::Frame& frame, const kernel::Degree& d) {
  std::vector<Vec3> pts;
  pts.reserve(static_cast<std::size_t>((d[0] + 1) * (d[1] + 1) * (d[2] + 1)));
  for (int i = 0; i <= d[0]; ++i) {
    for (int j = 0; j <= d[1]; ++j) {
      for (int k = 0; k <= d[2]; ++k) pts.push_back(rest_point(frame, d, i, j, k));
    }
  }
  return pts;
}

std::size_t flat_index(const kernel::Degree& d, int i, int j, int k) {
  return static_cast<std::size_t>((i * (d[1] + 1) + j) * (d[2] + 1) + k);
}

}  // namespace

double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

int uniform_int(Rng& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

Mat3 random_rotation(Rng& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

kernel::Frame random_frame(Rng& rng, const RandomFrameOptions& options) {
  const Mat3 rotation = random_rotation(rng);
  Mat3 shear = Mat3::Identity();
  shear(0, 1) = uniform(rng, -options.max_shear, options.max_shear);
  shear(0, 2) = uniform(rng, -options.max_shear, options.max_shear);
  shear(1, 2) = uniform(rng, -options.max_shear, options.max_shear);
  const Vec3 edges(uniform(rng, options.min_edge, options.max_edge), uniform(rng, options.min_edge, options.max_edge),
                   uniform(rng, options.min_edge, options.max_edge));
  const Mat3 axes = rotation * shear * edges.asDiagonal();
  const Vec3 origin(uniform(rng, -options.origin_extent, options.origin_extent),
                    uniform(rng, -options.origin_extent, options.origin_extent),
                    uniform(rng, -options.origin_extent, options.origin_extent));
  return kernel::Frame(origin, axes);
}

kernel::Degree random_degree(Rng& rng, int lo, int hi) {
  return {uniform_int(rng, lo, hi), uniform_int(rng, lo, hi), uniform_int(rng, lo, hi)};
}

Vec3 random_stu(Rng& rng) { return Vec3(uniform(rng, 0.0, 1.0), uniform(rng, 0.0, 1.0), uniform(rng, 0.0, 1.0)); }

Vec3 random_point_in_box(Rng& rng, const kernel::Frame& frame) {
  return frame.origin() + frame.axes() * random_stu(rng);
}

Vec3 random_point_outside_box(Rng& rng, const kernel::Frame& frame, double gap, double margin) {
  Vec3 stu(uniform(rng, -margin, 1.0 + margin), uniform(rng, -margin, 1.0 + margin),
           uniform(rng, -margin, 1.0 + margin));
  const int axis = uniform_int(rng, 0, 2);
  const double depth = uniform(rng, gap, margin);
  stu[axis] = uniform_int(rng, 0, 1) == 0 ? -depth : 1.0 + depth;
  return frame.origin() + frame.axes() * stu;
}

bool rest_layers_feasible(const kernel::Degree& degree, const FaceLayers& layers) {
  for (int a = 0; a < 3; ++a) {
    if (layers[2 * a] + layers[2 * a + 1] > degree[a]) return false;
  }
  return true;
}

kernel::BernsteinLattice displaced_lattice(Rng& rng, const kernel::Frame& frame, const kernel::Degree& degree,
                                           double fraction, const FaceLayers& layers) {
  std::vector<Vec3> pts = rest_points(frame, degree);
  const Vec3 cell(1.0 / degree[0], 1.0 / degree[1], 1.0 / degree[2]);
  for (int i = layers[0]; i <= degree[0] - layers[1]; ++i) {
    for (int j = layers[2]; j <= degree[1] - layers[3]; ++j) {
      for (int k = layers[4]; k <= degree[2] - layers[5]; ++k) {
        const Vec3 r(uniform(rng, -fraction, fraction), uniform(rng, -fraction, fraction),
                     uniform(rng, -fraction, fraction));
        pts[flat_index(degree, i, j, k)] += frame.axes() * r.cwiseProduct(cell);
      }
    }
  }
  return kernel::BernsteinLattice(frame, degree, std::move(pts));
}

kernel::BernsteinLattice random_global_lattice(Rng& rng, const kernel::Frame& frame, const kernel::Degree& degree,
                                               double fraction) {
  return displaced_lattice(rng, frame, degree, fraction, uniform_layers(0));
}

kernel::BernsteinLattice affine_lattice(const kernel::Frame& frame, const kernel::Degree& degree, const Mat3& A,
                                        const Vec3& b) {
  std::vector<Vec3> pts = rest_points(frame, degree);
  for (Vec3& p : pts) p = A * p + b;
  return kernel::BernsteinLattice(frame, degree, std::move(pts));
}

FoldedLattice folded_lattice(const kernel::Frame& frame, const kernel::Degree& degree, int i_lo, int i_hi,
                             double push_cells) {
  if (i_lo < 1 || i_hi < i_lo || i_hi > degree[0] - 1 || degree[1] < 2 || degree[2] < 2) {
    throw std::invalid_argument("folded_lattice: the pushed block must be interior");
  }
  std::vector<Vec3> pts = rest_points(frame, degree);
  const Vec3 push = frame.axes().col(0) * (push_cells / degree[0]);
  for (int i = i_lo; i <= i_hi; ++i) {
    for (int j = 1; j <= degree[1] - 1; ++j) {
      for (int k = 1; k <= degree[2] - 1; ++k) pts[flat_index(degree, i, j, k)] += push;
    }
  }
  return FoldedLattice{kernel::BernsteinLattice(frame, degree, std::move(pts)), i_lo, i_hi, push_cells};
}

double FoldedLattice::closed_form_det(const Vec3& stu) const {
  const kernel::Degree& d = lattice.degree();
  double dg = 0.0;
  for (int i = i_lo; i <= i_hi; ++i) dg += reference_bernstein_derivative(d[0], i, stu[0]);
  auto w = [](int n, double t) { return 1.0 - std::pow(1.0 - t, n) - std::pow(t, n); };
  return 1.0 + (push_cells / d[0]) * dg * w(d[1], stu[1]) * w(d[2], stu[2]);
}

OverlappingBar overlapping_bar() {
  // Centreline: a planar cubic Bézier with crossed inner control points, which makes a loop
  // (self-crossing near s = 0.156 and s = 0.844); curvature radius >= 0.1, so a bar of width 0.05 keeps
  // det J > 0 (checked by dense sampling in the test) while its two arms overlap where the centreline crosses
  // itself.
  const double width = 0.05, height = 0.05;
  const std::array<Eigen::Vector2d, 4> c = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.6, 1.0),
                                            Eigen::Vector2d(-0.6, 1.0), Eigen::Vector2d(1.0, 0.0)};
  // Unit left normals of the control polygon's legs, averaged at inner vertices.
  auto left_normal = [](const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()).normalized(); };
  std::array<Eigen::Vector2d, 4> normal;
  normal[0] = left_normal(c[1] - c[0]);
  normal[3] = left_normal(c[3] - c[2]);
  // The inner normals are doubled: the cross direction of the lattice at s is sum_i B_i(s) normal_i, and with unit
  // normals it nearly vanishes at the top of the loop (s = 1/2: the end normals point up, the inner ones down),
  // leaving det J about -0.005 there. Doubled, it points along the curve's normal for every s.
  constexpr double kInnerNormalScale = 2.0;
  for (int i = 1; i <= 2; ++i)
    normal[i] = kInnerNormalScale * (left_normal(c[i] - c[i - 1]) + left_normal(c[i + 1] - c[i])).normalized();

  Mat3 axes = Mat3::Zero();
  axes(0, 0) = 1.0;
  axes(1, 1) = width;
  axes(2, 2) = height;
  const kernel::Frame frame(Vec3(0.0, -0.5 * width, 0.0), axes);
  const kernel::Degree degree{3, 1, 1};
  std::vector<Vec3> pts(16);
  for (int i = 0; i <= 3; ++i) {
    for (int j = 0; j <= 1; ++j) {
      for (int k = 0; k <= 1; ++k) {
        const Eigen::Vector2d xy = c[i] + (j - 0.5) * width * normal[i];
        pts[flat_index(degree, i, j, k)] = Vec3(xy.x(), xy.y(), k * height);
      }
    }
  }

  // The exact crossing C(s1) = C(s2) by Newton on the 2×2 system (C the centreline polynomial).
  auto curve = [&](double s) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    for (int i = 0; i <= 3; ++i) p += reference_bernstein(3, i, s) * c[i];
    return p;
  };
  auto tangent = [&](double s) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    for (int i = 0; i <= 3; ++i) p += reference_bernstein_derivative(3, i, s) * c[i];
    return p;
  };
  double s1 = 0.156, s2 = 0.844;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = curve(s1) - curve(s2);
    Eigen::Matrix2d jac;
    jac.col(0) = tangent(s1);
    jac.col(1) = -tangent(s2);
    const Eigen::Vector2d step = jac.lu().solve(r);
    s1 -= step[0];
    s2 -= step[1];
  }
  OverlappingBar bar{kernel::BernsteinLattice(frame, degree, std::move(pts)), frame.to_world(Vec3(s1, 0.5, 0.5)),
                     frame.to_world(Vec3(s2, 0.5, 0.5)), Vec3::Zero()};
  const Eigen::Vector2d cross = curve(s1);
  bar.image = Vec3(cross.x(), cross.y(), 0.5 * height);
  return bar;
}

}  // namespace ffd::test
