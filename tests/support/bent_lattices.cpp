// The certificate family (see bent_lattices.hpp): control points placed on swept bars from closed forms.
#include "support/bent_lattices.hpp"

#include <cmath>
#include <functional>
#include <vector>

namespace ffd::test {
namespace {

using kernel::BernsteinLattice;
using kernel::Degree;
using kernel::Frame;
using kernel::Vec3;

constexpr double kPi = 3.14159265358979323846;

// A planar sweep along x-y: centreline point c(sigma) and heading phi(sigma), sigma in [0,1]; the control
// point (i, j, k) sits at c(i/l) + (j w - w/2) n(phi) + k h z, with n the heading's left normal.
BernsteinLattice sweep(int l, const BarShape& bar, const std::function<void(double, Vec3&, double&)>& centreline) {
  const Frame frame = Frame::axis_aligned(Vec3::Zero(), Vec3(bar.length, bar.width, bar.height));
  const Degree d{l, 1, 1};
  std::vector<Vec3> pts;
  for (int i = 0; i <= l; ++i) {
    Vec3 c;
    double phi = 0.0;
    centreline(double(i) / l, c, phi);
    const Vec3 n(-std::sin(phi), std::cos(phi), 0.0);
    for (int j = 0; j <= 1; ++j)
      for (int k = 0; k <= 1; ++k) pts.push_back(c + (j * bar.width - 0.5 * bar.width) * n + Vec3(0, 0, k * bar.height));
  }
  return BernsteinLattice(frame, d, std::move(pts));
}

}  // namespace

BernsteinLattice bent_bar(double degrees, int l, const BarShape& bar) {
  const double theta = degrees * kPi / 180.0;
  return sweep(l, bar, [&](double sigma, Vec3& c, double& phi) {
    phi = theta * sigma;
    if (theta == 0.0) {
      c = Vec3(bar.length * sigma, 0.5 * bar.width, 0.0);
      return;
    }
    const double R = bar.length / theta;
    c = Vec3(R * std::sin(phi), 0.5 * bar.width + R * (1.0 - std::cos(phi)), 0.0);
  });
}

BernsteinLattice twisted_bar(double degrees, int n, const BarShape& bar) {
  const double alpha = degrees * kPi / 180.0;
  const Frame frame = Frame::axis_aligned(Vec3(-0.5 * bar.width, -0.5 * bar.height, 0.0),
                                          Vec3(0.5 * bar.width, 0.5 * bar.height, bar.length));
  const Degree d{1, 1, n};
  std::vector<Vec3> pts;
  for (int i = 0; i <= 1; ++i)
    for (int j = 0; j <= 1; ++j)
      for (int k = 0; k <= n; ++k) {
        const double a = alpha * k / n;
        const double x = (i - 0.5) * bar.width, y = (j - 0.5) * bar.height;
        pts.emplace_back(std::cos(a) * x - std::sin(a) * y, std::sin(a) * x + std::cos(a) * y, bar.length * k / n);
      }
  return BernsteinLattice(frame, d, std::move(pts));
}

BernsteinLattice s_bent_bar(double degrees, int l, const BarShape& bar) {
  const double theta = degrees * kPi / 180.0;
  auto heading = [theta](double sigma) { return theta * 0.5 * (1.0 - std::cos(2.0 * kPi * sigma)); };
  return sweep(l, bar, [&](double sigma, Vec3& c, double& phi) {
    // The centreline keeps its length: c(sigma) = integral of (cos, sin)(heading) * length, midpoint rule.
    constexpr int kSteps = 4000;
    c = Vec3(0.0, 0.5 * bar.width, 0.0);
    const double h = sigma / kSteps;
    for (int q = 0; q < kSteps; ++q) {
      const double p = heading((q + 0.5) * h);
      c += bar.length * h * Vec3(std::cos(p), std::sin(p), 0.0);
    }
    phi = heading(sigma);
  });
}

}  // namespace ffd::test
