// Sloan, Rose & Cohen's cardinal bases (shape_by_example.hpp): the linear least-squares part, the radial cubic
// B-splines on its residual, pseudo-examples as more centres with prescribed values (docs/stack-format.md
// "shape_by_example").
#include "ffd/kernel/stages/shape_by_example/shape_by_example.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ffd::kernel {

double radial_bspline(double u) {
  u = std::abs(u);
  if (u >= 1.0) return 0.0;
  if (u <= 0.5) return 1.0 - 6.0 * u * u + 6.0 * u * u * u;
  const double v = 1.0 - u;
  return 2.0 * v * v * v;
}

namespace {

std::string centre_name(int j, int num_examples) {
  return j < num_examples ? "example " + std::to_string(j) : "pseudo-example " + std::to_string(j - num_examples);
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t d = 0; d < a.size(); ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return std::sqrt(s);
}

}  // namespace

CardinalBases::CardinalBases(std::vector<std::vector<double>> examples, std::vector<PseudoExample> pseudo) {
  if (examples.empty()) throw InvalidArgument("shape_by_example: no examples (the bases need at least one)");
  num_examples_ = static_cast<int>(examples.size());
  dimension_ = static_cast<int>(examples[0].size());
  if (dimension_ < 1) throw InvalidArgument("shape_by_example: the parameter space has no dimension");
  // The radial system is dense (an SVD of n x n): a bound keeps a hostile file from costing minutes and gigabytes.
  constexpr std::size_t kMaxCentres = 512;
  if (examples.size() + pseudo.size() > kMaxCentres) {
    throw InvalidArgument("shape_by_example: " + std::to_string(examples.size()) + " examples and " +
                          std::to_string(pseudo.size()) + " pseudo-examples; at most " +
                          std::to_string(kMaxCentres) + " together");
  }
  centres_ = std::move(examples);
  for (PseudoExample& p : pseudo) centres_.push_back(p.at);
  const int n = static_cast<int>(centres_.size());
  for (int j = 0; j < n; ++j) {
    if (static_cast<int>(centres_[j].size()) != dimension_) {
      throw InvalidArgument("shape_by_example: " + centre_name(j, num_examples_) + " is at a point of " +
                            std::to_string(centres_[j].size()) + " parameters, expected " + std::to_string(dimension_));
    }
    for (double v : centres_[j])
      if (!std::isfinite(v)) throw InvalidArgument("shape_by_example: " + centre_name(j, num_examples_) + " is at a non-finite point");
  }
  for (std::size_t k = 0; k < pseudo.size(); ++k) {
    const std::vector<double>& w = pseudo[k].weights;
    if (static_cast<int>(w.size()) != num_examples_) {
      throw InvalidArgument("shape_by_example: pseudo-example " + std::to_string(k) + " has " + std::to_string(w.size()) +
                            " weights, expected " + std::to_string(num_examples_) + " (one per example)");
    }
    double sum = 0.0, scale = 1.0;
    for (double v : w) {
      if (!std::isfinite(v)) throw InvalidArgument("shape_by_example: pseudo-example " + std::to_string(k) + " has a non-finite weight");
      sum += v;
      scale = std::max(scale, std::abs(v));
    }
    if (std::abs(sum - 1.0) > 1e-9 * scale) {
      std::ostringstream msg;
      msg.precision(17);
      msg << "shape_by_example: pseudo-example " << k << "'s weights sum to " << sum
          << ", not 1 (the bases must sum to 1 everywhere, so that the stage blends lattices affinely)";
      throw InvalidArgument(msg.str());
    }
  }

  // Scale of the parameter space, for "the same point".
  double extent = 0.0;
  for (int j = 0; j < n; ++j) extent = std::max(extent, distance(centres_[j], centres_[0]));
  radius_.assign(n, std::numeric_limits<double>::infinity());
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < n; ++k) {
      if (k == j) continue;
      const double d = distance(centres_[j], centres_[k]);
      if (d <= 1e-12 * std::max(extent, 1e-300)) {
        throw InvalidArgument("shape_by_example: " + centre_name(std::min(j, k), num_examples_) + " and " +
                              centre_name(std::max(j, k), num_examples_) +
                              " are at the same point of the parameter space, so the radial basis system would be "
                              "singular (each example and pseudo-example needs its own point)");
      }
      radius_[j] = std::min(radius_[j], 2.0 * d);
    }
  }

  // The values to reproduce: delta_ij at the examples, the prescribed weights at the pseudo-examples.
  Eigen::MatrixXd values = Eigen::MatrixXd::Zero(n, num_examples_);
  for (int j = 0; j < num_examples_; ++j) values(j, j) = 1.0;
  for (std::size_t k = 0; k < pseudo.size(); ++k)
    for (int i = 0; i < num_examples_; ++i) values(num_examples_ + static_cast<int>(k), i) = pseudo[k].weights[i];

  // Linear part: least squares in coordinates centred on the mean (so a constant is fitted by itself).
  mean_ = Eigen::VectorXd::Zero(dimension_);
  for (int j = 0; j < n; ++j)
    for (int d = 0; d < dimension_; ++d) mean_(d) += centres_[j][d] / n;
  Eigen::MatrixXd design(n, dimension_ + 1);
  for (int j = 0; j < n; ++j) {
    design(j, 0) = 1.0;
    for (int d = 0; d < dimension_; ++d) design(j, 1 + d) = centres_[j][d] - mean_(d);
  }
  linear_ = design.completeOrthogonalDecomposition().solve(values);
  const Eigen::MatrixXd residual = values - design * linear_;

  // Radial part: interpolate the residual at every centre.
  radial_ = Eigen::MatrixXd::Zero(n, num_examples_);
  if (n >= 2) {
    Eigen::MatrixXd system(n, n);
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) system(j, k) = radial_bspline(distance(centres_[j], centres_[k]) / radius_[k]);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(system, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd& s = svd.singularValues();
    const double rcond = s(n - 1) / s(0);
    if (!(rcond >= 1e-12)) {
      std::ostringstream msg;
      msg.precision(3);
      msg << "shape_by_example: the radial basis system of the " << n
          << " examples and pseudo-examples is singular (reciprocal condition number " << rcond
          << "); move the examples or pseudo-examples apart, or remove one";
      throw InvalidArgument(msg.str());
    }
    radial_ = svd.solve(residual);
  }
}

