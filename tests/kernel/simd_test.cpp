// Tests of the evaluation core (kernel bernstein/eval.hpp) on every SIMD target this processor supports, each
// against the naive reference FFD (tests/support/reference_ffd): the forward map in double and float for points
// inside, outside and on the box faces, the binding, F and its derivatives at local points against the reference
// derivative and central differences, and the Newton lanes of the inverse with the batch inverse's round trip.
// Also: the target list, forcing and refusing targets.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"
#include "support/simd_targets.hpp"

#include "ffd/kernel/bernstein/eval.hpp"
#include "ffd/kernel/bernstein/simd.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace {

namespace bz = ffd::kernel::bernstein;
using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::Degree;
using ffd::kernel::Frame;
using ffd::kernel::InverseStatus;
using ffd::kernel::Vec3;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// Forward map rounding relative to the coordinate scale (lattice_test.cpp gives the reasoning: frames of condition
// up to ~30, |J| up to ~3, ~450 eps of margin for the double path).
constexpr double kMapRel = 1e-13;
// The float path rounds inputs, local coordinates and bases to float: measured ~4 eps_f of the scale; 40 eps_f.
constexpr double kFloatRel = 5e-6;
// Float points closer than this (stu) to a face may fall on either side of it in float arithmetic.
constexpr double kFloatFaceGap = 1e-4;
// Derivatives: differences of control points times the degree, relative to degree * scale (measured ~3e-16).
constexpr double kDerivRel = 2e-14;
// Central differences with a step of 1e-5 (stu): truncation and rounding both below 1e-8 of degree * scale for
// degrees <= 6 and displacements up to a cell.
constexpr double kFdStep = 1e-5;
constexpr double kFdRel = 1e-6;
// Inverse contract |F(x) - y| <= 1e-12 diameter; |x_hat - x| <= 1e-9 diameter on these well-conditioned lattices
// (inverse_test.cpp gives the reasoning), plus the reference's own rounding.
constexpr double kResidualRel = 1e-12;
constexpr double kReferenceRel = 1e-14;
constexpr double kPointRel = 1e-9;
// On lattices 5% of a cell from the identity, Newton from the affine start converges in the lanes for all but
// a handful of points; fewer than this fraction may be left to the scalar fallback.
constexpr double kMaxFallbackFraction = 1e-3;

double coordinate_scale(const BernsteinLattice& lat) {
  double s = lat.frame().origin().norm();
  for (const Vec3& p : lat.control_points()) s = std::max(s, p.norm());
  return s + lat.diameter();
}

// Global (kind 0) or local with one rest layer (kind 1) lattice of random degree up to `max_degree`.
BernsteinLattice lattice_of_kind(Rng& rng, int kind, int max_degree, double fraction) {
  const Frame frame = ffd::test::random_frame(rng);
  const Degree d = ffd::test::random_degree(rng, kind == 0 ? 1 : 2, max_degree);
  if (kind == 0) return ffd::test::random_global_lattice(rng, frame, d, fraction);
  return ffd::test::displaced_lattice(rng, frame, d, fraction, ffd::test::uniform_layers(1));
}

// Points of three sorts: inside the box, outside it, and on a face (one stu coordinate exactly 0 or 1).
enum class Where { Inside, Outside, OnFace };

Vec3 point_of(Rng& rng, const Frame& frame, Where where) {
  if (where == Where::Outside) return ffd::test::random_point_outside_box(rng, frame);
  Vec3 stu(ffd::test::uniform(rng, 1e-3, 1 - 1e-3), ffd::test::uniform(rng, 1e-3, 1 - 1e-3),
           ffd::test::uniform(rng, 1e-3, 1 - 1e-3));
  if (where == Where::OnFace) stu[ffd::test::uniform_int(rng, 0, 2)] = double(ffd::test::uniform_int(rng, 0, 1));
  return frame.to_world(stu);
}

