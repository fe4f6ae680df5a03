// Tests of the procedural stages (kernel/stages/{twist,taper,bend,stretch}, docs/stack-format.md "Procedural
// stages") and their shared axial frame and trim profile (kernel/include/ffd/kernel/axial.hpp). For every type, both
// profiles, random non-axis-aligned frames and parameters (negative angles and angles past 180° included): the
// Jacobian against central differences, det J against its closed form, the inverse round trip below, in and above
// the slab, continuity at the trim planes and rigid tails, the closed forms of the format page, certificates against
// dense sampling (the bend's certify_within on random boxes), and Lipschitz bounds against sampled secants.
//
// Setting FFD_PROCEDURAL_REPORT in the environment prints the largest errors measured.
#include "support/random_lattice.hpp"

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/bend/bend.hpp"
#include "ffd/kernel/stages/stretch/stretch.hpp"
#include "ffd/kernel/stages/taper/taper.hpp"
#include "ffd/kernel/stages/twist/twist.hpp"

#include <Eigen/SVD>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using ffd::kernel::AxialFrame;
using ffd::kernel::BendStage;
using ffd::kernel::Frame;
using ffd::kernel::InverseResult;
using ffd::kernel::InverseStatus;
using ffd::kernel::Mat3;
using ffd::kernel::ProfileKind;
using ffd::kernel::Stage;
using ffd::kernel::StretchStage;
using ffd::kernel::TaperDirections;
using ffd::kernel::TaperStage;
using ffd::kernel::TrimProfile;
using ffd::kernel::TwistStage;
using ffd::kernel::ValidityReport;
using ffd::kernel::Vec3;
using ffd::kernel::Verdict;
using ffd::test::Rng;
using ffd::test::uniform;

constexpr double kPi = 3.14159265358979323846;
// Central differences with step h = 1e-5 (b - a): truncation ~h² |F'''| and rounding ~eps |F| / h both stay
// below 1e-8 of |J| for the parameters drawn here; 1e-6 leaves room.
constexpr double kFdStep = 1e-5;
constexpr double kFdRel = 1e-6;
// det J of the world Jacobian against its closed form: a 3×3 determinant of entries of size |J| rounds to a few
// ulps of |J|³.
constexpr double kDetRel = 1e-12;
// The inverse's point against the original, relative to the coordinates' scale (b - a plus the distance from the
// frame's origin): the closed forms are exact to rounding and the Newton solves converge to it.
constexpr double kRoundTripRel = 1e-12;
// A preserve-volume stretch has det J = q² g' with q = 1/sqrt(g'): a few roundings.
constexpr double kVolumeDetTol = 1e-13;
// Rounding of a bound against sampled values (the bound is proven; the samples round).
constexpr double kSampleRounding = 1e-12;

bool report() { return std::getenv("FFD_PROCEDURAL_REPORT") != nullptr; }

Vec3 random_unit(Rng& rng) {
  for (;;) {
    const Vec3 v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    const double n = v.norm();
    if (n > 0.2 && n < 1.0) return v / n;
  }
}

/// A frame with an axis and toward in general position (lengths other than 1, toward not orthogonal).
AxialFrame random_axial_frame(Rng& rng) {
  const Vec3 origin(uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3));
  const Vec3 axis = random_unit(rng) * uniform(rng, 0.5, 3.0);
  for (;;) {
    const Vec3 toward = random_unit(rng) * uniform(rng, 0.2, 4.0);
    if (axis.normalized().cross(toward.normalized()).norm() > 0.3) return AxialFrame(origin, axis, toward);
  }
}

TrimProfile random_profile(Rng& rng, ProfileKind kind) {
  const double a = uniform(rng, -2.0, 1.0);
  return TrimProfile(a, a + uniform(rng, 0.5, 3.0), kind);
}

enum class Type { Twist, Taper, Bend, Stretch };
const char* name_of(Type t) {
  switch (t) {
    case Type::Twist: return "twist";
    case Type::Taper: return "taper";
    case Type::Bend: return "bend";
    case Type::Stretch: return "stretch";
  }
  return "";
}

/// A random stage of a type with its frame, profile and the closed form of det J.
struct Case {
  std::unique_ptr<Stage> stage;
  AxialFrame frame;
  TrimProfile profile;
  std::function<double(const Vec3&)> det;
  std::string label;
};

double random_angle(Rng& rng) {
  // Small, moderate, past 180° and negative.
  switch (ffd::test::uniform_int(rng, 0, 3)) {
    case 0: return uniform(rng, -30.0, 30.0);
    case 1: return uniform(rng, -170.0, 170.0);
    case 2: return uniform(rng, 180.0, 400.0);
    default: return -uniform(rng, 180.0, 400.0);
  }
}

