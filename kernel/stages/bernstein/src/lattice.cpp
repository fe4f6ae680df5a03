// Bernstein lattice (Sederberg & Parry 1986): scalar map, derivatives, the exact det J polynomial, rest
// layers, affine part and the precompute/apply binding. Paper notation: s,t,u; P; B; l,m,n.
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "det_polynomial.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ffd::kernel {

namespace {

void check_degree(const Degree& d) {
  for (int a = 0; a < 3; ++a)
    if (d[a] < 1 || d[a] > kMaxDegree) {
      std::ostringstream os;
      os << "lattice: degree [" << d[0] << "," << d[1] << "," << d[2] << "] out of range (each 1.." << kMaxDegree << ")";
      throw InvalidArgument(os.str());
    }
}

}  // namespace

int RestLayers::min_continuity() const {
  int c = 1;
  for (int f = 0; f < 6; ++f) c = std::min(c, continuity(static_cast<Face>(f)));
  return c;
}

BernsteinLattice::BernsteinLattice(const Frame& frame, const Degree& degree) : frame_(frame), degree_(degree) {
  check_degree(degree);
  points_.resize(static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1));
  for (int i = 0; i <= degree[0]; ++i)
    for (int j = 0; j <= degree[1]; ++j)
      for (int k = 0; k <= degree[2]; ++k) points_[index(i, j, k)] = rest_position(i, j, k);
  rebuild_nets();
}

BernsteinLattice::BernsteinLattice(const Frame& frame, const Degree& degree, std::vector<Vec3> control_points)
    : frame_(frame), degree_(degree), points_(std::move(control_points)) {
  check_degree(degree);
  const std::size_t expected = static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1);
  if (points_.size() != expected) {
    std::ostringstream os;
    os << "lattice: " << points_.size() << " control points, expected " << expected << " for degree [" << degree[0]
       << "," << degree[1] << "," << degree[2] << "]";
    throw InvalidArgument(os.str());
  }
  for (std::size_t q = 0; q < points_.size(); ++q)
    if (!points_[q].allFinite()) {
      const int n1 = degree[2] + 1, m1 = degree[1] + 1;
      std::ostringstream os;
      os << "lattice: control point " << q << " (i,j,k = " << q / (m1 * n1) << "," << (q / n1) % m1 << "," << q % n1
         << ") is not finite";
      throw InvalidArgument(os.str());
    }
  rebuild_nets();
}

void BernsteinLattice::rebuild_nets() {
  // A new net, never an edit of the shared one: copies of the lattice keep reading theirs.
  auto nets = std::make_shared<Nets>();
  nets->d = bernstein::LaneNet<double>(frame_, degree_, points_);
  nets->f = bernstein::LaneNet<float>(frame_, degree_, points_);
  nets_ = std::move(nets);
}

template <>
const bernstein::LaneNet<double>& BernsteinLattice::lane_net<double>() const {
  return nets_->d;
}
template <>
const bernstein::LaneNet<float>& BernsteinLattice::lane_net<float>() const {
  return nets_->f;
}

void BernsteinLattice::set_control_point(int i, int j, int k, const Vec3& p) {
  if (!p.allFinite()) throw InvalidArgument("lattice: control point must be finite");
  if (i < 0 || j < 0 || k < 0 || i > degree_[0] || j > degree_[1] || k > degree_[2])
    throw InvalidArgument("lattice: control point index out of range");
  points_[index(i, j, k)] = p;
  rebuild_nets();
}

Vec3 BernsteinLattice::rest_position(int i, int j, int k) const {
  return frame_.to_world(Vec3(double(i) / degree_[0], double(j) / degree_[1], double(k) / degree_[2]));
}

Vec3 BernsteinLattice::map_local(const Vec3& stu) const {
  Vec3 f;
  bernstein::evaluate_point(nets_->d.view(), stu.data(), f.data(), nullptr);
  return f;
}

Vec3 BernsteinLattice::map(const Vec3& x) const {
  const Vec3 stu = frame_.to_local(x);
  if (!in_unit_cube(stu)) return x;
  return map_local(stu);
}

void BernsteinLattice::map_and_local_derivatives(const Vec3& stu, Vec3& y, Mat3& D) const {
  double d[9];
  bernstein::evaluate_point(nets_->d.view(), stu.data(), y.data(), d);
  for (int c = 0; c < 3; ++c)
    for (int a = 0; a < 3; ++a) D(c, a) = d[3 * c + a];
}

Mat3 BernsteinLattice::local_derivatives(const Vec3& stu) const {
  Vec3 y;
  Mat3 D;
  map_and_local_derivatives(stu, y, D);
  return D;
}

Mat3 BernsteinLattice::jacobian(const Vec3& x) const {
  const Vec3 stu = frame_.to_local(x);
  if (!in_unit_cube(stu)) return Mat3::Identity();
  return local_derivatives(stu) * frame_.inverse_axes();
}