// The kernel's image y of x must be the reference's: on a face, where a global lattice jumps and rounding in the
// local coordinates decides the side, either one-sided value is right.
bool matches(const ReferenceLattice& ref, const Vec3& x, const Vec3& y, Where where, double tol) {
  if ((y - ref.map(x)).norm() <= tol) return true;
  if (where != Where::OnFace) return false;
  return (y - ref.map_local(ref.local(x))).norm() <= tol || (y - x).norm() <= tol;
}

}  // namespace

TEST_CASE("simd: the supported targets include this processor's and can be forced and refused", "[kernel][simd]") {
  const auto targets = bz::supported_simd_targets();
  REQUIRE(!targets.empty());
  auto has = [&](const std::string& t) { return std::find(targets.begin(), targets.end(), t) != targets.end(); };
  // The portable baseline is always there and always last (the list is best first).
  REQUIRE(has("scalar"));
  REQUIRE(targets.back() == "scalar");
#if defined(__x86_64__)
  __builtin_cpu_init();
  const bool sse4 = __builtin_cpu_supports("sse4.1") && __builtin_cpu_supports("sse4.2");
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
#ifdef FFD_SIMD_FEWER_TARGETS
  // Sanitizer builds compile AVX2 and the baseline only (CMakeLists.txt): each listed target must still run here.
  (void)sse4;
  (void)avx512;
  CHECK(!has("sse4"));
  CHECK(has("avx2") == avx2);
  CHECK(!has("avx512"));
#else
  CHECK(has("sse4") == sse4);
  CHECK(has("avx2") == avx2);
  CHECK(has("avx512") == avx512);
#endif
#endif
  // With FFD_SIMD unset (as under ctest) the best target is in use.
  if (bz::simd_environment_note().empty() && std::getenv("FFD_SIMD") == nullptr) CHECK(bz::simd_target() == targets.front());
  REQUIRE_FALSE(bz::set_simd_target("avx1024"));
  REQUIRE_FALSE(bz::set_simd_target(""));
  for (const std::string& t : targets) {
    REQUIRE(bz::set_simd_target(t));
    REQUIRE(bz::simd_target() == t);
  }
  bz::reset_simd_target();
  CHECK(bz::simd_target() == targets.front());
}

TEST_CASE("simd: every target's forward map matches the reference inside, outside and on the faces",
          "[kernel][simd]") {
  ffd::test::for_each_simd_target([](const std::string& target) {
    Rng rng(1101);
    for (int trial = 0; trial < 24; ++trial) {
      const int kind = trial % 2;
      // Degrees 1..3 take the kernels specialised at compile time; higher ones the general loops.
      const BernsteinLattice lat = lattice_of_kind(rng, kind, trial < 12 ? 3 : 7, ffd::test::uniform(rng, 0.05, 0.5));
      const ReferenceLattice ref(lat);
      const double scale = coordinate_scale(lat);
      // Sizes that exercise vector tails and the parallel split.
      const std::size_t n = std::vector<std::size_t>{1, 3, 17, 100, 4099, 20011}[trial % 6];
      std::vector<Vec3> pts(n);
      std::vector<Where> where(n);
      std::vector<double> in(3 * n), out(3 * n);
      std::vector<float> in_f(3 * n), out_f(3 * n);
      for (std::size_t q = 0; q < n; ++q) {
        where[q] = static_cast<Where>(q % 3);
        pts[q] = point_of(rng, lat.frame(), where[q]);
        for (int c = 0; c < 3; ++c) {
          in[3 * q + c] = pts[q][c];
          in_f[3 * q + c] = static_cast<float>(pts[q][c]);
        }
      }
      lat.map(in.data(), out.data(), n);
      lat.map(in_f.data(), out_f.data(), n);
      long bad = 0, bad_f = 0, checked_f = 0;
      std::size_t first_bad = n;
      for (std::size_t q = 0; q < n; ++q) {
        const Vec3 y(out[3 * q], out[3 * q + 1], out[3 * q + 2]);
        if (!matches(ref, pts[q], y, where[q], kMapRel * scale)) {
          ++bad;
          first_bad = std::min(first_bad, q);
        }
        const Vec3 xf(in_f[3 * q], in_f[3 * q + 1], in_f[3 * q + 2]);
        const Vec3 stu = ref.local(xf);
        const bool near_face = (stu.array().abs() < kFloatFaceGap).any() || ((stu.array() - 1.0).abs() < kFloatFaceGap).any();
        const Vec3 yf(out_f[3 * q], out_f[3 * q + 1], out_f[3 * q + 2]);
        // A float point near a face counts on either side of it; everywhere else it must match.
        if (!matches(ref, xf, yf, near_face ? Where::OnFace : Where::Inside, kFloatRel * scale)) ++bad_f;
        ++checked_f;
      }
      INFO(target << " trial " << trial << " kind " << kind << " degree " << lat.degree()[0] << ","
                  << lat.degree()[1] << "," << lat.degree()[2] << " n " << n << " first bad point " << first_bad);
      REQUIRE(bad == 0);
      REQUIRE(bad_f == 0);
      REQUIRE(checked_f == static_cast<long>(n));
    }
  });
}

