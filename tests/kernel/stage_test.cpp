// The generic defaults of the Stage interface (kernel/src/stage.cpp): a stage that implements only the required
// methods (an affine map x -> A x + b on a box, global) gets batch maps in double and float and a batch inverse
// that agree with its one-point methods, in place as well. And the generic Newton inverse (newton.hpp) on a stage
// that is not a lattice: a twist about an axis, smooth and not polynomial, with a known exact inverse.
#include "ffd/kernel/newton.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stage.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>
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

namespace {

// A twist about the z axis over the box [-1,1] x [-1,1] x [0,2]: F(x, y, z) = (R(k z) (x, y), z), a smooth map that
// is not polynomial, global (it moves the box's boundary), the identity outside the box. Its exact inverse is
// x = (R(-k y_z) (y_x, y_y), y_z), a preimage exactly when that point lies in the box. The stage's inverse is the
// generic Newton (ffd/kernel/newton.hpp) from the inverse of the rotation by the mean angle, as stage.hpp says a
// new stage type without a closed form gets one.
class TwistStage final : public Stage {
 public:
  explicit TwistStage(double rate) : rate_(rate), box_(Frame::axis_aligned(Vec3(-1, -1, 0), Vec3(1, 1, 2))) {}
  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "twist_test"; }
  const std::string& name() const override { return name_; }
  // The formula everywhere (the exact inverse of `exact_preimage`); the stage's map is the identity outside the box.
  Vec3 formula(const Vec3& x) const {
    const double a = rate_ * x.z(), c = std::cos(a), s = std::sin(a);
    return Vec3(c * x.x() - s * x.y(), s * x.x() + c * x.y(), x.z());
  }
  Vec3 exact_preimage(const Vec3& y) const {
    const double a = -rate_ * y.z(), c = std::cos(a), s = std::sin(a);
    return Vec3(c * y.x() - s * y.y(), s * y.x() + c * y.y(), y.z());
  }
  bool in_box(const Vec3& x) const { return ffd::kernel::in_unit_cube(box_.to_local(x)); }
  Vec3 map(const Vec3& x) const override { return in_box(x) ? formula(x) : x; }
  Mat3 jacobian(const Vec3& x) const override {
    if (!in_box(x)) return Mat3::Identity();
    const double a = rate_ * x.z(), c = std::cos(a), s = std::sin(a);
    Mat3 J;
    J << c, -s, rate_ * (-s * x.x() - c * x.y()),  //
        s, c, rate_ * (c * x.x() - s * x.y()),     //
        0, 0, 1;
    return J;
  }
  InverseResult inverse(const Vec3& y, const InverseOptions& options) const override {
    const double a = -rate_ * 1.0, c = std::cos(a), s = std::sin(a);  // the rotation by the mean angle, undone
    const Vec3 start(c * y.x() - s * y.y(), s * y.x() + c * y.y(), y.z());
    return ffd::kernel::newton_inverse(*this, y, start, options);
  }
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& o) const override {
    const InverseResult r = inverse(y, o);
    return r.ok() ? std::vector<Vec3>{r.point} : std::vector<Vec3>{};
  }
  ValidityReport certify(const CertifyOptions&) const override {
    ValidityReport r;
    r.verdict = ffd::kernel::Verdict::Valid;  // det J = 1, and a twist is a bijection of each slice
    return r;
  }
  bool is_global() const override { return true; }
  Frame region() const override { return box_; }
  double lipschitz_bound() const override { return 1.0 + 2.0 * std::sqrt(2.0) * std::abs(rate_); }
  std::unique_ptr<Stage> clone() const override { return std::make_unique<TwistStage>(*this); }

 private:
  double rate_;
  Frame box_;
  std::string name_;
};

}  // namespace