BernsteinPoly3 BernsteinLattice::det_jacobian_polynomial(BernsteinPoly3* abs_poly) const {
  return detail::mixed_det_jacobian_polynomial(*this, *this, *this, abs_poly);
}

BernsteinPoly3 BernsteinLattice::det_jacobian_polynomial() const { return det_jacobian_polynomial(nullptr); }

BernsteinPoly3 BernsteinLattice::det_jacobian_abs_polynomial() const {
  BernsteinPoly3 a;
  det_jacobian_polynomial(&a);
  return a;
}

double BernsteinLattice::det_rounding_factor() const {
  // Roundings along the longest chain: the difference (1), the two convolutions with their sums (each at
  // most the number of terms of the smaller factor), the binomial scalings (about 6 each), the final sums
  // and the division by det M. A generous gamma_n with n counted this way.
  const int na = degree_[0] * (degree_[1] + 1) * (degree_[2] + 1);
  return 4.0 * (1 + 2 * na + 40);
}

BernsteinVolume3 BernsteinLattice::as_volume() const { return BernsteinVolume3{degree_, points_}; }

RestLayers BernsteinLattice::rest_layers(double tolerance_rel) const {
  const double tol = tolerance_rel * diameter();
  RestLayers r;
  auto layer_at_rest = [&](int dir, int layer) {
    for (int i = 0; i <= degree_[0]; ++i)
      for (int j = 0; j <= degree_[1]; ++j)
        for (int k = 0; k <= degree_[2]; ++k) {
          const int idx[3] = {i, j, k};
          if (idx[dir] != layer) continue;
          if ((control_point(i, j, k) - rest_position(i, j, k)).norm() > tol) return false;
        }
    return true;
  };
  for (int dir = 0; dir < 3; ++dir) {
    const int n = degree_[dir];
    int lo = 0, hi = 0;
    while (lo <= n && layer_at_rest(dir, lo)) ++lo;
    while (hi <= n && layer_at_rest(dir, n - hi)) ++hi;
    r.layers[2 * dir] = lo;
    r.layers[2 * dir + 1] = hi;
  }
  return r;
}

double BernsteinLattice::jacobian_norm_bound() const {
  // Column a of D = dF/d(s,t,u) is deg_a times a convex combination of the control-point differences along a, so
  // |col_a| <= deg_a * max |dP_a| and |col_a - M_a| <= deg_a * max |dP_a - M_a / deg_a| (M_a the frame's axis, the
  // rest difference). J = D M^-1, so |J| <= |D|_F |M^-1| and |J| <= 1 + |D - M|_F |M^-1|; the second is tight near
  // the rest state, the first for large deformations.
  const Mat3& M = frame_.axes();
  double largest[3] = {0.0, 0.0, 0.0}, deviation[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i <= degree_[0]; ++i)
    for (int j = 0; j <= degree_[1]; ++j)
      for (int k = 0; k <= degree_[2]; ++k) {
        const Vec3& p = control_point(i, j, k);
        const int next[3][3] = {{i + 1, j, k}, {i, j + 1, k}, {i, j, k + 1}};
        for (int a = 0; a < 3; ++a) {
          if ((a == 0 ? i : a == 1 ? j : k) >= degree_[a]) continue;
          const Vec3 d = control_point(next[a][0], next[a][1], next[a][2]) - p;
          largest[a] = std::max(largest[a], d.norm());
          deviation[a] = std::max(deviation[a], (d - M.col(a) / degree_[a]).norm());
        }
      }
  double full = 0.0, dev = 0.0;
  for (int a = 0; a < 3; ++a) {
    full += (degree_[a] * largest[a]) * (degree_[a] * largest[a]);
    dev += (degree_[a] * deviation[a]) * (degree_[a] * deviation[a]);
  }
  const double inv = frame_.inverse_axes().operatorNorm();
  // Rounding: the differences and the norms carry relative errors of a few ulps; one part in 1e12 covers them.
  return std::min(std::sqrt(full) * inv, 1.0 + std::sqrt(dev) * inv) * (1.0 + 1e-12);
}

void BernsteinLattice::affine_part(Mat3& A, Vec3& b) const {
  // Least squares P_ijk ≈ A P0_ijk + b over all control points (normal equations of a 4×4 system).
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 3> R = Eigen::Matrix<double, 4, 3>::Zero();
  for (int i = 0; i <= degree_[0]; ++i)
    for (int j = 0; j <= degree_[1]; ++j)
      for (int k = 0; k <= degree_[2]; ++k) {
        Eigen::Vector4d h;
        h << rest_position(i, j, k), 1.0;
        N += h * h.transpose();
        R += h * control_point(i, j, k).transpose();
      }
  const Eigen::Matrix<double, 4, 3> X = N.ldlt().solve(R);
  A = X.topRows<3>().transpose();
  b = X.row(3).transpose();
}

}  // namespace ffd::kernel
