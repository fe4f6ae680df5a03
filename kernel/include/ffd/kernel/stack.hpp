// Deformation stack (hierarchical FFD, docs/design.md §1): F = F_k ∘ … ∘ F_1. Each stage's frame lives in the
// space its input is in. Jacobians multiply by the chain rule; the inverse applies the stage inverses in
// reverse order. Callers see stages only through the Stage interface.
#pragma once

#include "ffd/kernel/stage.hpp"

#include <memory>
#include <string>
#include <vector>

namespace ffd::kernel {

/// Per-stage report plus the combined verdict.
struct StackReport {
  Verdict verdict = Verdict::Valid;
  std::vector<ValidityReport> stages;
};

class DeformationStack {
 public:
  DeformationStack() = default;
  DeformationStack(const DeformationStack& other);
  DeformationStack& operator=(const DeformationStack& other);
  DeformationStack(DeformationStack&&) noexcept = default;
  DeformationStack& operator=(DeformationStack&&) noexcept = default;

  /// Appends a stage: it acts on the result of the stages before it.
  void push_back(std::unique_ptr<Stage> stage);
  std::size_t size() const { return stages_.size(); }
  bool empty() const { return stages_.empty(); }
  const Stage& stage(std::size_t i) const { return *stages_.at(i); }
  Stage& stage(std::size_t i) { return *stages_.at(i); }
  /// Units string of the stack file ("mm" by default); informative.
  const std::string& units() const { return units_; }
  void set_units(std::string units) { units_ = std::move(units); }

  Vec3 map(const Vec3& x) const;
  /// Batch map, row-major n×3 (in and out may alias).
  void map(const double* xyz_in, double* xyz_out, std::size_t n) const;
  void map(const float* xyz_in, float* xyz_out, std::size_t n) const;
  /// Chain rule: J = J_k(x_{k-1}) … J_1(x).
  Mat3 jacobian(const Vec3& x) const;
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const;

  /// Reverse-order inverse; fails (status of the failing stage) when a stage has no preimage.
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const;
  void inverse(const double* xyz_in, double* xyz_out, InverseStatus* status, std::size_t n,
               const InverseOptions& options = {}) const;

  /// Certificate of every stage; combined verdict = worst.
  StackReport certify(const CertifyOptions& options = {}) const;

 private:
  std::vector<std::unique_ptr<Stage>> stages_;
  std::string units_ = "mm";
};

}  // namespace ffd::kernel