TEST_CASE("simd: every target's binding re-applies edits like the reference", "[kernel][simd]") {
  ffd::test::for_each_simd_target([](const std::string& target) {
    Rng rng(1102);
    for (int trial = 0; trial < 8; ++trial) {
      BernsteinLattice lat = lattice_of_kind(rng, trial % 2, trial < 4 ? 3 : 6, 0.2);
      const double scale = coordinate_scale(lat);
      const std::size_t n = std::vector<std::size_t>{5, 16, 33, 3001}[trial % 4];
      std::vector<Vec3> pts(n);
      std::vector<Where> where(n);
      std::vector<double> in(3 * n), out(3 * n);
      std::vector<float> in_f(3 * n), out_f(3 * n);
      for (std::size_t q = 0; q < n; ++q) {
        // Faces only on local lattices here: a binding decides the side once, at bind time, like the map.
        where[q] = static_cast<Where>(q % 3);
        pts[q] = point_of(rng, lat.frame(), where[q]);
        for (int c = 0; c < 3; ++c) {
          in[3 * q + c] = pts[q][c];
          in_f[3 * q + c] = static_cast<float>(pts[q][c]);
        }
      }
      const ffd::kernel::LatticeBinding<double> binding(lat, in.data(), n);
      const ffd::kernel::LatticeBinding<float> binding_f(lat, in_f.data(), n);
      for (int edit = 0; edit < 3; ++edit) {
        const Degree& d = lat.degree();
        const int i = ffd::test::uniform_int(rng, 0, d[0]), j = ffd::test::uniform_int(rng, 0, d[1]),
                  k = ffd::test::uniform_int(rng, 0, d[2]);
        lat.set_control_point(i, j, k, lat.control_point(i, j, k) + 0.05 * lat.diameter() * Vec3(1, -2, 0.5));
        const ReferenceLattice ref(lat);
        binding.apply(lat, out.data());
        binding_f.apply(lat, out_f.data());
        long bad = 0, bad_f = 0;
        for (std::size_t q = 0; q < n; ++q) {
          if (!matches(ref, pts[q], Vec3(out[3 * q], out[3 * q + 1], out[3 * q + 2]), where[q], kMapRel * scale)) ++bad;
          const Vec3 xf(in_f[3 * q], in_f[3 * q + 1], in_f[3 * q + 2]);
          const Vec3 stu = ref.local(xf);
          const bool near_face =
              (stu.array().abs() < kFloatFaceGap).any() || ((stu.array() - 1.0).abs() < kFloatFaceGap).any();
          if (!matches(ref, xf, Vec3(out_f[3 * q], out_f[3 * q + 1], out_f[3 * q + 2]),
                       near_face ? Where::OnFace : Where::Inside, kFloatRel * scale))
            ++bad_f;
        }
        INFO(target << " trial " << trial << " edit " << edit << " n " << n);
        REQUIRE(bad == 0);
        REQUIRE(bad_f == 0);
      }
    }
  });
}