std::vector<double> CardinalBases::weights(const std::vector<double>& p) const {
  if (static_cast<int>(p.size()) != dimension_) {
    throw InvalidArgument("shape_by_example: a point of " + std::to_string(p.size()) + " parameters, expected " +
                          std::to_string(dimension_));
  }
  for (double v : p)
    if (!std::isfinite(v)) throw InvalidArgument("shape_by_example: a non-finite parameter value");
  const int n = static_cast<int>(centres_.size());
  std::vector<double> radial(n, 0.0);
  for (int j = 0; j < n; ++j)
    if (std::isfinite(radius_[j])) radial[j] = radial_bspline(distance(p, centres_[j]) / radius_[j]);
  std::vector<double> w(num_examples_);
  for (int i = 0; i < num_examples_; ++i) {
    double v = linear_(0, i);
    for (int d = 0; d < dimension_; ++d) v += linear_(1 + d, i) * (p[d] - mean_(d));
    for (int j = 0; j < n; ++j) v += radial_(j, i) * radial[j];
    w[i] = v;
  }
  return w;
}

std::vector<WeightInterval> CardinalBases::weight_bounds(const std::vector<WeightInterval>& box) const {
  if (static_cast<int>(box.size()) != dimension_) {
    throw InvalidArgument("shape_by_example: a parameter box of " + std::to_string(box.size()) + " intervals, expected " +
                          std::to_string(dimension_));
  }
  const int n = static_cast<int>(centres_.size());
  // Each radial term b(|p - c_j| / alpha_j) over the box lies in [b(far / alpha), b(near / alpha)]: b decreases on
  // [0, 1] and is 0 beyond, and the distance from c_j over the box ranges over [near, far] (the nearest point of
  // the box is c_j clamped to it, the farthest a corner).
  std::vector<double> rlo(n, 0.0), rhi(n, 0.0);
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(radius_[j])) continue;
    double near2 = 0.0, far2 = 0.0;
    for (int d = 0; d < dimension_; ++d) {
      const double c = centres_[j][d];
      const double q = std::clamp(c, box[d].lo, box[d].hi);
      near2 += (q - c) * (q - c);
      const double f = std::max(std::abs(box[d].lo - c), std::abs(box[d].hi - c));
      far2 += f * f;
    }
    // Rounding of the distances: widen by a relative 1e-14 (outward).
    rhi[j] = radial_bspline(std::sqrt(near2) * (1.0 - 1e-14) / radius_[j]);
    rlo[j] = radial_bspline(std::sqrt(far2) * (1.0 + 1e-14) / radius_[j]);
  }
  std::vector<WeightInterval> out(num_examples_);
  for (int i = 0; i < num_examples_; ++i) {
    double lo = linear_(0, i), hi = linear_(0, i), magnitude = std::abs(linear_(0, i));
    for (int d = 0; d < dimension_; ++d) {
      const double a = linear_(1 + d, i);
      const double e0 = a * (box[d].lo - mean_(d)), e1 = a * (box[d].hi - mean_(d));
      lo += std::min(e0, e1);
      hi += std::max(e0, e1);
      magnitude += std::max(std::abs(e0), std::abs(e1));
    }
    for (int j = 0; j < n; ++j) {
      const double r = radial_(j, i);
      const double e0 = r * rlo[j], e1 = r * rhi[j];
      lo += std::min(e0, e1);
      hi += std::max(e0, e1);
      magnitude += std::max(std::abs(e0), std::abs(e1));
    }
    // The sums above round: a margin of 4 (n + D + 2) units of the largest term's size covers them.
    const double margin = 4.0 * (n + dimension_ + 2) * std::numeric_limits<double>::epsilon() * magnitude;
    out[i] = {lo - margin, hi + margin};
  }
  return out;
}

}  // namespace ffd::kernel
