// The shape_by_example stage (docs/stack-format.md "shape_by_example", docs/certificates.md "Parameter boxes"):
// Sloan, Rose & Cohen, "Shape by Example" (I3D 2001), on lattices.
//
// Each example is a control net of one frame and degree, placed at a point p_i of an abstract parameter space of
// dimension D (the stage's `parameters`, e.g. ["bend"]). The cardinal bases w_i(p) (CardinalBases) interpolate
// w_i(p_j) = delta_ij; pseudo-examples prescribe their values at more points. The stage at `at` is the Bernstein
// lattice with net
//
//   P(at) = sum_i w_i(at) P_i = P_0 + sum_{i>=1} w_i(at) (P_i - P_0),
//
// the two forms being equal because the bases sum to 1 everywhere (CardinalBases). The map, Jacobian, inverse,
// every preimage, the region, the Lipschitz bound and the polynomial piece (so the exact mass path) are that
// lattice's: the stage is a PosedLatticeStage (ffd/kernel/stages/bernstein/posed.hpp) of P(at).
//
// What the stage adds is the certificate over a box of parameters (certify_parameter_box): on a sub-box of p the
// weights w_1..w_{N-1} lie in intervals (bounded exactly: the linear part is affine, each radial term is monotone in
// the distance), and the lattice blend P_0 + sum w_i (P_i - P_0) over that box of weights is certified by the blend
// stage's weight-box certificate; sub-boxes of p are halved until decided.
#pragma once

#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stages/bernstein/posed.hpp"
#include "ffd/kernel/stages/blend/blend.hpp"

#include <Eigen/Dense>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ffd::kernel {

/// A point of the parameter space where the bases take prescribed values: one weight per real example, summing
/// to 1 (so the bases still sum to 1 everywhere).
struct PseudoExample {
  std::vector<double> at;
  std::vector<double> weights;
};

/// The radial profile of the bases: the uniform cubic B-spline, scaled so that b(0) = 1 and b(u) = 0 for u >= 1:
/// b(u) = 1 - 6u^2 + 6u^3 on [0, 1/2], 2(1 - u)^3 on [1/2, 1]. Decreasing on [0, 1], C2.
double radial_bspline(double u);

/// Sloan, Rose & Cohen's cardinal bases over the centres c_j (the examples, then the pseudo-examples):
///
///   w_i(p) = a_i0 + sum_d a_id (p_d - pbar_d) + sum_j r_ij b(|p - c_j| / alpha_j),
///
/// - the linear part (a) is the least-squares fit of the values (delta_ij at the examples, the prescribed weights at
///   the pseudo-examples), in coordinates centred on the centres' mean pbar, minimum-norm when the centres do not
///   determine it (Eigen's complete orthogonal decomposition) — centred, the fit of a constant is that constant, so
///   the bases sum to 1 everywhere;
/// - the radial part (r) interpolates the linear fit's residual at every centre, so w_i(c_j) is exact;
/// - alpha_j, the B-spline's radius at centre j, is twice the distance to the nearest other centre, as in the paper.
///
/// Immutable; const methods are thread-safe.
class CardinalBases {
 public:
  /// `examples`: the example points (at least 1), each of the same dimension D >= 1; `pseudo`: the pseudo-examples
  /// (same dimension, one weight per example). Throws InvalidArgument naming the entry on a dimension mismatch, a
  /// non-finite value, two centres at the same point, pseudo weights of the wrong count or not summing to 1 (within
  /// 1e-9), or a singular radial system (its reciprocal condition number below 1e-12).
  CardinalBases(std::vector<std::vector<double>> examples, std::vector<PseudoExample> pseudo = {});

  int dimension() const { return dimension_; }
  int num_examples() const { return num_examples_; }
  /// The centres: the examples, then the pseudo-examples.
  const std::vector<std::vector<double>>& centres() const { return centres_; }
  /// alpha_j of centre j (infinity for a single centre, which has no radial term).
  double radius(int centre) const { return radius_[centre]; }

  /// w_i(p), one per example. InvalidArgument when p has the wrong dimension or is not finite.
  std::vector<double> weights(const std::vector<double>& p) const;
  /// Proven bounds of w_i over the box of parameters (one interval per dimension), one interval per example;
  /// rounding is covered by a margin.
  std::vector<WeightInterval> weight_bounds(const std::vector<WeightInterval>& box) const;

 private:
  int dimension_ = 0;
  int num_examples_ = 0;
  std::vector<std::vector<double>> centres_;
  std::vector<double> radius_;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd linear_;  // (D+1) x N_examples: a_i0, a_id
  Eigen::MatrixXd radial_;  // N_centres x N_examples: r_ij
};

/// One example of the stage: its point in the parameter space and its control net (absolute positions,
/// (l+1)(m+1)(n+1) in the lattice index order).
struct ShapeExample {
  std::string name;
  std::vector<double> at;
  std::vector<Vec3> control_points;
};

