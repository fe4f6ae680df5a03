// A stage that is, at its pose, one Bernstein lattice: blend shapes (kernel/stages/blend) and shape by example
// (kernel/stages/shape_by_example) pose a lattice from their own data. The map, Jacobian, inverse, every preimage, the
// region, the Lipschitz bound and the polynomial piece (so the exact mass path) are that lattice's; what such a stage
// adds is a certificate over a family of poses (a box of weights, a box of parameters), combined with the posed
// lattice's by combine_family_certificate (docs/certificates.md §4, §6).
#pragma once

#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ffd::kernel {

/// The lattice stage a posed stage delegates to. Const methods are thread-safe (they read the posed lattice only).
class PosedLatticeStage : public Stage {
 public:
  /// The lattice at the stage's pose: what map, inverse and mass use.
  const BernsteinStage& posed() const { return posed_; }

  using Stage::inverse;
  using Stage::map;
  const std::string& name() const override { return posed_.name(); }
  Vec3 map(const Vec3& x) const override { return posed_.map(x); }
  void map(const double* in, double* out, std::size_t n) const override { posed_.map(in, out, n); }
  void map(const float* in, float* out, std::size_t n) const override { posed_.map(in, out, n); }
  Mat3 jacobian(const Vec3& x) const override { return posed_.jacobian(x); }
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override { posed_.map_and_jacobian(x, y, J); }
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override {
    return posed_.inverse(y, options);
  }
  void inverse(const double* in, double* out, InverseStatus* status, std::size_t n,
               const InverseOptions& options = {}) const override {
    posed_.inverse(in, out, status, n, options);
  }
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override {
    return posed_.all_preimages(y, options);
  }
  Frame region() const override { return posed_.region(); }
  double diameter() const override { return posed_.diameter(); }
  double lipschitz_bound() const override { return posed_.lipschitz_bound(); }
  std::optional<PolynomialPiece> polynomial_piece() const override { return posed_.polynomial_piece(); }

 protected:
  explicit PosedLatticeStage(BernsteinStage posed) : posed_(std::move(posed)) {}
  /// Re-pose: the lattice at the new pose.
  void set_posed(BernsteinLattice lattice) { posed_.set_lattice(std::move(lattice)); }

 private:
  BernsteinStage posed_;
};

/// What a certificate over a family of poses proved.
struct FamilyCertificate {
  Verdict verdict = Verdict::Undecided;
  double min_det_lower_bound = 0.0;
  std::optional<Fold> fold;
  long boxes_examined = 0;
  std::string detail;
};

/// How the combined report names things: the rule of the family certificate ("blend_weight_box"), the family
/// ("weight box"), the pose ("the lattice at weights (0.5, 1)"), and why every pose is injective when all are local
/// or why not otherwise (each starting "; ").
struct FamilyWords {
  std::string rule, family, pose, local, not_local;
};

/// The certificate of a posed stage with a family of poses: the worst verdict wins. Valid over the family only when
/// det J > 0 is proven on it and every pose is a local lattice (rule RULE+rest_boundary); otherwise injectivity is
/// proven at the pose only and the verdict is at best undecided (RULE+the lattice's rule). The lower bound is the
/// family's when the pose lies in it. Runs on the calling thread.
ValidityReport combine_family_certificate(ValidityReport at_pose, const FamilyCertificate& family, bool pose_in_family,
                                          bool local_for_every_pose, const FamilyWords& words);

/// Options whose progress reports the first (`half` 0) or second (`half` 1) half of `options`' progress; they refer
/// to `options`, which must outlive them.
CertifyOptions half_of(const CertifyOptions& options, int half);

}  // namespace ffd::kernel
