// The trivariate Bernstein lattice of Sederberg & Parry 1986 (eqs. 1–2) and its stage.
//
// Inside the box F(x) = sum_ijk B_i^l(s) B_j^m(t) B_k^n(u) P_ijk with (s,t,u) = M^-1 (x - X0); outside F(x) = x.
// Paper notation (s,t,u, P, B, l,m,n) is used throughout this header and lattice.cpp.
// Control points are stored k fastest: index(i,j,k) = (i*(m+1) + j)*(n+1) + k (docs/stack-format.md).
#pragma once

#include "ffd/kernel/bernstein/basis.hpp"
#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/types.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace ffd::kernel {

/// Faces of the box, in the order s=0, s=1, t=0, t=1, u=0, u=1.
enum class Face { S0 = 0, S1, T0, T1, U0, U1 };

/// How many layers of control points at rest each face keeps, and the continuity that gives with the
/// identity outside: 0 layers → C-1 (the face moved: a global lattice), 1 → C0, >= 2 → C1.
struct RestLayers {
  std::array<int, 6> layers{0, 0, 0, 0, 0, 0};
  /// -1, 0 or 1 for face f.
  int continuity(Face f) const { return layers[static_cast<int>(f)] == 0 ? -1 : (layers[static_cast<int>(f)] == 1 ? 0 : 1); }
  /// Minimum continuity over the six faces.
  int min_continuity() const;
  /// Local lattice: every face keeps at least one rest layer, so the map is continuous (identity on the boundary).
  bool is_local() const { return min_continuity() >= 0; }
};

class BernsteinLattice {
 public:
  /// Undeformed lattice (P = P0, the identity). Throws InvalidArgument when a degree is outside 1..kMaxDegree.
  BernsteinLattice(const Frame& frame, const Degree& degree);
  /// Lattice with the given absolute control points ((l+1)(m+1)(n+1), k fastest). Throws InvalidArgument on a
  /// wrong count or a non-finite value (the message names the control point).
  BernsteinLattice(const Frame& frame, const Degree& degree, std::vector<Vec3> control_points);

  const Frame& frame() const { return frame_; }
  const Degree& degree() const { return degree_; }
  int num_control_points() const { return static_cast<int>(points_.size()); }
  int index(int i, int j, int k) const { return (i * (degree_[1] + 1) + j) * (degree_[2] + 1) + k; }

  const std::vector<Vec3>& control_points() const { return points_; }
  const Vec3& control_point(int i, int j, int k) const { return points_[index(i, j, k)]; }
  /// Throws InvalidArgument on a non-finite value.
  void set_control_point(int i, int j, int k, const Vec3& p);
  /// P0_ijk = X0 + (i/l) S + (j/m) T + (k/n) U.
  Vec3 rest_position(int i, int j, int k) const;
  Vec3 displacement(int i, int j, int k) const { return control_point(i, j, k) - rest_position(i, j, k); }

  /// Forward map of one world point (identity outside the box).
  Vec3 map(const Vec3& x) const;
  /// Forward map in local coordinates: F as a function of stu (any stu; the polynomial is extended).
  Vec3 map_local(const Vec3& stu) const;
  /// [dF/ds dF/dt dF/du] at stu (world units per stu unit).
  Mat3 local_derivatives(const Vec3& stu) const;
  /// F and [dF/ds dF/dt dF/du] together.
  void map_and_local_derivatives(const Vec3& stu, Vec3& y, Mat3& D) const;
  /// World Jacobian dF/dx = [dF/ds dF/dt dF/du] M^-1; identity outside the box.
  Mat3 jacobian(const Vec3& x) const;
  double det_jacobian(const Vec3& x) const { return jacobian(x).determinant(); }

  /// Batch forward map, row-major n×3 in world units; in and out may alias. Vectorised (the evaluation core at the
  /// processor's best SIMD target) and parallel (TBB); safe to call from several threads at once.
  template <class T>
  void map(const T* xyz_in, T* xyz_out, std::size_t n) const;

  /// The lane-major control net of the evaluation core (bernstein/eval.hpp), rebuilt on every control point edit
  /// and shared by copies of the lattice; read-only, so safe to read from any thread. T is float or double.
  template <class T>
  const bernstein::LaneNet<T>& lane_net() const;