TEST_CASE("simd: every target's local evaluation and derivatives match the reference and central differences",
          "[kernel][simd]") {
  ffd::test::for_each_simd_target([](const std::string& target) {
    Rng rng(1103);
    for (int trial = 0; trial < 12; ++trial) {
      const BernsteinLattice lat = lattice_of_kind(rng, trial % 2, trial < 6 ? 3 : 6, 0.4);
      const ReferenceLattice ref(lat);
      // A net without a frame (as mesh mass quadrature builds): the lattice's control points, any stu.
      const bz::LaneNet<double> net(lat.degree(), lat.control_points());
      const double scale = coordinate_scale(lat);
      const int dmax = std::max({lat.degree()[0], lat.degree()[1], lat.degree()[2]});
      const std::size_t n = std::vector<std::size_t>{1, 7, 64, 301}[trial % 4];
      std::vector<double> s(n), t(n), u(n), f(3 * n), d(9 * n);
      for (std::size_t q = 0; q < n; ++q) {
        // The polynomial extends beyond the cube: sample a little outside it too.
        s[q] = ffd::test::uniform(rng, -0.2, 1.2);
        t[q] = ffd::test::uniform(rng, -0.2, 1.2);
        u[q] = ffd::test::uniform(rng, -0.2, 1.2);
      }
      bz::evaluate_local(net.view(), s.data(), t.data(), u.data(), n, f.data(), d.data(), n);
      for (std::size_t q = 0; q < n; ++q) {
        const Vec3 stu(s[q], t[q], u[q]);
        INFO(target << " trial " << trial << " point " << q << " stu " << stu.transpose());
        // Outside the cube the bases grow like 1.4^degree; the tolerances follow.
        const double growth = std::pow(1.6, lat.degree()[0] + lat.degree()[1] + lat.degree()[2]);
        REQUIRE((Vec3(f[q], f[n + q], f[2 * n + q]) - ref.map_local(stu)).norm() <= kMapRel * scale * growth);
        const ffd::test::Mat3 D = ref.local_derivatives(stu);
        for (int c = 0; c < 3; ++c)
          for (int a = 0; a < 3; ++a) {
            REQUIRE(std::abs(d[(3 * c + a) * n + q] - D(c, a)) <= kDerivRel * dmax * scale * growth);
          }
        // Central differences of the core's own values.
        for (int a = 0; a < 3; ++a) {
          double sp[3] = {s[q], t[q], u[q]}, sm[3] = {s[q], t[q], u[q]};
          sp[a] += kFdStep;
          sm[a] -= kFdStep;
          double fp[3], fm[3];
          bz::evaluate_local(net.view(), &sp[0], &sp[1], &sp[2], 1, fp, nullptr, 1);
          bz::evaluate_local(net.view(), &sm[0], &sm[1], &sm[2], 1, fm, nullptr, 1);
          for (int c = 0; c < 3; ++c) {
            const double fd = (fp[c] - fm[c]) / (2 * kFdStep);
            REQUIRE(std::abs(fd - d[(3 * c + a) * n + q]) <= kFdRel * dmax * scale * growth);
          }
        }
      }
    }
  });
}

