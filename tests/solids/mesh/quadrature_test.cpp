// Gauss–Jacobi rules and triangle rules: exactness on monomials against closed forms, and the claimed degree
// being tight (the next degree is not integrated exactly), so the mass properties' "exact degree" is real.
#include "ffd/solids/mesh/quadrature.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using ffd::solids::gauss_jacobi_01;
using ffd::solids::triangle_rule;

namespace {

// Relative accuracy of rules computed by Golub–Welsch plus Newton polishing: a few ulps per node times the
// growth of the monomials summed (degree up to 200 at most).
constexpr double kRuleExactness = 1e-13;
// A rule applied beyond its degree misses some monomial by far more than rounding.
constexpr double kBeyondDegree = 1e-10;

// ∫_0^1 x^(k+beta) (1-x)^alpha dx = B(k+beta+1, alpha+1), by the recurrence B(a+1, b) = B(a, b) a / (a + b)
// from the small-argument value (lgamma is accurate there; at large arguments it would not be to 1e-13).
double jacobi_moment(int k, double alpha, double beta) {
  double a = beta + 1.0;
  const double b = alpha + 1.0;
  double v = std::exp(std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b));
  for (int i = 0; i < k; ++i, a += 1.0) v *= a / (a + b);
  return v;
}

// ∫ over the unit triangle of x^a y^b = a! b! / (a + b + 2)! = [prod_{i<=a} i / (b + i)] / ((a+b+1)(a+b+2)).
double triangle_monomial(int a, int b) {
  double v = 1.0;
  for (int i = 1; i <= a; ++i) v *= double(i) / double(b + i);
  return v / ((a + b + 1.0) * (a + b + 2.0));
}

}  // namespace

TEST_CASE("mesh_quadrature: Gauss-Jacobi rules on [0,1] integrate (1-x)^a x^b x^k exactly up to degree 2n-1",
          "[solids][mesh_quadrature]") {
  for (double alpha : {0.0, 1.0, 2.5}) {
    for (double beta : {0.0, 0.5}) {
      for (int n : {1, 2, 3, 7, 20, 60}) {
        const auto rule = gauss_jacobi_01(n, alpha, beta);
        REQUIRE(rule.nodes.size() == static_cast<std::size_t>(n));
        for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
          CHECK(rule.nodes[i] > 0.0);
          CHECK(rule.nodes[i] < 1.0);
          CHECK(rule.weights[i] > 0.0);
        }
        for (int k = 0; k <= 2 * n - 1; ++k) {
          double q = 0.0;
          for (std::size_t i = 0; i < rule.nodes.size(); ++i) q += rule.weights[i] * std::pow(rule.nodes[i], k);
          const double exact = jacobi_moment(k, alpha, beta);
          INFO("alpha " << alpha << " beta " << beta << " n " << n << " k " << k);
          CHECK(std::abs(q - exact) <= kRuleExactness * exact);
        }
      }
    }
  }
}

TEST_CASE("mesh_quadrature: triangle rules integrate every monomial up to their degree", "[solids][mesh_quadrature]") {
  for (int degree : {0, 1, 2, 3, 4, 5, 6, 7, 9, 12, 25, 34, 43, 60, 100}) {
    const auto& rule = triangle_rule(degree);
    INFO("requested degree " << degree << ", rule degree " << rule.degree << ", " << rule.weights.size() << " points");
    REQUIRE(rule.degree >= degree);
    double wsum = 0.0;
    for (std::size_t i = 0; i < rule.weights.size(); ++i) {
      CHECK(rule.weights[i] > 0.0);
      CHECK(rule.points[i][0] >= 0.0);
      CHECK(rule.points[i][1] >= 0.0);
      CHECK(rule.points[i][0] + rule.points[i][1] <= 1.0);
      wsum += rule.weights[i];
    }
    CHECK(std::abs(wsum - 1.0) <= kRuleExactness);
    for (int a = 0; a <= rule.degree; ++a) {
      for (int b = 0; a + b <= rule.degree; ++b) {
        double q = 0.0;
        for (std::size_t i = 0; i < rule.weights.size(); ++i)
          q += rule.weights[i] * std::pow(rule.points[i][0], a) * std::pow(rule.points[i][1], b);
        const double exact = 2.0 * triangle_monomial(a, b);
        INFO("x^" << a << " y^" << b);
        CHECK(std::abs(q - exact) <= kRuleExactness * exact);
      }
    }
  }
}

TEST_CASE("mesh_quadrature: triangle rules are not exact one degree beyond what they claim", "[solids][mesh_quadrature]") {
  // Low-degree (symmetric) rules miss some monomial of the next degree by far more than rounding.
  for (int degree : {1, 2, 5}) {
    const auto& rule = triangle_rule(degree);
    const int d = rule.degree + 1;
    double worst = 0.0;
    for (int a = 0; a <= d; ++a) {
      const int b = d - a;
      double q = 0.0;
      for (std::size_t i = 0; i < rule.weights.size(); ++i)
        q += rule.weights[i] * std::pow(rule.points[i][0], a) * std::pow(rule.points[i][1], b);
      const double exact = 2.0 * triangle_monomial(a, b);
      worst = std::max(worst, std::abs(q - exact) / exact);
    }
    INFO("rule degree " << rule.degree);
    CHECK(worst > kBeyondDegree);
  }
  // Collapsed rules of degree 2n-1: f = prod_i (x - x_i)^2 over the n distinct x of the points has degree 2n,
  // vanishes at every point of the rule, and has a positive integral (by a rule of higher degree).
  for (int degree : {3, 7, 25, 43, 99}) {
    const auto& rule = triangle_rule(degree);
    std::vector<double> xs;
    for (const auto& p : rule.points)
      if (std::find(xs.begin(), xs.end(), p[0]) == xs.end()) xs.push_back(p[0]);
    REQUIRE(2 * static_cast<int>(xs.size()) == rule.degree + 1);
    auto f = [&](double x) {
      double v = 1.0;
      for (double xi : xs) v *= (x - xi) * (x - xi);
      return v;
    };
    double q = 0.0;
    for (std::size_t i = 0; i < rule.weights.size(); ++i) q += rule.weights[i] * f(rule.points[i][0]);
    const auto& fine = triangle_rule(rule.degree + 2);
    double integral = 0.0;
    for (std::size_t i = 0; i < fine.weights.size(); ++i) integral += fine.weights[i] * f(fine.points[i][0]);
    INFO("rule degree " << rule.degree << ": rule gives " << q << ", integral " << integral);
    CHECK(std::abs(q) <= kRuleExactness * integral);
    CHECK(integral > 0.0);
  }
}

TEST_CASE("mesh_quadrature: invalid requests throw", "[solids][mesh_quadrature]") {
  CHECK_THROWS_AS(triangle_rule(-1), std::invalid_argument);
  CHECK_THROWS_AS(triangle_rule(ffd::solids::kMaxTriangleRuleDegree + 1), std::invalid_argument);
  CHECK_THROWS_AS(gauss_jacobi_01(0, 0.0, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(gauss_jacobi_01(3, -1.0, 0.0), std::invalid_argument);
}
