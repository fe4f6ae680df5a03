// Gauss rules on [0,1] (docs/design.md §5), the one home of 1-D quadrature: Gauss–Jacobi rules for the weight
// (1-x)^alpha x^beta by Golub–Welsch (the eigenvalues of the Jacobi matrix, polished by Newton on the three-term
// recurrence; weights from the Christoffel function), and Gauss–Legendre (alpha = beta = 0). Mesh quadrature builds
// its triangle rules from them; level-set and implicit mass use the Legendre rules directly.
#pragma once

#include <vector>

namespace ffd::kernel {

/// A quadrature rule on [0,1]: sum_i weights[i] g(nodes[i]) ≈ ∫_0^1 g(x) w(x) dx.
struct LineRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};

/// n-point Gauss rule on [0,1] for the weight (1-x)^alpha x^beta (alpha, beta > -1): exact for polynomials g
/// of degree <= 2n - 1. Throws std::invalid_argument when n < 1 or alpha, beta <= -1.
LineRule gauss_jacobi_01(int n, double alpha, double beta);

/// Largest n gauss_legendre_01 keeps.
inline constexpr int kMaxCachedLegendre = 64;

/// The n-point Gauss–Legendre rule on [0,1] (weights sum to 1; exact to degree 2n - 1), 1 <= n <=
/// kMaxCachedLegendre. Computed once on first use (thread-safe) and kept for the program's lifetime.
const LineRule& gauss_legendre_01(int n);

}  // namespace ffd::kernel