TEST_CASE("simd: every target's fused surface moments match the reference map and derivatives", "[kernel][simd]") {
  // The sums of each target, to compare the bits of the FMA targets below.
  std::map<std::string, std::vector<double>> sums;
  ffd::test::for_each_simd_target([&](const std::string& target) {
    Rng rng(1105);
    for (int trial = 0; trial < 8; ++trial) {
      const BernsteinLattice lat = lattice_of_kind(rng, trial % 2, trial < 4 ? 3 : 5, 0.4);
      const ReferenceLattice ref(lat);
      const bz::LaneNet<double> net(lat.degree(), lat.control_points());
      const double scale = coordinate_scale(lat);
      // Point counts below, at and past a lane multiple (the core's tail path takes the remainder).
      const std::size_t n = std::vector<std::size_t>{1, 9, 64, 333}[trial % 4];
      std::vector<double> s(n), t(n), u(n), w(n), ns(n), nt(n), nu(n);
      double expected[bz::kSurfaceMoments] = {}, bound[bz::kSurfaceMoments] = {};
      for (std::size_t q = 0; q < n; ++q) {
        s[q] = ffd::test::uniform(rng, 0.0, 1.0);
        t[q] = ffd::test::uniform(rng, 0.0, 1.0);
        u[q] = ffd::test::uniform(rng, 0.0, 1.0);
        w[q] = ffd::test::uniform(rng, 0.0, 0.1);
        ns[q] = ffd::test::uniform(rng, -1.0, 1.0);
        nt[q] = ffd::test::uniform(rng, -1.0, 1.0);
        nu[q] = ffd::test::uniform(rng, -1.0, 1.0);
        const Vec3 stu(s[q], t[q], u[q]);
        const Vec3 y = ref.map_local(stu);
        const ffd::test::Mat3 D = ref.local_derivatives(stu);
        // c = cof(D) N: the image of the scaled normal N (columns of D are dF/ds, dF/dt, dF/du).
        const Vec3 c = ns[q] * D.col(1).cross(D.col(2)) + nt[q] * D.col(2).cross(D.col(0)) +
                       nu[q] * D.col(0).cross(D.col(1));
        const double wq = w[q] * y.dot(c);
        const double terms[bz::kSurfaceMoments] = {wq,
                                                   wq * y.x(),
                                                   wq * y.y(),
                                                   wq * y.z(),
                                                   wq * y.x() * y.x(),
                                                   wq * y.y() * y.y(),
                                                   wq * y.z() * y.z(),
                                                   wq * y.x() * y.y(),
                                                   wq * y.x() * y.z(),
                                                   wq * y.y() * y.z(),
                                                   std::abs(wq)};
        // Rounding scale of each term: |w| |y| |c| times the coordinate scale to the moment's order.
        const double magnitude = w[q] * y.norm() * c.norm();
        const int order[bz::kSurfaceMoments] = {0, 1, 1, 1, 2, 2, 2, 2, 2, 2, 0};
        for (int k = 0; k < bz::kSurfaceMoments; ++k) {
          expected[k] += terms[k];
          bound[k] += magnitude * std::pow(scale, order[k]);
        }
      }
      double got[bz::kSurfaceMoments] = {};
      bz::surface_moments(net.view(), {s.data(), t.data(), u.data(), w.data(), ns.data(), nt.data(), nu.data()}, n,
                          got);
      for (int k = 0; k < bz::kSurfaceMoments; ++k) {
        INFO(target << " trial " << trial << " n " << n << " sum " << k);
        // Each term carries the rounding of y and D (kMapRel, kDerivRel of the scale) through a product of up to
        // five factors, and the sums are ordered differently: 1e-12 of the terms' rounding scales.
        REQUIRE(std::abs(got[k] - expected[k]) <= 1e-12 * bound[k]);
        sums[target].push_back(got[k]);
      }
    }
  });
  // AVX2 and AVX-512 run the same fused multiply-adds per point and the same 8 partial sums per moment (4-wide
  // vectors in pairs, 8-wide alone): a mass result has the same bits on either (the pinned mass tests rely on it).
  if (sums.count("avx2") && sums.count("avx512")) {
    const std::vector<double>& a = sums["avx2"];
    const std::vector<double>& b = sums["avx512"];
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      INFO("sum " << i);
      REQUIRE(a[i] == b[i]);
    }
  }
}