/// Most examples the parameter-box certificate takes: the weight-box certificate takes kMaxWeightBoxShapes
/// differences P_i - P_0.
inline constexpr int kMaxParameterBoxExamples = kMaxWeightBoxShapes + 1;

/// The result of the parameter-box certificate. Its budget is CertifyOptions' (max_boxes counts the sub-boxes of
/// (stu, weights) examined by every weight-box certificate together; max_depth the halvings of the parameter box).
struct ParameterBoxCertificate {
  /// Valid: det J > 0 proven for every stu in the lattice box and every p in the parameter box. Fold: det J <= 0
  /// (within rounding) at the lattice of `fold_at`, point `fold`. Undecided: the budget ran out on `failed_box`, or
  /// there are more than kMaxParameterBoxExamples examples.
  Verdict verdict = Verdict::Undecided;
  /// A proven lower bound of det J over the lattice box and the whole parameter box; -inf unless Valid.
  double min_det_lower_bound = -std::numeric_limits<double>::infinity();
  std::optional<std::vector<double>> fold_at;
  std::optional<Fold> fold;
  /// The sub-box of parameters that folded or was not decided; empty when valid.
  std::vector<WeightInterval> failed_box;
  long parameter_boxes = 0;
  long boxes_examined = 0;
  std::string detail;
};

class ShapeByExampleStage;

/// Certifies det J > 0 of the stage's lattice for every p in `box` (one interval per parameter). Runs on the calling
/// thread (`options.progress` is called there). InvalidArgument on a box of the wrong dimension or with lo > hi.
ParameterBoxCertificate certify_parameter_box(const ShapeByExampleStage& stage, const std::vector<WeightInterval>& box,
                                              const CertifyOptions& options = {});

/// Shape by example as a stack stage. Immutable but for set_at; const methods are thread-safe (they read the posed
/// lattice only).
class ShapeByExampleStage final : public PosedLatticeStage {
 public:
  /// Throws InvalidArgument (naming the example or entry) when a net's size is not the lattice's, a value is not
  /// finite, `parameters` is empty or its names are empty or repeated, an `at` has the wrong dimension, the bases
  /// cannot be built (CardinalBases), or the parameter box has the wrong dimension or an interval with lo > hi.
  ShapeByExampleStage(Frame frame, Degree degree, std::vector<std::string> parameters,
                      std::vector<ShapeExample> examples, std::vector<PseudoExample> pseudo, std::vector<double> at,
                      std::optional<std::vector<WeightInterval>> parameter_box = std::nullopt, std::string name = {});

  const Frame& frame() const { return first_.frame(); }
  const Degree& degree() const { return first_.degree(); }
  const std::vector<std::string>& parameters() const { return parameters_; }
  const std::vector<ShapeExample>& examples() const { return examples_; }
  const std::vector<PseudoExample>& pseudo_examples() const { return pseudo_; }
  const std::vector<double>& at() const { return at_; }
  const std::optional<std::vector<WeightInterval>>& parameter_box() const { return parameter_box_; }
  const CardinalBases& bases() const { return bases_; }
  /// w_i(at), one per example.
  const std::vector<double>& weights() const { return weights_; }
  /// The lattice at any point p of the parameter space (InvalidArgument on a wrong dimension or non-finite p).
  BernsteinLattice lattice_at(const std::vector<double>& p) const;
  /// The lattice of the weights w (one per example; their sum is taken to be 1): P_0 + sum_{i>=1} w_i (P_i - P_0).
  BernsteinLattice lattice_of_weights(const std::vector<double>& w) const;
  /// The blend form: P_0 and the differences P_i - P_0 (i >= 1), what the parameter-box certificate certifies.
  const BernsteinLattice& first_example() const { return first_; }
  const std::vector<BlendShape>& differences() const { return differences_; }
  /// True when every example keeps a rest layer on every face, so the lattice is local for every p.
  bool local_for_every_p() const { return local_all_; }
  /// Re-pose at p (the parameter box is kept). Same throws as lattice_at.
  void set_at(std::vector<double> p);
  std::string_view type() const override { return "shape_by_example"; }
  /// The lattice certificate at `at`; with a parameter box also certify_parameter_box, combined (worst verdict
  /// wins): rule "parameter_box". Valid over the box only when det J > 0 is proven on it and every example is local
  /// (rest_boundary); otherwise injectivity is proven at `at` only and the verdict is `undecided`.
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  bool is_global() const override { return parameter_box_ ? !local_all_ : posed().is_global(); }
  std::unique_ptr<Stage> clone() const override { return std::make_unique<ShapeByExampleStage>(*this); }

 private:
  struct Parts;
  explicit ShapeByExampleStage(Parts parts);

  std::vector<std::string> parameters_;
  std::vector<ShapeExample> examples_;
  std::vector<PseudoExample> pseudo_;
  std::vector<double> at_;
  std::optional<std::vector<WeightInterval>> parameter_box_;
  CardinalBases bases_;
  BernsteinLattice first_;
  std::vector<BlendShape> differences_;
  bool local_all_ = true;
  std::vector<double> weights_;
};

}  // namespace ffd::kernel