TEST_CASE("generic Newton: a twist round-trips to the residual contract and has no preimage outside its image",
          "[kernel][stage][inverse]") {
  for (const double rate : {0.3, 0.8}) {  // 0.6 and 1.6 radians over the box
    const TwistStage st(rate);
    const double diam = st.diameter();
    const Frame box = st.region();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> inside(1e-6, 1.0 - 1e-6), around(-0.4, 1.4);
    const std::size_t n = 20000;
    std::vector<double> y(3 * n), back(3 * n);
    std::vector<Vec3> x(n);
    std::vector<InverseStatus> status(n);
    long bad = 0;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = box.to_world(Vec3(inside(rng), inside(rng), inside(rng)));
      const Vec3 yi = st.map(x[i]);
      for (int c = 0; c < 3; ++c) y[3 * i + c] = yi[c];
      const InverseResult r = st.inverse(yi, {});
      // The contract (docs/design.md §3), and the point: |J^-1| <= 1 + sqrt(2) rate on the box, so the error is at
      // most a few residuals.
      const bool ok = r.status == InverseStatus::Converged && (st.map(r.point) - yi).norm() <= 1e-12 * diam &&
                      std::abs(r.residual - (st.map(r.point) - yi).norm()) <= 1e-15 * diam &&
                      (r.point - x[i]).norm() <= 1e-10 * diam;
      if (!ok && bad++ == 0) {
        INFO("rate " << rate << " x " << x[i].transpose() << " status " << int(r.status) << " point "
                     << r.point.transpose() << " residual/diam " << r.residual / diam);
        CHECK(ok);
      }
    }
    CHECK(bad == 0);
    // The batch default (the one-point inverse over TBB chunks) agrees.
    st.inverse(y.data(), back.data(), status.data(), n);
    long batch_bad = 0;
    for (std::size_t i = 0; i < n; ++i)
      batch_bad += !(status[i] == InverseStatus::Converged &&
                     (Vec3(back[3 * i], back[3 * i + 1], back[3 * i + 2]) - x[i]).norm() <= 1e-10 * diam);
    CHECK(batch_bad == 0);

    // Outside the deformed region: the exact preimage (of the formula, a bijection of space) is outside the box.
    int outside = 0, with_preimage = 0;
    for (int i = 0; i < 4000; ++i) {
      const Vec3 stu(around(rng), around(rng), around(rng));
      if (((stu.array() > -1e-3) && (stu.array() < 1e-3)).any() ||
          ((stu.array() > 1.0 - 1e-3) && (stu.array() < 1.0 + 1e-3)).any())
        continue;  // the thin shell where rounding decides
      const Vec3 yq = st.formula(box.to_world(stu));
      const InverseResult r = st.inverse(yq, {});
      INFO("rate " << rate << " y " << yq.transpose() << " exact preimage stu " << stu.transpose());
      if (ffd::kernel::in_unit_cube(stu)) {
        ++with_preimage;
        REQUIRE(r.status == InverseStatus::Converged);
        REQUIRE((r.point - st.exact_preimage(yq)).norm() <= 1e-10 * diam);
      } else {
        ++outside;
        REQUIRE(r.status == InverseStatus::NoPreimage);
        REQUIRE(std::isnan(r.point[0]));
      }
    }
    CHECK(outside > 500);
    CHECK(with_preimage > 500);
    // Not finite: Failed, NaN.
    const InverseResult nan = st.inverse(Vec3(std::nan(""), 0.0, 1.0), {});
    CHECK(nan.status == InverseStatus::Failed);
    CHECK(std::isnan(nan.point[0]));
  }
}

TEST_CASE("stage defaults: the batch inverse reports progress on the calling thread, monotone, to 1, false cancels",
          "[kernel][stage][progress]") {
  const TwistStage st(0.5);
  const Frame box = st.region();
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> inside(0.01, 0.99);
  const std::size_t n = 50000;
  std::vector<double> y(3 * n), plain(3 * n), out(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 yi = st.map(box.to_world(Vec3(inside(rng), inside(rng), inside(rng))));
    for (int c = 0; c < 3; ++c) y[3 * i + c] = yi[c];
  }
  st.inverse(y.data(), plain.data(), nullptr, n);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<double> seen;
  bool elsewhere = false;
  InverseOptions options;
  options.progress = [&](double f) {
    elsewhere = elsewhere || std::this_thread::get_id() != caller;
    seen.push_back(f);
    return true;
  };
  st.inverse(y.data(), out.data(), nullptr, n, options);
  CHECK(out == plain);
  CHECK_FALSE(elsewhere);
  REQUIRE(seen.size() >= 2);
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  CHECK(seen.back() == 1.0);
  int calls = 0;
  InverseOptions cancel;
  cancel.progress = [&](double) {
    ++calls;
    return false;
  };
  CHECK_THROWS_AS(st.inverse(y.data(), out.data(), nullptr, n, cancel), ffd::kernel::Cancelled);
  CHECK(calls == 1);
}