TEST_CASE("simd: every target's Newton lanes and batch inverse round-trip the reference map", "[kernel][simd]") {
  ffd::test::for_each_simd_target([](const std::string& target) {
    Rng rng(1104);
    for (int trial = 0; trial < 6; ++trial) {
      // Both contractions of the Newton lanes: a global lattice (every point moved: full) and a local one with
      // few interior points moved (the displacement form).
      const BernsteinLattice lat = lattice_of_kind(rng, trial % 2, trial < 4 ? 3 : 5, 0.05);
      const ReferenceLattice ref(lat);
      const BernsteinStage stage(lat);
      const double scale = coordinate_scale(lat), diam = lat.diameter();
      const std::size_t n = std::vector<std::size_t>{3, 1000, 10007}[trial % 3];
      std::vector<Vec3> xs(n);
      std::vector<double> y(3 * n), x_hat(3 * n), x_lane(3 * n);
      std::vector<InverseStatus> status(n);
      std::vector<bz::NewtonLane> flag(n);
      for (std::size_t q = 0; q < n; ++q) {
        xs[q] = lat.frame().to_world(Vec3(ffd::test::uniform(rng, 1e-6, 1 - 1e-6), ffd::test::uniform(rng, 1e-6, 1 - 1e-6),
                                          ffd::test::uniform(rng, 1e-6, 1 - 1e-6)));
        const Vec3 yq = ref.map(xs[q]);
        for (int c = 0; c < 3; ++c) y[3 * q + c] = yq[c];
      }
      stage.inverse(y.data(), x_hat.data(), status.data(), n);
      // The lanes alone, from the same start as the stage's batch path, so that the scalar fallback cannot hide
      // a wrong SIMD Newton.
      bz::NewtonSettings st;
      ffd::kernel::Mat3 A;
      Vec3 b;
      lat.affine_part(A, b);
      const ffd::kernel::Mat3 SA = lat.frame().inverse_axes() * A.inverse();
      const Vec3 SB = b + A * lat.frame().origin();
      for (int r = 0; r < 3; ++r) {
        st.start_b[r] = SB[r];
        for (int c = 0; c < 3; ++c) st.start_a[3 * r + c] = SA(r, c);
      }
      st.tolerance = 1e-12 * diam;
      st.box_slack = 1e-10;
      st.iterations = 10;
      st.local = trial % 2 == 1;
      bz::newton_world(lat.lane_net<double>().view(), st, y.data(), n, x_lane.data(), flag.data());
      long bad = 0, fallback = 0, lane_bad = 0;
      for (std::size_t q = 0; q < n; ++q) {
        const Vec3 yq(y[3 * q], y[3 * q + 1], y[3 * q + 2]);
        const Vec3 xq(x_hat[3 * q], x_hat[3 * q + 1], x_hat[3 * q + 2]);
        if (!(status[q] == InverseStatus::Converged && (ref.map(xq) - yq).norm() <= kResidualRel * diam + kReferenceRel * scale &&
              (xq - xs[q]).norm() <= kPointRel * diam))
          ++bad;
        if (flag[q] == bz::NewtonLane::Fallback) {
          ++fallback;
        } else if (flag[q] != bz::NewtonLane::Converged ||
                   !((Vec3(x_lane[3 * q], x_lane[3 * q + 1], x_lane[3 * q + 2]) - xs[q]).norm() <= kPointRel * diam)) {
          ++lane_bad;
        }
      }
      INFO(target << " trial " << trial << " n " << n << " fallback " << fallback);
      REQUIRE(bad == 0);
      REQUIRE(lane_bad == 0);
      REQUIRE(double(fallback) <= kMaxFallbackFraction * double(n) + 1.0);
    }
  });
}
