// Triangle rules (see ffd/solids/mesh/quadrature.hpp).
#include "ffd/solids/mesh/quadrature.hpp"

#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace ffd::solids {
namespace {

TriangleRule collapsed_rule(int degree) {
  const int n = (degree + 2) / 2;  // 2n - 1 >= degree
  const LineRule ju = gauss_jacobi_01(n, 1.0, 0.0);  // weight (1-u): the collapse Jacobian
  const LineRule gv = gauss_jacobi_01(n, 0.0, 0.0);
  TriangleRule rule;
  rule.degree = 2 * n - 1;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double u = ju.nodes[i], v = gv.nodes[j];
      rule.points.push_back({u, v * (1.0 - u)});
      // ∫ over the unit triangle is 1/2: normalise the weights to sum 1.
      rule.weights.push_back(2.0 * ju.weights[i] * gv.weights[j]);
    }
  }
  return rule;
}

TriangleRule symmetric_rule(int degree) {
  TriangleRule rule;
  if (degree <= 1) {
    rule.degree = 1;
    rule.points = {{1.0 / 3.0, 1.0 / 3.0}};
    rule.weights = {1.0};
  } else if (degree == 2) {
    // Strang & Fix: the three points (1/6, 1/6, 2/3) and permutations, weight 1/3.
    rule.degree = 2;
    rule.points = {{1.0 / 6.0, 1.0 / 6.0}, {2.0 / 3.0, 1.0 / 6.0}, {1.0 / 6.0, 2.0 / 3.0}};
    rule.weights = {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
  } else {
    // Radon's 7-point rule of degree 5 (closed form with sqrt(15)).
    rule.degree = 5;
    const double r15 = std::sqrt(15.0);
    const double a = (6.0 - r15) / 21.0, b = (6.0 + r15) / 21.0;
    const double wa = (155.0 - r15) / 1200.0, wb = (155.0 + r15) / 1200.0;
    rule.points = {{1.0 / 3.0, 1.0 / 3.0}, {a, a}, {1.0 - 2.0 * a, a}, {a, 1.0 - 2.0 * a},
                   {b, b},                 {1.0 - 2.0 * b, b}, {b, 1.0 - 2.0 * b}};
    rule.weights = {9.0 / 40.0, wa, wa, wa, wb, wb, wb};
  }
  return rule;
}

}  // namespace

const TriangleRule& triangle_rule(int degree) {
  if (degree < 0 || degree > kMaxTriangleRuleDegree)
    throw std::invalid_argument("triangle_rule: degree " + std::to_string(degree) + " outside 0.." +
                                std::to_string(kMaxTriangleRuleDegree));
  static std::once_flag flags[kMaxTriangleRuleDegree + 1];
  static std::unique_ptr<TriangleRule> rules[kMaxTriangleRuleDegree + 1];
  std::call_once(flags[degree], [degree] {
    // Smallest rule we have for that degree: symmetric ones are smaller up to degree 5 except at 3,
    // where the collapsed 2x2 rule (4 points) beats the 6-point symmetric one.
    if (degree <= 2 || degree == 4 || degree == 5)
      rules[degree] = std::make_unique<TriangleRule>(symmetric_rule(degree));
    else
      rules[degree] = std::make_unique<TriangleRule>(collapsed_rule(degree));
  });
  return *rules[degree];
}

}  // namespace ffd::solids