  /// det of the world Jacobian as an exact Bernstein polynomial in stu, degree (3l-1, 3m-1, 3n-1).
  BernsteinPoly3 det_jacobian_polynomial() const;
  /// Rounding-error companion of det_jacobian_polynomial(): the same computation on absolute values, so
  /// that |computed - exact| <= det_rounding_factor() * eps * abs_poly, coefficient-wise.
  BernsteinPoly3 det_jacobian_abs_polynomial() const;
  /// Both at once (the product work is shared); `abs_poly` may be null.
  BernsteinPoly3 det_jacobian_polynomial(BernsteinPoly3* abs_poly) const;
  /// The gamma_n-style factor of the bound above: the longest chain of roundings in the computation.
  double det_rounding_factor() const;

  /// The lattice's control net as a vector Bernstein volume (for subdivision).
  BernsteinVolume3 as_volume() const;

  /// Rest layers per face and the continuity they give.
  RestLayers rest_layers(double tolerance_rel = 1e-12) const;

  /// Least-squares affine part F(x) ≈ A x + b over the control points (A = I, b = 0 for a rest lattice).
  void affine_part(Mat3& A, Vec3& b) const;

  double diameter() const { return frame_.diameter(); }

  /// Upper bound of the operator norm of the Jacobian over the box: dF/ds is l times a convex combination of
  /// the control-point differences along s (likewise t, u), so |J| <= |[l dS, m dT, n dU]|_F |M^-1|_2 with dS the
  /// largest |P_{i+1,j,k} - P_{i,j,k}| and M the frame's axes.
  double jacobian_norm_bound() const;

 private:
  void rebuild_nets();

  struct Nets {
    bernstein::LaneNet<double> d;
    bernstein::LaneNet<float> f;
  };

  Frame frame_;
  Degree degree_;
  std::vector<Vec3> points_;
  std::shared_ptr<const Nets> nets_;
};

template <>
const bernstein::LaneNet<double>& BernsteinLattice::lane_net<double>() const;
template <>
const bernstein::LaneNet<float>& BernsteinLattice::lane_net<float>() const;

/// Points bound to a lattice frame once (local coordinates and 1D bases), so that the forward map can be
/// re-applied after any control-point edit without recomputing them: the interactive CAD path
/// (libigl's "precompute, then apply"). Row-major n×3 input; memory (l+m+n+4) + 3 values per point (bases, the
/// inside flag, the point). apply() is vectorised and parallel (TBB); it allocates nothing.
template <class T>
class LatticeBinding {
 public:
  LatticeBinding(const BernsteinLattice& lattice, const T* xyz, std::size_t n);
  std::size_t size() const { return n_; }
  /// Apply the current control points of `lattice` (same frame and degree as at binding, else
  /// InvalidArgument) to the bound points: out is row-major n×3.
  void apply(const BernsteinLattice& lattice, T* xyz_out) const;

 private:
  Frame frame_;
  Degree degree_;
  std::size_t n_ = 0;
  std::vector<T> rest_;   // original points, row-major, padded to whole blocks (returned as-is outside the box)
  std::vector<T> bases_;  // per block of bernstein::kBindBlock points, lane-major (bernstein::bind_bases)
};

/// A Bernstein lattice as a stack stage.
class BernsteinStage final : public Stage {
 public:
  explicit BernsteinStage(BernsteinLattice lattice, std::string name = {});

  const BernsteinLattice& lattice() const { return lattice_; }
  /// Replace the lattice (same or different frame); cached data are rebuilt.
  void set_lattice(BernsteinLattice lattice);

  std::string_view type() const override { return "bernstein"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override { return lattice_.map(x); }
  void map(const double* in, double* out, std::size_t n) const override { lattice_.map(in, out, n); }
  void map(const float* in, float* out, std::size_t n) const override { lattice_.map(in, out, n); }
  Mat3 jacobian(const Vec3& x) const override { return lattice_.jacobian(x); }
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override;
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override;
  void inverse(const double* in, double* out, InverseStatus* status, std::size_t n,
               const InverseOptions& options = {}) const override;
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override;
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  bool is_global() const override { return !local_; }
  Frame region() const override { return lattice_.frame(); }
  double diameter() const override { return lattice_.diameter(); }
  double lipschitz_bound() const override;
  std::optional<PolynomialPiece> polynomial_piece() const override {
    return PolynomialPiece{lattice_.frame(), lattice_.degree(), lattice_.control_points()};
  }
  std::unique_ptr<Stage> clone() const override { return std::make_unique<BernsteinStage>(*this); }

 private:
  void rebuild();

  BernsteinLattice lattice_;
  std::string name_;
  bool local_ = true;
  // Inverse start: the least-squares affine part's inverse, in stu: stu0 = start_A_ (y - start_b_).
  Mat3 start_A_;
  Vec3 start_b_;
};

}  // namespace ffd::kernel