Case random_case(Rng& rng, Type type, ProfileKind kind) {
  const AxialFrame f = random_axial_frame(rng);
  const TrimProfile p = random_profile(rng, kind);
  std::ostringstream label;
  label.precision(17);
  label << name_of(type) << " " << ffd::kernel::to_string(kind) << " origin " << f.origin().transpose() << " axis "
        << f.given_axis().transpose() << " toward " << f.given_toward().transpose() << " range [" << p.a() << ", "
        << p.b() << "]";
  switch (type) {
    case Type::Twist: {
      const double angle = random_angle(rng);
      label << " angle " << angle;
      return Case{std::make_unique<TwistStage>(f, p, angle), f, p, [](const Vec3&) { return 1.0; }, label.str()};
    }
    case Type::Taper: {
      const double scale = std::exp(uniform(rng, -1.5, 1.5));
      const TaperDirections dirs = rng() % 2 ? TaperDirections::Both : TaperDirections::Toward;
      auto st = std::make_unique<TaperStage>(f, p, scale, dirs);
      const TaperStage* raw = st.get();
      label << " scale " << scale << " " << ffd::kernel::to_string(dirs);
      return Case{std::move(st), f, p,
                  [raw](const Vec3& x) {
                    const double s = raw->scale_at(raw->frame().axial(x));
                    return raw->directions() == TaperDirections::Both ? s * s : s;
                  },
                  label.str()};
    }
    case Type::Bend: {
      const double angle = random_angle(rng);
      auto st = std::make_unique<BendStage>(f, p, angle);
      const BendStage* raw = st.get();
      label << " angle " << angle;
      return Case{std::move(st), f, p,
                  [raw](const Vec3& x) {
                    const Vec3 l = raw->frame().to_local(x);
                    return 1.0 - raw->curvature(l.z()) * l.x();
                  },
                  label.str()};
    }
    case Type::Stretch: {
      // Factors keeping g' > 0 for either profile (the folding ones are tested on their own).
      const double factor = std::exp(uniform(rng, std::log(0.4), std::log(3.0)));
      const bool pv = rng() % 2 == 0;
      auto st = std::make_unique<StretchStage>(f, p, factor, pv);
      const StretchStage* raw = st.get();
      label << " factor " << factor << (pv ? " preserve_volume" : "");
      return Case{std::move(st), f, p,
                  [raw](const Vec3& x) {
                    return raw->preserve_volume() ? 1.0 : raw->axial_derivative(raw->frame().axial(x));
                  },
                  label.str()};
    }
  }
  throw std::logic_error("unreachable");
}

/// A world point with local (d, e, z) in [-span, span]² × [a - L, b + L], L = b - a.
Vec3 random_point(Rng& rng, const Case& c, double span) {
  const double L = c.profile.length();
  return c.frame.to_world(Vec3(uniform(rng, -span, span), uniform(rng, -span, span),
                               uniform(rng, c.profile.a() - L, c.profile.b() + L)));
}

/// Distance to the nearest kink plane.
double kink_distance(const Stage& s, const Vec3& x) {
  double m = std::numeric_limits<double>::infinity();
  for (const auto& p : s.kink_planes()) m = std::min(m, std::abs(p.normal.dot(x) - p.offset));
  return m;
}

Mat3 central_differences(const Stage& s, const Vec3& x, double h) {
  Mat3 J;
  for (int c = 0; c < 3; ++c) {
    Vec3 e = Vec3::Zero();
    e[c] = h;
    J.col(c) = (s.map(x + e) - s.map(x - e)) / (2.0 * h);
  }
  return J;
}

const std::vector<Type> kTypes{Type::Twist, Type::Taper, Type::Bend, Type::Stretch};
const std::vector<ProfileKind> kKinds{ProfileKind::Linear, ProfileKind::Smooth};

}  // namespace

