// The generic defaults of the Stage interface (kernel/src/stage.cpp): a stage that implements only the required
// methods (an affine map x -> A x + b on a box, global) gets batch maps in double and float and a batch inverse
// that agree with its one-point methods, in place as well.
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stage.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

using ffd::kernel::CertifyOptions;
using ffd::kernel::Frame;
using ffd::kernel::InverseOptions;
using ffd::kernel::InverseResult;
using ffd::kernel::InverseStatus;
using ffd::kernel::Mat3;
using ffd::kernel::Stage;
using ffd::kernel::ValidityReport;
using ffd::kernel::Vec3;

namespace {

class AffineStage final : public Stage {
 public:
  AffineStage(const Mat3& a, const Vec3& b) : a_(a), b_(b), box_(Frame::axis_aligned(Vec3::Constant(-2), Vec3::Constant(2))) {}
  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "affine_test"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override { return a_ * x + b_; }
  Mat3 jacobian(const Vec3&) const override { return a_; }
  InverseResult inverse(const Vec3& y, const InverseOptions&) const override {
    InverseResult r;
    const Vec3 x = a_.partialPivLu().solve(y - b_);
    if (!ffd::kernel::in_unit_cube(box_.to_local(x))) {
      r.status = InverseStatus::NoPreimage;
      return r;
    }
    r.point = x;
    r.status = InverseStatus::Converged;
    r.residual = (map(x) - y).norm();
    return r;
  }
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& o) const override {
    const InverseResult r = inverse(y, o);
    return r.ok() ? std::vector<Vec3>{r.point} : std::vector<Vec3>{};
  }
  ValidityReport certify(const CertifyOptions&) const override {
    ValidityReport r;
    r.verdict = a_.determinant() > 0 ? ffd::kernel::Verdict::Valid : ffd::kernel::Verdict::Fold;
    return r;
  }
  bool is_global() const override { return true; }
  Frame region() const override { return box_; }
  double lipschitz_bound() const override { return a_.norm(); }  // Frobenius >= operator norm
  std::unique_ptr<Stage> clone() const override { return std::make_unique<AffineStage>(*this); }

 private:
  Mat3 a_;
  Vec3 b_;
  Frame box_;
  std::string name_;
};

}  // namespace

TEST_CASE("stage defaults: batch map (double, float, in place), batch inverse and diameter agree with the one-point methods",
          "[kernel][stage]") {
  Mat3 a;
  a << 1.2, 0.1, 0.0, -0.05, 0.9, 0.2, 0.0, 0.1, 1.1;
  const AffineStage st(a, Vec3(0.3, -0.2, 0.1));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.9, 1.9);
  const std::size_t n = 5000;  // several TBB chunks and a partial one
  std::vector<double> x(3 * n), y(3 * n);
  for (double& v : x) v = u(rng);
  st.map(x.data(), y.data(), n);
  std::vector<float> xf(x.begin(), x.end()), yf(3 * n);
  st.map(xf.data(), yf.data(), n);
  std::vector<double> inplace = x;
  st.map(inplace.data(), inplace.data(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 e = st.map(Vec3(x[3 * i], x[3 * i + 1], x[3 * i + 2]));
    for (int c = 0; c < 3; ++c) {
      REQUIRE(y[3 * i + c] == e[c]);
      REQUIRE(inplace[3 * i + c] == e[c]);
      REQUIRE(std::abs(yf[3 * i + c] - static_cast<float>(st.map(Vec3(xf[3 * i], xf[3 * i + 1], xf[3 * i + 2]))[c])) <= 1e-6f * 4);
    }
  }
  // The inverse of the images: the points back; a point far outside the image has no preimage (NaN, NoPreimage).
  y.insert(y.end(), {100.0, 100.0, 100.0});
  std::vector<double> back(3 * (n + 1));
  std::vector<InverseStatus> status(n + 1);
  st.inverse(y.data(), back.data(), status.data(), n + 1);
  for (std::size_t i = 0; i < n; ++i) {
    REQUIRE(status[i] == InverseStatus::Converged);
    for (int c = 0; c < 3; ++c) REQUIRE(std::abs(back[3 * i + c] - x[3 * i + c]) <= 1e-12);
  }
  CHECK(status[n] == InverseStatus::NoPreimage);
  CHECK(std::isnan(back[3 * n]));
  CHECK(std::abs(st.diameter() - 4.0 * std::sqrt(3.0)) < 1e-12);
  // And through a stack.
  ffd::kernel::DeformationStack stack;
  stack.push_back(st.clone());
  std::vector<double> ys(3 * n);
  stack.map(x.data(), ys.data(), n);
  for (std::size_t k = 0; k < 3 * n; ++k) REQUIRE(ys[k] == y[k]);
}
