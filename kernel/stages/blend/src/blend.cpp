// The blend stage (blend.hpp): forming P(w), the locality of every pose, and the certificate that combines the
// posed lattice's with the weight box's (docs/certificates.md "Blend weight boxes").
#include "checks.hpp"

#include "ffd/kernel/stages/blend/blend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <utility>

namespace ffd::kernel {

namespace detail {

void check_blend_shapes(const BernsteinLattice& base, const std::vector<BlendShape>& shapes) {
  const std::size_t n = static_cast<std::size_t>(base.num_control_points());
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const std::vector<Vec3>& d = shapes[k].displacements;
    if (d.size() != n) {
      throw InvalidArgument("blend shape " + std::to_string(k) + " has " + std::to_string(d.size()) +
                            " displacements, expected " + std::to_string(n) + " (one per control point)");
    }
    for (std::size_t p = 0; p < n; ++p)
      if (!d[p].allFinite()) {
        throw InvalidArgument("blend shape " + std::to_string(k) + ": displacement " + std::to_string(p) +
                              " is not finite");
      }
  }
}

void check_weights(const std::vector<double>& w, std::size_t shapes) {
  if (w.size() != shapes) {
    throw InvalidArgument("blend: " + std::to_string(w.size()) + " weights for " + std::to_string(shapes) +
                          " shapes (one weight per shape)");
  }
  for (std::size_t k = 0; k < w.size(); ++k)
    if (!std::isfinite(w[k])) throw InvalidArgument("blend: weight " + std::to_string(k) + " is not finite");
}

void check_weight_box(const std::vector<WeightInterval>& box, std::size_t shapes) {
  if (box.size() != shapes) {
    throw InvalidArgument("blend: the weight box has " + std::to_string(box.size()) + " intervals for " +
                          std::to_string(shapes) + " shapes (one interval per shape)");
  }
  for (std::size_t k = 0; k < box.size(); ++k) {
    if (!std::isfinite(box[k].lo) || !std::isfinite(box[k].hi)) {
      throw InvalidArgument("blend: weight box interval " + std::to_string(k) + " is not finite");
    }
    if (box[k].lo > box[k].hi) {
      std::ostringstream msg;
      msg << "blend: weight box interval " << k << " has lo " << box[k].lo << " > hi " << box[k].hi;
      throw InvalidArgument(msg.str());
    }
  }
}

}  // namespace detail

namespace {

// P(w) = P_base + sum_k w_k dP_k, formed on the calling thread.
BernsteinLattice pose(const BernsteinLattice& base, const std::vector<BlendShape>& shapes, const std::vector<double>& w) {
  std::vector<Vec3> points = base.control_points();
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    if (w[k] == 0.0) continue;
    const std::vector<Vec3>& d = shapes[k].displacements;
    for (std::size_t p = 0; p < points.size(); ++p) points[p] += w[k] * d[p];
  }
  return BernsteinLattice(base.frame(), base.degree(), std::move(points));
}

// Local for every pose: on each face the base keeps a rest layer and every shape leaves that layer where it is, so
// the face stays at rest whatever the weights (the faces' rest layers of P(w) are then at least one).
bool local_for_all(const BernsteinLattice& base, const std::vector<BlendShape>& shapes) {
  std::array<int, 6> layers = base.rest_layers().layers;
  for (const BlendShape& s : shapes) {
    std::vector<Vec3> points(s.displacements.size());
    BernsteinLattice rest(base.frame(), base.degree());
    for (std::size_t p = 0; p < points.size(); ++p) points[p] = rest.control_points()[p] + s.displacements[p];
    const RestLayers r = BernsteinLattice(base.frame(), base.degree(), std::move(points)).rest_layers();
    for (int f = 0; f < 6; ++f) layers[f] = std::min(layers[f], r.layers[f]);
  }
  return std::all_of(layers.begin(), layers.end(), [](int l) { return l >= 1; });
}

std::string weights_string(const std::vector<double>& w) {
  std::ostringstream out;
  out.precision(6);
  out << "(";
  for (std::size_t k = 0; k < w.size(); ++k) out << (k ? ", " : "") << w[k];
  out << ")";
  return out.str();
}

}  // namespace

BlendStage::BlendStage(BernsteinLattice base, std::vector<BlendShape> shapes, std::vector<double> weights,
                       std::optional<std::vector<WeightInterval>> weight_box, std::string name)
    : PosedLatticeStage(BernsteinStage((detail::check_blend_shapes(base, shapes), detail::check_weights(weights, shapes.size()),
                                        pose(base, shapes, weights)),
                                       std::move(name))),
      base_(std::move(base)),
      shapes_(std::move(shapes)),
      weights_(std::move(weights)),
      weight_box_(std::move(weight_box)) {
  if (weight_box_) detail::check_weight_box(*weight_box_, shapes_.size());
  local_all_ = local_for_all(base_, shapes_);
}

BernsteinLattice BlendStage::lattice_at(const std::vector<double>& w) const {
  detail::check_weights(w, shapes_.size());
  return pose(base_, shapes_, w);
}

void BlendStage::set_weights(std::vector<double> w) {
  set_posed(lattice_at(w));
  weights_ = std::move(w);
}

ValidityReport BlendStage::certify(const CertifyOptions& options) const {
  const std::string pose = "the lattice at weights " + weights_string(weights_);
  if (!weight_box_) {
    ValidityReport rep = posed().certify(options);
    rep.detail = pose + (rep.detail.empty() ? "" : ": " + rep.detail);
    return rep;
  }
  // Half of the progress each: the posed lattice, then the weight box.
  ValidityReport rep = posed().certify(half_of(options, 0));
  const WeightBoxCertificate box = certify_weight_box(base_, shapes_, *weight_box_, half_of(options, 1));
  bool weights_inside = true;
  for (std::size_t k = 0; k < weights_.size(); ++k)
    if (weights_[k] < (*weight_box_)[k].lo || weights_[k] > (*weight_box_)[k].hi) weights_inside = false;
  return combine_family_certificate(
      std::move(rep), {box.verdict, box.min_det_lower_bound, box.fold, box.boxes_examined, box.detail}, weights_inside,
      local_all_,
      {"blend_weight_box", "weight box", pose,
       "; every pose keeps a rest layer on every face, so every pose in the box is injective",
       "; the blend moves a boundary face, so injectivity is proven at the weights only (by the lattice certificate), "
       "not for every pose in the box"});
}

}  // namespace ffd::kernel
