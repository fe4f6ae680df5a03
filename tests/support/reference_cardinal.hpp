// Naive reference of Sloan, Rose & Cohen's cardinal bases ("Shape by Example", I3D 2001), written from the paper and
// docs/stack-format.md "shape_by_example" independently of the kernel (kernel/stages/shape_by_example): the linear
// part by the normal equations (M^T M) a = M^T v solved by Gauss-Jordan elimination, the radial part by Gaussian
// elimination with partial pivoting, the radial profile as the literal cubic B-spline B(x) of support [-2, 2]
// (B(0) = 2/3) rescaled, every sum a plain loop. It needs the centres to determine the linear part (N >= D + 1 in
// general position), which the tests arrange.
#pragma once

#include <vector>

namespace ffd::test {

/// The uniform cubic B-spline of support [-2, 2] (B(0) = 2/3), literally.
double reference_cubic_bspline(double x);

struct ReferenceCardinal {
  /// Centres: the examples, then the pseudo-examples; `pseudo_weights[k]` one value per example.
  ReferenceCardinal(const std::vector<std::vector<double>>& examples,
                    const std::vector<std::vector<double>>& pseudo_at = {},
                    const std::vector<std::vector<double>>& pseudo_weights = {});
  /// w_i(p), one per example.
  std::vector<double> weights(const std::vector<double>& p) const;

  int dimension = 0;
  int examples = 0;
  std::vector<std::vector<double>> centres;
  std::vector<double> radius;             // twice the distance to the nearest other centre
  std::vector<double> mean;               // the centres' mean
  std::vector<std::vector<double>> a;     // a[i][0..D]
  std::vector<std::vector<double>> r;     // r[i][j], j over centres
};

}  // namespace ffd::test