TEST_CASE("procedural: the axial frame is right-handed and refuses a zero axis or toward parallel to it",
          "[kernel][procedural]") {
  Rng rng(1);
  for (int i = 0; i < 50; ++i) {
    const AxialFrame f = random_axial_frame(rng);
    const Mat3 R = f.rotation();
    CHECK((R.transpose() * R - Mat3::Identity()).norm() < 1e-15 * 8);
    CHECK(R.determinant() == Approx(1.0).margin(1e-15));
    CHECK(f.axis().dot(f.given_axis().normalized()) == Approx(1.0));
    // toward' is toward made orthogonal to the axis: in the plane of axis and toward, on toward's side.
    CHECK(f.toward().dot(f.given_toward()) > 0.0);
    CHECK(std::abs(f.toward().cross(f.axis()).dot(f.given_toward())) < 1e-14 * f.given_toward().norm());
    const Vec3 x(uniform(rng, -5, 5), uniform(rng, -5, 5), uniform(rng, -5, 5));
    CHECK((f.to_world(f.to_local(x)) - x).norm() < 1e-14 * 10);
    CHECK(f.to_local(x).z() == f.axial(x));
  }
  CHECK_THROWS_AS(AxialFrame(Vec3::Zero(), Vec3::Zero(), Vec3::UnitX()), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(AxialFrame(Vec3::Zero(), Vec3::UnitZ(), Vec3::Zero()), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(AxialFrame(Vec3::Zero(), Vec3(0, 0, 2), Vec3(0, 0, -5)), std::invalid_argument);
  CHECK_THROWS_AS(AxialFrame(Vec3::Zero(), Vec3(0, 0, 1), Vec3(1e-10, 0, 1)), std::invalid_argument);
  CHECK_NOTHROW(AxialFrame(Vec3::Zero(), Vec3(0, 0, 1), Vec3(1e-8, 0, 1)));  // |sin| 1e-8 is above the threshold
  CHECK_THROWS_AS(AxialFrame(Vec3(std::nan(""), 0, 0), Vec3::UnitZ(), Vec3::UnitX()), std::invalid_argument);
  try {
    AxialFrame(Vec3::Zero(), Vec3(0, 0, 1), Vec3(0, 0, 3));
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("parallel to the axis"));
  }
}

TEST_CASE("procedural: the trim profile is 0 below a, 1 above b, linear or C1 smoothstep between",
          "[kernel][procedural]") {
  const TrimProfile lin(1.0, 3.0, ProfileKind::Linear), smooth(1.0, 3.0, ProfileKind::Smooth);
  CHECK(lin.value(0.5) == 0.0);
  CHECK(lin.value(3.5) == 1.0);
  CHECK(lin.value(2.0) == 0.5);
  CHECK(lin.derivative(2.0) == 0.5);
  CHECK(lin.derivative(0.5) == 0.0);
  CHECK(smooth.value(2.0) == 0.5);
  CHECK(smooth.value(1.5) == Approx(3 * 0.0625 - 2 * 0.015625));
  CHECK(smooth.derivative(2.0) == Approx(0.75));  // 1.5 / (b - a)
  CHECK(smooth.max_derivative() == Approx(0.75));
  CHECK(smooth.max_derivative(1.0, 1.5) == Approx(6 * 0.25 * 0.75 / 2));
  CHECK(smooth.max_derivative(5.0, 6.0) == 0.0);
  // C1 at the planes: p' -> 0 from inside.
  CHECK(smooth.derivative(1.0 + 1e-9) < 1e-8);
  CHECK(smooth.derivative(3.0 - 1e-9) < 1e-8);
  CHECK_THROWS_AS(TrimProfile(2.0, 2.0, ProfileKind::Linear), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(TrimProfile(3.0, 2.0, ProfileKind::Smooth), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(TrimProfile(0.0, std::numeric_limits<double>::infinity(), ProfileKind::Linear),
                  ffd::kernel::InvalidArgument);
  CHECK(ffd::kernel::upper_triangular_norm(1.0, 0.0, 1.0) == Approx(1.0));
  CHECK(ffd::kernel::upper_triangular_norm(2.0, 0.0, 1.0) == Approx(2.0));
  Mat3 m;
  m << 1.3, 0.7, 0, 0, 0.4, 0, 0, 0, 0;
  Eigen::JacobiSVD<Mat3> svd(m);
  CHECK(ffd::kernel::upper_triangular_norm(1.3, 0.7, 0.4) == Approx(svd.singularValues()[0]).epsilon(1e-14));
}

TEST_CASE("procedural: the Jacobian matches central differences and det J its closed form", "[kernel][procedural]") {
  Rng rng(2);
  double worst_fd = 0.0, worst_det = 0.0;
  for (const Type type : kTypes)
    for (const ProfileKind kind : kKinds)
      for (int s = 0; s < 12; ++s) {
        const Case c = random_case(rng, type, kind);
        INFO(c.label);
        const double L = c.profile.length(), h = kFdStep * L;
        int checked = 0;
        for (int i = 0; i < 150; ++i) {
          const Vec3 x = random_point(rng, c, 2.0 * L);
          if (kink_distance(*c.stage, x) < 10.0 * h) continue;
          ++checked;
          const Mat3 J = c.stage->jacobian(x);
          const Mat3 fd = central_differences(*c.stage, x, h);
          const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
          const double fd_err = (J - fd).cwiseAbs().maxCoeff() / scale;
          worst_fd = std::max(worst_fd, fd_err);
          INFO("x " << x.transpose() << "\nJ\n" << J << "\nfd\n" << fd);
          REQUIRE(fd_err <= kFdRel);
          const double det_err = std::abs(J.determinant() - c.det(x)) / std::max(1.0, std::pow(J.norm(), 3));
          worst_det = std::max(worst_det, det_err);
          REQUIRE(det_err <= kDetRel);
          // map_and_jacobian agrees with the two calls.
          Vec3 y;
          Mat3 J2;
          c.stage->map_and_jacobian(x, y, J2);
          REQUIRE(y == c.stage->map(x));
          REQUIRE(J2 == J);
        }
        CHECK(checked > 100);
      }
  if (report()) std::cout << "procedural: max FD Jacobian error " << worst_fd << ", max det J error " << worst_det << "\n";
}

TEST_CASE("procedural: the inverse round-trips points below, inside and above the slab", "[kernel][procedural]") {
  Rng rng(3);
  double worst = 0.0;
  long other_preimage = 0, total = 0;
  for (const Type type : kTypes)
    for (const ProfileKind kind : kKinds)
      for (int s = 0; s < 12; ++s) {
        const Case c = random_case(rng, type, kind);
        INFO(c.label);
        const double L = c.profile.length(), a = c.profile.a(), b = c.profile.b();
        const auto* bend = dynamic_cast<const BendStage*>(c.stage.get());
        int below = 0, inside = 0, above = 0;
        for (int i = 0; i < 300; ++i) {
          Vec3 l(uniform(rng, -2 * L, 2 * L), uniform(rng, -2 * L, 2 * L), uniform(rng, a - L, b + L));
          if (bend) {
            // The bend is injective within the reach of its axis: σd < R_min (drawn up to 0.9 R_min).
            const double sigma = bend->angle_radians() > 0 ? 1.0 : -1.0;
            l.x() = sigma * uniform(rng, -2 * L, 0.9 * std::min(2 * L, bend->min_radius()));
          }
          (l.z() < a ? below : l.z() > b ? above : inside)++;
          const Vec3 x = c.frame.to_world(l);
          const Vec3 y = c.stage->map(x);
          const InverseResult r = c.stage->inverse(y);
          INFO("x " << x.transpose() << " local " << l.transpose() << " status " << int(r.status));
          REQUIRE(ffd::kernel::converged(r.status));
          REQUIRE(r.status == (l.z() <= a && !bend ? InverseStatus::Identity : r.status));
          const double scale = L + (x - c.frame.origin()).norm();
          REQUIRE(r.residual == Approx((c.stage->map(r.point) - y).norm()).margin(1e-15 * scale));
          REQUIRE(r.residual <= 1e-12 * c.stage->diameter() + 1e-14 * scale);
          total += bend ? 1 : 0;
          const double err = (r.point - x).norm() / scale;
          if (bend && std::abs(bend->angle_radians()) >= kPi && err > kRoundTripRel) {
            // Past 180° the tails may overlap: another preimage closer to the bent axis is the inverse's answer.
            const Vec3 lp = c.frame.to_local(r.point);
            REQUIRE(std::abs(lp.x()) <= std::abs(l.x()) + 1e-12 * scale);
            const auto all = c.stage->all_preimages(y);
            REQUIRE(std::any_of(all.begin(), all.end(), [&](const Vec3& p) { return (p - x).norm() <= kRoundTripRel * scale; }));
            ++other_preimage;
            continue;
          }
          worst = std::max(worst, err);
          REQUIRE(err <= kRoundTripRel);
        }
        CHECK(below > 20);
        CHECK(inside > 20);
        CHECK(above > 20);
        // Not finite: Failed, NaN.
        const InverseResult nan = c.stage->inverse(Vec3(std::nan(""), 0, 0));
        CHECK(nan.status == InverseStatus::Failed);
        CHECK(std::isnan(nan.point.x()));
      }
  if (report())
    std::cout << "procedural: max inverse round-trip error " << worst << " (relative to b - a + |x - origin|); "
              << other_preimage << " of " << total << " bend points had a closer preimage in an overlapping tail\n";
}

TEST_CASE("procedural: the batch inverse and the stack agree with the one-point inverse", "[kernel][procedural]") {
  Rng rng(4);
  ffd::kernel::DeformationStack stack;
  Case twist = random_case(rng, Type::Twist, ProfileKind::Smooth);
  Case taper = random_case(rng, Type::Taper, ProfileKind::Linear);
  stack.push_back(twist.stage->clone());
  stack.push_back(taper.stage->clone());
  std::vector<double> x(3 * 2000), y(3 * 2000), back(3 * 2000);
  for (std::size_t i = 0; i < 2000; ++i) {
    const Vec3 p = random_point(rng, twist, 2.0);
    for (int k = 0; k < 3; ++k) x[3 * i + k] = p[k];
  }
  stack.map(x.data(), y.data(), 2000);
  std::vector<InverseStatus> status(2000);
  stack.inverse(y.data(), back.data(), status.data(), 2000);
  for (std::size_t i = 0; i < 2000; ++i) {
    REQUIRE(ffd::kernel::converged(status[i]));
    for (int k = 0; k < 3; ++k) REQUIRE(back[3 * i + k] == Approx(x[3 * i + k]).margin(1e-11));
  }
}

TEST_CASE("procedural: continuous across the trim planes, the identity below, rigid tails", "[kernel][procedural]") {
  Rng rng(5);
  for (const Type type : kTypes)
    for (const ProfileKind kind : kKinds)
      for (int s = 0; s < 10; ++s) {
        const Case c = random_case(rng, type, kind);
        INFO(c.label);
        const double L = c.profile.length(), eps = 1e-9 * L;
        const bool tears = c.stage->is_global();  // the linear preserve-volume stretch
        for (int i = 0; i < 100; ++i) {
          const double d = uniform(rng, -2 * L, 2 * L), e = uniform(rng, -2 * L, 2 * L);
          for (const double plane : {c.profile.a(), c.profile.b()}) {
            const Vec3 lo = c.frame.to_world(Vec3(d, e, plane - eps)), hi = c.frame.to_world(Vec3(d, e, plane + eps));
            const double jump = (c.stage->map(hi) - c.stage->map(lo)).norm();
            const double lip = c.stage->lipschitz_bound_within(Frame::axis_aligned(lo.cwiseMin(hi) - Vec3::Constant(eps),
                                                                                   lo.cwiseMax(hi) + Vec3::Constant(eps)));
            if (tears) {
              CHECK(jump > 1e-6 * std::abs(d));
            } else {
              // |F(hi) - F(lo)| <= L |hi - lo|, plus the rounding of two maps at this distance from the origin.
              REQUIRE(jump <= lip * 2 * eps * 1.001 + 1e-14 * (L + hi.norm()));
            }
          }
          // Below a: the identity, bit for bit.
          const Vec3 below = c.frame.to_world(Vec3(d, e, uniform(rng, c.profile.a() - 2 * L, c.profile.a() - eps)));
          REQUIRE(c.stage->map(below) == below);
          // Above b: a rigid motion for twist, bend and stretch (distances kept).
          if (type != Type::Taper && !tears) {
            const Vec3 p = c.frame.to_world(Vec3(d, e, uniform(rng, c.profile.b(), c.profile.b() + 3 * L)));
            const Vec3 q = c.frame.to_world(
                Vec3(uniform(rng, -2 * L, 2 * L), uniform(rng, -2 * L, 2 * L), uniform(rng, c.profile.b(), c.profile.b() + 3 * L)));
            REQUIRE((c.stage->map(p) - c.stage->map(q)).norm() == Approx((p - q).norm()).epsilon(1e-12));
          }
        }
      }
}

TEST_CASE("procedural: twist keeps the distance to the axis and the axial coordinate", "[kernel][procedural][twist]") {
  Rng rng(6);
  for (const ProfileKind kind : kKinds)
    for (int s = 0; s < 10; ++s) {
      const Case c = random_case(rng, Type::Twist, kind);
      const auto& t = dynamic_cast<const TwistStage&>(*c.stage);
      INFO(c.label);
      for (int i = 0; i < 200; ++i) {
        const Vec3 x = random_point(rng, c, 3.0);
        const Vec3 y = c.stage->map(x), lx = c.frame.to_local(x), ly = c.frame.to_local(y);
        REQUIRE(ly.z() == Approx(lx.z()).margin(1e-14 * 20));
        REQUIRE(std::hypot(ly.x(), ly.y()) == Approx(std::hypot(lx.x(), lx.y())).margin(1e-14 * 20));
        // The angle turned is θ p(z).
        const double turned = std::atan2(lx.x() * ly.y() - lx.y() * ly.x(), lx.x() * ly.x() + lx.y() * ly.y());
        const double want = std::remainder(t.angle_radians() * c.profile.value(lx.z()), 2 * kPi);
        if (std::hypot(lx.x(), lx.y()) > 0.1) REQUIRE(std::remainder(turned - want, 2 * kPi) == Approx(0.0).margin(1e-12));
      }
    }
}

TEST_CASE("procedural: a preserve-volume stretch has det J = 1, a plain one det J = dz'/dz", "[kernel][procedural][stretch]") {
  Rng rng(7);
  double worst = 0.0;
  for (const ProfileKind kind : kKinds)
    for (const double factor : {0.4, 0.75, 1.5, 3.0, 7.0}) {
      const AxialFrame f = random_axial_frame(rng);
      const TrimProfile p = random_profile(rng, kind);
      const StretchStage pv(f, p, factor, true), plain(f, p, factor, false);
      for (int i = 0; i < 500; ++i) {
        const Vec3 x = f.to_world(Vec3(uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, p.a(), p.b())));
        const double err = std::abs(pv.jacobian(x).determinant() - 1.0);
        worst = std::max(worst, err);
        REQUIRE(err <= kVolumeDetTol);
        REQUIRE(plain.jacobian(x).determinant() == Approx(plain.axial_derivative(f.axial(x))).epsilon(1e-13));
      }
      // The slab's length becomes factor (b - a); the tail moves by (factor - 1)(b - a).
      CHECK(plain.axial_map(p.b()) == Approx(p.a() + factor * p.length()));
      const Vec3 tail = f.to_world(Vec3(0.3, -0.2, p.b() + 1.0));
      CHECK((plain.map(tail) - tail - (factor - 1.0) * p.length() * f.axis()).norm() < 1e-13 * 10);
      CHECK((pv.map(tail) - plain.map(tail)).norm() < 1e-13 * 10);
      if (kind == ProfileKind::Linear) {
        CHECK(plain.axial_derivative(0.5 * (p.a() + p.b())) == factor);
        CHECK(pv.is_global());
        CHECK_FALSE(plain.is_global());
      }
    }
  if (report()) std::cout << "procedural: max |det J - 1| of preserve-volume stretches " << worst << "\n";
  CHECK_THROWS_AS(StretchStage(random_axial_frame(rng), TrimProfile(0, 1, ProfileKind::Smooth), 0.3, true),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(StretchStage(random_axial_frame(rng), TrimProfile(0, 1, ProfileKind::Linear), 0.0, false),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(StretchStage(random_axial_frame(rng), TrimProfile(0, 1, ProfileKind::Linear), -2.0, false),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(TaperStage(random_axial_frame(rng), TrimProfile(0, 1, ProfileKind::Linear), 0.0),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(TwistStage(random_axial_frame(rng), TrimProfile(0, 1, ProfileKind::Linear),
                             std::numeric_limits<double>::infinity()),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(BendStage(random_axial_frame(rng), TrimProfile(0, 1, ProfileKind::Linear), 36001.0),
                  ffd::kernel::InvalidArgument);
}

TEST_CASE("procedural: a bend by 90 degrees takes the axis's end to where the circular arc says", "[kernel][procedural][bend]") {
  Rng rng(8);
  for (int s = 0; s < 10; ++s) {
    const AxialFrame f = random_axial_frame(rng);
    const TrimProfile p = random_profile(rng, ProfileKind::Linear);
    const double R = p.length() / (kPi / 2);
    for (const double sign : {1.0, -1.0}) {
      const BendStage bend(f, p, sign * 90.0);
      const Vec3 end = f.to_world(Vec3(0, 0, p.b()));
      // The arc of radius R about the centre (σR, a): it ends at d = σR, z = a + R, heading along σ toward'.
      const Vec3 want = f.origin() + sign * R * f.toward() + (p.a() + R) * f.axis();
      CHECK((bend.map(end) - want).norm() < 1e-14 * (10 + f.origin().norm()));
      CHECK(bend.min_radius() == Approx(R));
      // A point past the end moves along σ toward'.
      CHECK((bend.map(end + f.axis()) - want - sign * f.toward()).norm() < 1e-13 * 10);
      // The Jacobian there is a rotation by 90° in the bending plane.
      CHECK((bend.jacobian(end + f.axis()) * f.axis() - sign * f.toward()).norm() < 1e-14 * 10);
    }
  }
}

TEST_CASE("procedural: the smooth bend's axis curve matches an independent quadrature to rounding", "[kernel][procedural][bend]") {
  // ∫_0^t (sin φ, cos φ), φ = θ (3τ² - 2τ³), by composite Simpson in long double with 2^16 panels (error
  // ~ h^4 |f''''| / 180 ~ 1e-20 for |θ| <= 7).
  double worst = 0.0;
  for (const double degrees : {-400.0, -120.0, 1e-3, 45.0, 90.0, 179.0, 300.0}) {
    const AxialFrame f(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX());
    const TrimProfile p(0.0, 1.0, ProfileKind::Smooth);
    const BendStage bend(f, p, degrees);
    const long double th = static_cast<long double>(bend.angle_radians());
    for (const double t : {0.1, 0.37, 0.5, 0.77, 1.0}) {
      const int n = 1 << 16;
      long double sd = 0, sz = 0;
      for (int i = 0; i <= n; ++i) {
        const long double tau = static_cast<long double>(t) * i / n;
        const long double phi = th * tau * tau * (3 - 2 * tau);
        const long double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        sd += w * std::sin(phi);
        sz += w * std::cos(phi);
      }
      const long double h = static_cast<long double>(t) / n / 3;
      const Eigen::Vector2d c = bend.axis_curve(t);
      const double err = std::max(std::abs(double(c.x() - h * sd)), std::abs(double(c.y() - h * sz)));
      worst = std::max(worst, err);
      INFO("degrees " << degrees << " t " << t);
      CHECK(err <= 4e-16);
    }
  }
  if (report()) std::cout << "procedural: max error of the smooth bend's axis curve (b - a = 1) " << worst << "\n";
}

TEST_CASE("procedural: twist, taper and stretch certify valid with a det J bound below every sampled value",
          "[kernel][procedural][certificate]") {
  Rng rng(9);
  for (const Type type : {Type::Twist, Type::Taper, Type::Stretch})
    for (const ProfileKind kind : kKinds)
      for (int s = 0; s < 10; ++s) {
        const Case c = random_case(rng, type, kind);
        INFO(c.label);
        const ValidityReport r = c.stage->certify();
        REQUIRE(r.verdict == Verdict::Valid);
        CHECK(r.jacobian_positive);
        CHECK(r.injective);
        CHECK(r.min_det_lower_bound > 0.0);
        CHECK_FALSE(c.stage->needs_solid());
        double seen = std::numeric_limits<double>::infinity();
        for (int i = 0; i < 2000; ++i) seen = std::min(seen, c.stage->jacobian(random_point(rng, c, 3.0)).determinant());
        CHECK(r.min_det_lower_bound <= seen + kSampleRounding);
        CHECK(r.min_det_lower_bound <= r.min_det_found);
        // certify_within defaults to certify.
        CHECK(c.stage->certify_within(c.stage->region()).verdict == Verdict::Valid);
      }
}

TEST_CASE("procedural: a smooth stretch by 0.2 folds, at a point where det J <= 0", "[kernel][procedural][certificate]") {
  Rng rng(10);
  for (const double factor : {0.2, 1.0 / 3.0, 0.05}) {
    const AxialFrame f = random_axial_frame(rng);
    const StretchStage st(f, TrimProfile(-1.0, 2.0, ProfileKind::Smooth), factor, false);
    const ValidityReport r = st.certify();
    INFO("factor " << factor);
    REQUIRE(r.verdict == Verdict::Fold);
    REQUIRE(r.folds.size() == 1);
    CHECK(r.folds[0].det <= 0.0);
    CHECK(st.jacobian(r.folds[0].point).determinant() <= 1e-15);
    // Folded: some points have several preimages, every one mapping back.
    const Vec3 y = st.map(f.to_world(Vec3(0.1, 0.2, 0.5)));
    const auto all = st.all_preimages(y);
    CHECK(all.size() >= 1);
    for (const Vec3& p : all) CHECK((st.map(p) - y).norm() < 1e-12 * 3);
  }
  // Just above 1/3 it is valid.
  const StretchStage ok(random_axial_frame(rng), TrimProfile(0.0, 1.0, ProfileKind::Smooth), 0.34, false);
  CHECK(ok.certify().verdict == Verdict::Valid);
}

TEST_CASE("procedural: a bend is never valid without a solid, and certify_within decides for a box",
          "[kernel][procedural][certificate][bend]") {
  Rng rng(11);
  for (const ProfileKind kind : kKinds)
    for (const double degrees : {60.0, -60.0, 150.0, -200.0}) {
      const AxialFrame f = random_axial_frame(rng);
      const TrimProfile p = random_profile(rng, kind);
      const BendStage bend(f, p, degrees);
      INFO(ffd::kernel::to_string(kind) << " " << degrees);
      const ValidityReport plain = bend.certify();
      CHECK(plain.verdict == Verdict::Undecided);
      CHECK(plain.rule == "bend_needs_solid");
      CHECK_THAT(plain.detail, Catch::Contains("R_min"));
      CHECK(bend.needs_solid());
      const double sigma = degrees > 0 ? 1.0 : -1.0, R = bend.min_radius(), L = p.length();
      // A box on the near side, over the slab and a bit of each tail.
      Mat3 axes;
      // Its outer side reaches 0.5 (b - a) below 180°, less beyond, where the slab's outer sides come round.
      const double outer = std::abs(degrees) < 180 ? 0.5 * L : 0.3 * R;
      axes.col(0) = (0.6 * R + outer) * f.toward();
      axes.col(1) = 0.8 * f.side();
      axes.col(2) = (p.length() + 0.4 * (std::abs(degrees) < 180 ? L : 0.01 * L)) * f.axis();
      const double d0 = sigma > 0 ? -outer : -0.6 * R;
      const Frame near(f.to_world(Vec3(d0, -0.4, p.a() - 0.2 * (std::abs(degrees) < 180 ? L : 0.01 * L))), axes);
      const ValidityReport ok = bend.certify_within(near);
      INFO(ok.rule << ": " << ok.detail);
      CHECK(ok.verdict == Verdict::Valid);
      CHECK(ok.min_det_lower_bound > 0.0);
      // A box across d = σR_min in the slab's middle: a fold, at a point where det J <= 0.
      Mat3 wide = axes;
      wide.col(0) = 2.0 * R * f.toward();
      const Frame across(f.to_world(Vec3(sigma > 0 ? 0.0 : -2.0 * R, -0.4, p.a())), wide);
      const ValidityReport fold = bend.certify_within(across);
      INFO(fold.rule << ": " << fold.detail);
      REQUIRE(fold.verdict == Verdict::Fold);
      REQUIRE_FALSE(fold.folds.empty());
      CHECK(fold.folds[0].det <= 0.0);
      CHECK(bend.jacobian(fold.folds[0].point).determinant() <= 1e-12);
      CHECK(ffd::kernel::in_unit_cube(across.to_local(fold.folds[0].point), 1e-9));
    }
  // Angle 0 is the identity: valid.
  CHECK(BendStage(random_axial_frame(rng), TrimProfile(0, 1, ProfileKind::Linear), 0.0).certify().verdict == Verdict::Valid);
}

TEST_CASE("procedural: past 180 degrees a box whose tails overlap is not valid, a short one is", "[kernel][procedural][certificate][bend]") {
  Rng rng(12);
  for (const ProfileKind kind : kKinds)
    for (const double degrees : {270.0, -270.0, 200.0}) {
      const AxialFrame f = random_axial_frame(rng);
      const TrimProfile p = random_profile(rng, kind);
      const BendStage bend(f, p, degrees);
      const double sigma = degrees > 0 ? 1.0 : -1.0, R = bend.min_radius(), L = p.length();
      INFO(ffd::kernel::to_string(kind) << " " << degrees);
      // Long tails (3 L each way) near the axis: the upper tail comes back across the lower one.
      Mat3 axes;
      axes.col(0) = 0.2 * R * f.toward();
      axes.col(1) = 0.5 * f.side();
      axes.col(2) = (L + 6.0 * L) * f.axis();
      const Frame longbox(f.to_world(Vec3(-0.1 * R, -0.25, p.a() - 3.0 * L)), axes);
      const ValidityReport r = bend.certify_within(longbox);
      INFO(r.rule << ": " << r.detail);
      CHECK(r.verdict != Verdict::Valid);
      if (std::abs(degrees) >= 250.0) {
        REQUIRE(r.verdict == Verdict::NotInjective);
        REQUIRE(r.injectivity_witness);
        const auto [p1, p2] = *r.injectivity_witness;
        CHECK((bend.map(p1) - bend.map(p2)).norm() < 1e-10 * L);
        CHECK((p1 - p2).norm() > 1e-3 * L);
      }
      // Short tails: shown apart.
      axes.col(2) = (1.02 * L) * f.axis();
      const Frame shortbox(f.to_world(Vec3(-0.1 * R, -0.25, p.a() - 0.01 * L)), axes);
      const ValidityReport s = bend.certify_within(shortbox);
      INFO(s.rule << ": " << s.detail);
      if (std::abs(degrees) < 250.0) {
        CHECK(s.verdict == Verdict::Valid);
        CHECK_THAT(s.rule, Catch::Contains("tail_separation"));
      } else {
        CHECK(s.verdict != Verdict::Fold);
      }
      (void)sigma;
    }
}

TEST_CASE("procedural: certify_within is never valid where dense sampling finds det J <= 0 or two preimages",
          "[kernel][procedural][certificate][bend]") {
  Rng rng(13);
  int valid = 0, fold = 0, other = 0;
  for (int it = 0; it < 300; ++it) {
    const ProfileKind kind = it % 2 ? ProfileKind::Smooth : ProfileKind::Linear;
    const AxialFrame f = random_axial_frame(rng);
    const TrimProfile p = random_profile(rng, kind);
    const BendStage bend(f, p, random_angle(rng));
    const double L = p.length(), R = bend.min_radius();
    // A random parallelepiped around the slab, of a size between a fraction of R and a few R.
    ffd::test::RandomFrameOptions o;
    o.min_edge = 0.1 * std::min(L, R);
    o.max_edge = 2.5 * std::max(L, R);
    o.origin_extent = 0.0;
    const Frame shape = ffd::test::random_frame(rng, o);
    const Vec3 centre = f.to_world(Vec3(uniform(rng, -R, R), uniform(rng, -1, 1), uniform(rng, p.a() - L, p.b() + L)));
    const Frame box(centre - shape.axes() * Vec3::Constant(0.5), shape.axes());
    const ValidityReport r = bend.certify_within(box);
    INFO("bend " << bend.angle_degrees() << " " << ffd::kernel::to_string(kind) << " rule " << r.rule << ": " << r.detail);
    if (r.verdict == Verdict::Valid) {
      ++valid;
      for (int i = 0; i <= 8; ++i)
        for (int j = 0; j <= 8; ++j)
          for (int k = 0; k <= 8; ++k) {
            const Vec3 x = box.to_world(Vec3(i / 8.0, j / 8.0, k / 8.0));
            REQUIRE(bend.jacobian(x).determinant() > 0.0);
            REQUIRE(bend.jacobian(x).determinant() >= r.min_det_lower_bound - kSampleRounding);
          }
      for (int i = 0; i < 60; ++i) {
        const Vec3 x = box.to_world(ffd::test::random_stu(rng));
        for (const Vec3& q : bend.all_preimages(bend.map(x)))
          REQUIRE(((q - x).norm() < 1e-8 * (L + R) || !ffd::kernel::in_unit_cube(box.to_local(q), -1e-9)));
      }
    } else if (r.verdict == Verdict::Fold) {
      ++fold;
      REQUIRE_FALSE(r.folds.empty());
      CHECK(bend.jacobian(r.folds[0].point).determinant() <= 1e-12);
      CHECK(ffd::kernel::in_unit_cube(box.to_local(r.folds[0].point), 1e-9));
    } else {
      ++other;
    }
  }
  CHECK(valid > 30);
  CHECK(fold > 30);
  if (report()) std::cout << "procedural: random bend boxes: " << valid << " valid, " << fold << " fold, " << other << " other\n";
}

TEST_CASE("procedural: lipschitz_bound_within is above every sampled secant in the box", "[kernel][procedural]") {
  Rng rng(14);
  for (const Type type : kTypes)
    for (const ProfileKind kind : kKinds)
      for (int s = 0; s < 8; ++s) {
        const Case c = random_case(rng, type, kind);
        INFO(c.label);
        const double L = c.profile.length();
        ffd::test::RandomFrameOptions o;
        o.min_edge = 0.2 * L;
        o.max_edge = 3.0 * L;
        o.origin_extent = 0.0;
        const Frame shape = ffd::test::random_frame(rng, o);
        const Vec3 centre = random_point(rng, c, L);
        const Frame box(centre - shape.axes() * Vec3::Constant(0.5), shape.axes());
        const double bound = c.stage->lipschitz_bound_within(box);
        const auto* st = dynamic_cast<const StretchStage*>(c.stage.get());
        const bool tears = st && c.stage->is_global();
        double seen = 0.0;
        for (int i = 0; i < 3000; ++i) {
          const Vec3 p = box.to_world(ffd::test::random_stu(rng));
          // Near pairs probe the Jacobian, far pairs the whole box.
          const Vec3 q = i % 2 ? box.to_world(ffd::test::random_stu(rng))
                               : Vec3(p + 1e-3 * L * random_unit(rng));
          if (!ffd::kernel::in_unit_cube(box.to_local(q))) continue;
          seen = std::max(seen, (c.stage->map(p) - c.stage->map(q)).norm() / (p - q).norm());
        }
        if (!tears) CHECK(std::isfinite(bound));
        CHECK(seen <= bound * (1.0 + kSampleRounding));
        // The global bound: finite ones hold here too.
        const double global = c.stage->lipschitz_bound();
        if (!tears) CHECK(seen <= global * (1.0 + kSampleRounding));
        if (type == Type::Twist || type == Type::Bend) CHECK(std::isinf(global));
      }
}

TEST_CASE("procedural: region, diameter, kink planes and the rest of the interface", "[kernel][procedural]") {
  const AxialFrame f(Vec3(1, 2, 3), Vec3(0, 0, 2), Vec3(1, 1, 0));
  for (const ProfileKind kind : kKinds) {
    const TrimProfile p(-1.0, 2.0, kind);
    std::vector<std::unique_ptr<Stage>> stages;
    stages.push_back(std::make_unique<TwistStage>(f, p, 90.0, "t"));
    stages.push_back(std::make_unique<TaperStage>(f, p, 0.5, TaperDirections::Both, "p"));
    stages.push_back(std::make_unique<BendStage>(f, p, 90.0, "b"));
    stages.push_back(std::make_unique<StretchStage>(f, p, 2.0, false, "s"));
    const char* types[] = {"twist", "taper", "bend", "stretch"};
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const Stage& s = *stages[i];
      INFO(types[i] << " " << ffd::kernel::to_string(kind));
      CHECK(s.type() == types[i]);
      CHECK_FALSE(s.is_global());
      CHECK(s.diameter() == 3.0);
      CHECK_FALSE(s.polynomial_piece());
      const Frame region = s.region();
      CHECK(region.to_local(f.to_world(Vec3(0, 0, -1.0))).z() == Approx(0.0).margin(1e-15));
      CHECK(region.to_local(f.to_world(Vec3(0, 0, 2.0))).z() == Approx(1.0));
      CHECK(region.to_local(f.to_world(Vec3(2999, -2999, 0.5))).x() == Approx(1.0).epsilon(1e-3));
      // Both profiles: the Jacobian jumps at a linear profile's planes, its derivatives at a smooth one's.
      const auto planes = s.kink_planes();
      REQUIRE(planes.size() == 2);
      CHECK(planes[0].normal.dot(f.to_world(Vec3(5, -4, -1.0))) == Approx(planes[0].offset));
      CHECK(planes[1].normal.dot(f.to_world(Vec3(-3, 7, 2.0))) == Approx(planes[1].offset));
      auto copy = s.clone();
      const Vec3 x(1.3, 2.7, 4.1);
      CHECK(copy->map(x) == s.map(x));
      CHECK(copy->name() == s.name());
    }
  }
  // The smooth preserve-volume stretch's Jacobian jumps at the planes (q' involves p''): they are kink planes.
  CHECK(StretchStage(f, TrimProfile(-1.0, 2.0, ProfileKind::Smooth), 2.0, true).kink_planes().size() == 2);
}
