// The blend stage: lattice blend shapes (docs/stack-format.md "blend", docs/certificates.md "Blend weight boxes").
//
// A base Bernstein lattice and K shapes, each a displacement net dP_k of the same frame and degree, posed by the
// weights w:
//
//   P(w) = P_base + sum_k w_k dP_k,
//
// a Bernstein lattice for every w. The map, Jacobian, inverse, every preimage, the region, the Lipschitz bound and
// the polynomial piece (so the exact mass path) are those of the lattice at the stage's weights: the stage is a
// PosedLatticeStage (ffd/kernel/stages/bernstein/posed.hpp) of P(weights).
//
// What the blend adds is the certificate over a box of weights. Each column of the lattice Jacobian is affine in
// w, so det J is a polynomial of total degree 3 in (w_1..w_K) and of degree (3l-1, 3m-1, 3n-1) in stu; its tensor
// Bernstein form over (stu, the weight box), degree 3 per weight, bounds det J for every pose of the box at once
// (certify_weight_box, kernel/stages/blend/src/weight_box_certificate.cpp).
#pragma once

#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stages/bernstein/posed.hpp"

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ffd::kernel {

/// One blend shape: the displacement of every control point at weight 1, world units, (l+1)(m+1)(n+1) vectors in the
/// lattice index order (k fastest).
struct BlendShape {
  std::string name;
  std::vector<Vec3> displacements;
};

/// A closed interval of one weight, lo <= hi.
struct WeightInterval {
  double lo = 0.0;
  double hi = 1.0;
};

/// Most shapes the weight-box certificate takes: its tensor Bernstein form has 4^K coefficient polynomials and is
/// built from 8^K mixed determinants. Beyond, the weight-box certificate answers `undecided`.
inline constexpr int kMaxWeightBoxShapes = 4;

/// The result of the weight-box certificate. Its budget is CertifyOptions' (max_depth counts the halvings of stu and
/// of the weights along one path, max_boxes the sub-boxes of (stu, weights) examined).
struct WeightBoxCertificate {
  /// Valid: det J > 0 proven for every stu in the lattice box and every pose in the weight box. Fold: det J <= 0
  /// (within rounding) at `fold_weights`, `fold`. Undecided: the budget ran out on `failed_box`, or K is above
  /// kMaxWeightBoxShapes.
  Verdict verdict = Verdict::Undecided;
  /// A proven lower bound of det J (world Jacobian) over the lattice box and the whole weight box; -inf unless the
  /// verdict is Valid.
  double min_det_lower_bound = -std::numeric_limits<double>::infinity();
  /// The folding pose (one weight per shape) and the point there (input space, world units) with det J.
  std::optional<std::vector<double>> fold_weights;
  std::optional<Fold> fold;
  /// The sub-box of weights (and of stu) that folded or was not decided; empty when valid.
  std::vector<WeightInterval> failed_box;
  Vec3 failed_stu_lo = Vec3::Zero(), failed_stu_hi = Vec3::Ones();
  long boxes_examined = 0;
  /// For people: the certified box, or the failing sub-box and the folding pose.
  std::string detail;
};

/// Certifies det J > 0 of P(w) = base + sum_k w_k shapes[k] for every w in `box` (one interval per shape) and every
/// point of the lattice box. Rounding is bounded as in the lattice certificate (docs/certificates.md). Throws
/// InvalidArgument on a shape or box count mismatch, a non-finite value or an interval with lo > hi. Runs on the
/// calling thread; `options.progress` is called there.
WeightBoxCertificate certify_weight_box(const BernsteinLattice& base, const std::vector<BlendShape>& shapes,
                                        const std::vector<WeightInterval>& box, const CertifyOptions& options = {});

/// The lattice blend shapes as a stack stage. Immutable but for set_weights; const methods are thread-safe (they
/// read the posed lattice only).
class BlendStage final : public PosedLatticeStage {
 public:
  /// Throws InvalidArgument when a shape's displacement count is not base.num_control_points(), a value is not
  /// finite, weights.size() != shapes.size(), or the weight box has the wrong length or an interval with lo > hi.
  /// The messages name the shape (from 0) and the entry.
  BlendStage(BernsteinLattice base, std::vector<BlendShape> shapes, std::vector<double> weights,
             std::optional<std::vector<WeightInterval>> weight_box = std::nullopt, std::string name = {});

  const BernsteinLattice& base() const { return base_; }
  const std::vector<BlendShape>& shapes() const { return shapes_; }
  const std::vector<double>& weights() const { return weights_; }
  const std::optional<std::vector<WeightInterval>>& weight_box() const { return weight_box_; }
  /// P(w) for any pose w (one weight per shape; InvalidArgument on a count mismatch or a non-finite weight).
  BernsteinLattice lattice_at(const std::vector<double>& w) const;
  /// Re-pose: P(w) is formed again (the weight box is kept). Same throws as lattice_at.
  void set_weights(std::vector<double> w);
  /// True when the base and every shape keep a rest layer on every face, so P(w) is a local lattice for every w.
  bool local_for_every_pose() const { return local_all_; }

  std::string_view type() const override { return "blend"; }
  /// The lattice certificate at `weights`; with a weight box also certify_weight_box, combined (worst verdict wins):
  /// rule "blend_weight_box". Valid over the box only when det J > 0 is proven on it and the blend is local for
  /// every pose (rest_boundary); a global blend is certified injective at `weights` only, so its verdict is then
  /// `undecided` (docs/certificates.md).
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  /// Without a weight box: the posed lattice's. With one: true unless the blend is local for every pose.
  bool is_global() const override { return weight_box_ ? !local_all_ : posed().is_global(); }
  std::unique_ptr<Stage> clone() const override { return std::make_unique<BlendStage>(*this); }

 private:
  BernsteinLattice base_;
  std::vector<BlendShape> shapes_;
  std::vector<double> weights_;
  std::optional<std::vector<WeightInterval>> weight_box_;
  bool local_all_ = true;
};

}  // namespace ffd::kernel
