// The shape_by_example stage (shape_by_example.hpp): forming the lattice at a point of the parameter space, and the
// certificate over a box of parameters (docs/certificates.md "Parameter boxes").
#include "ffd/kernel/stages/shape_by_example/shape_by_example.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

namespace ffd::kernel {
namespace {

std::string point_string(const std::vector<double>& p) {
  std::ostringstream out;
  out.precision(6);
  out << "(";
  for (std::size_t k = 0; k < p.size(); ++k) out << (k ? ", " : "") << p[k];
  out << ")";
  return out.str();
}

std::string box_string(const std::vector<WeightInterval>& box) {
  std::ostringstream out;
  out.precision(6);
  for (std::size_t k = 0; k < box.size(); ++k) out << (k ? " x " : "") << "[" << box[k].lo << ", " << box[k].hi << "]";
  return out.str();
}

void checked_examples(const Frame& frame, const Degree& degree, const std::vector<std::string>& parameters,
                      const std::vector<ShapeExample>& examples) {
  if (parameters.empty()) throw InvalidArgument("shape_by_example: no parameters (name at least one, e.g. [\"bend\"])");
  std::set<std::string> seen;
  for (std::size_t d = 0; d < parameters.size(); ++d) {
    if (parameters[d].empty()) throw InvalidArgument("shape_by_example: parameter " + std::to_string(d) + " has an empty name");
    if (!seen.insert(parameters[d]).second) {
      throw InvalidArgument("shape_by_example: parameter \"" + parameters[d] + "\" is named twice");
    }
  }
  if (examples.empty()) throw InvalidArgument("shape_by_example: no examples (give at least one)");
  const std::size_t n = static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1);
  for (std::size_t e = 0; e < examples.size(); ++e) {
    if (examples[e].at.size() != parameters.size()) {
      throw InvalidArgument("shape_by_example: example " + std::to_string(e) + " is at a point of " +
                            std::to_string(examples[e].at.size()) + " parameters, expected " +
                            std::to_string(parameters.size()));
    }
    if (examples[e].control_points.size() != n) {
      throw InvalidArgument("shape_by_example: example " + std::to_string(e) + " has " +
                            std::to_string(examples[e].control_points.size()) + " control points, expected " +
                            std::to_string(n));
    }
    for (std::size_t p = 0; p < n; ++p)
      if (!examples[e].control_points[p].allFinite()) {
        throw InvalidArgument("shape_by_example: example " + std::to_string(e) + ": control point " + std::to_string(p) +
                              " is not finite");
      }
  }
  (void)frame;
}

std::vector<std::vector<double>> example_points(const std::vector<ShapeExample>& examples) {
  std::vector<std::vector<double>> out;
  for (const ShapeExample& e : examples) out.push_back(e.at);
  return out;
}

std::vector<BlendShape> differences_of(const std::vector<ShapeExample>& examples) {
  std::vector<BlendShape> out;
  for (std::size_t e = 1; e < examples.size(); ++e) {
    BlendShape s;
    s.name = examples[e].name;
    s.displacements.resize(examples[e].control_points.size());
    for (std::size_t p = 0; p < s.displacements.size(); ++p)
      s.displacements[p] = examples[e].control_points[p] - examples[0].control_points[p];
    out.push_back(std::move(s));
  }
  return out;
}

void check_box(const std::vector<WeightInterval>& box, std::size_t dimension) {
  if (box.size() != dimension) {
    throw InvalidArgument("shape_by_example: the parameter box has " + std::to_string(box.size()) + " intervals for " +
                          std::to_string(dimension) + " parameters (one interval per parameter)");
  }
  for (std::size_t d = 0; d < box.size(); ++d) {
    if (!std::isfinite(box[d].lo) || !std::isfinite(box[d].hi)) {
      throw InvalidArgument("shape_by_example: parameter box interval " + std::to_string(d) + " is not finite");
    }
    if (box[d].lo > box[d].hi) {
      std::ostringstream msg;
      msg << "shape_by_example: parameter box interval " << d << " has lo " << box[d].lo << " > hi " << box[d].hi;
      throw InvalidArgument(msg.str());
    }
  }
}

}  // namespace

// Everything the stage holds, computed before the posed lattice it is (the base class) is built from it.
struct ShapeByExampleStage::Parts {
  std::vector<std::string> parameters;
  std::vector<ShapeExample> examples;
  std::vector<PseudoExample> pseudo;
  std::vector<double> at;
  std::optional<std::vector<WeightInterval>> parameter_box;
  std::string name;
  CardinalBases bases;
  BernsteinLattice first;
  std::vector<BlendShape> differences;
  std::vector<double> weights;
  bool local_all;
};

ShapeByExampleStage::ShapeByExampleStage(Frame frame, Degree degree, std::vector<std::string> parameters,
                                         std::vector<ShapeExample> examples, std::vector<PseudoExample> pseudo,
                                         std::vector<double> at, std::optional<std::vector<WeightInterval>> parameter_box,
                                         std::string name)
    : ShapeByExampleStage([&] {
        checked_examples(frame, degree, parameters, examples);
        if (parameter_box) check_box(*parameter_box, parameters.size());
        CardinalBases bases(example_points(examples), pseudo);
        std::vector<double> weights = bases.weights(at);
        BernsteinLattice first(frame, degree, examples[0].control_points);
        std::vector<BlendShape> differences = differences_of(examples);
        std::array<int, 6> layers{1 << 20, 1 << 20, 1 << 20, 1 << 20, 1 << 20, 1 << 20};
        for (const ShapeExample& e : examples) {
          const RestLayers r = BernsteinLattice(frame, degree, e.control_points).rest_layers();
          for (int f = 0; f < 6; ++f) layers[f] = std::min(layers[f], r.layers[f]);
        }
        const bool local_all = std::all_of(layers.begin(), layers.end(), [](int l) { return l >= 1; });
        return Parts{std::move(parameters), std::move(examples), std::move(pseudo),     std::move(at),
                     std::move(parameter_box), std::move(name), std::move(bases),      std::move(first),
                     std::move(differences),  std::move(weights), local_all};
      }()) {}

namespace {

// P_0 + sum_{i>=1} w_i (P_i - P_0).
BernsteinLattice blend_of(const BernsteinLattice& first, const std::vector<BlendShape>& differences,
                          const std::vector<double>& w) {
  if (w.size() != differences.size() + 1) {
    throw InvalidArgument("shape_by_example: " + std::to_string(w.size()) + " weights for " +
                          std::to_string(differences.size() + 1) + " examples");
  }
  std::vector<Vec3> points = first.control_points();
  for (std::size_t e = 1; e < w.size(); ++e) {
    if (w[e] == 0.0) continue;
    const std::vector<Vec3>& d = differences[e - 1].displacements;
    for (std::size_t p = 0; p < points.size(); ++p) points[p] += w[e] * d[p];
  }
  return BernsteinLattice(first.frame(), first.degree(), std::move(points));
}

}  // namespace

ShapeByExampleStage::ShapeByExampleStage(Parts parts)
    : PosedLatticeStage(BernsteinStage(blend_of(parts.first, parts.differences, parts.weights), std::move(parts.name))),
      parameters_(std::move(parts.parameters)),
      examples_(std::move(parts.examples)),
      pseudo_(std::move(parts.pseudo)),
      at_(std::move(parts.at)),
      parameter_box_(std::move(parts.parameter_box)),
      bases_(std::move(parts.bases)),
      first_(std::move(parts.first)),
      differences_(std::move(parts.differences)),
      local_all_(parts.local_all),
      weights_(std::move(parts.weights)) {}

BernsteinLattice ShapeByExampleStage::lattice_of_weights(const std::vector<double>& w) const {
  return blend_of(first_, differences_, w);
}

BernsteinLattice ShapeByExampleStage::lattice_at(const std::vector<double>& p) const {
  return lattice_of_weights(bases_.weights(p));
}

void ShapeByExampleStage::set_at(std::vector<double> p) {
  std::vector<double> w = bases_.weights(p);
  set_posed(lattice_of_weights(w));
  weights_ = std::move(w);
  at_ = std::move(p);
}

ParameterBoxCertificate certify_parameter_box(const ShapeByExampleStage& stage, const std::vector<WeightInterval>& box,
                                              const CertifyOptions& options) {
  check_box(box, stage.parameters().size());
  ParameterBoxCertificate out;
  const std::size_t n_examples = stage.examples().size();
  if (n_examples > static_cast<std::size_t>(kMaxParameterBoxExamples)) {
    out.failed_box = box;
    out.detail = "the parameter-box certificate takes at most " + std::to_string(kMaxParameterBoxExamples) +
                 " examples; this stage has " + std::to_string(n_examples);
    return out;
  }
  // Depth-first over sub-boxes of p, the lower end first; each is handed to the weight-box certificate with the
  // bounds of w_1..w_{N-1} over it.
  struct Item {
    std::vector<WeightInterval> box;
    int depth;
  };
  std::vector<Item> work{{box, 0}};
  const int max_depth = std::min(options.max_depth, 16);
  double lower = std::numeric_limits<double>::infinity();
  double volume_done = 0.0;  // fraction of the box decided, for progress
  while (!work.empty()) {
    Item item = std::move(work.back());
    work.pop_back();
    ++out.parameter_boxes;

    WeightBoxCertificate sub;
    if (n_examples == 1) {
      // One example: the lattice is P_0 for every p.
      sub = certify_weight_box(stage.first_example(), {}, {}, options);
    } else {
      const std::vector<WeightInterval> w = stage.bases().weight_bounds(item.box);
      CertifyOptions o = options;
      o.progress = nullptr;
      o.max_boxes = std::max<long>(1, options.max_boxes - out.boxes_examined);
      sub = certify_weight_box(stage.first_example(), stage.differences(),
                               std::vector<WeightInterval>(w.begin() + 1, w.end()), o);
    }
    out.boxes_examined += sub.boxes_examined;
    if (sub.verdict == Verdict::Valid) {
      lower = std::min(lower, sub.min_det_lower_bound);
      volume_done += std::pow(0.5, item.depth);
      if (options.progress && !options.progress(std::min(1.0, volume_done))) throw Cancelled();
      continue;
    }
    // A fold of the weight box may lie at weights no p of the sub-box reaches: look for one on the curve, at the
    // sub-box's centre and corners, at the point where the weight box folded.
    if (sub.verdict == Verdict::Fold && sub.fold) {
      std::vector<std::vector<double>> candidates(1);
      for (const WeightInterval& iv : item.box) candidates[0].push_back(0.5 * (iv.lo + iv.hi));
      const std::size_t dim = item.box.size();
      if (dim <= 4) {
        for (std::size_t c = 0; c < (std::size_t{1} << dim); ++c) {
          std::vector<double> p(dim);
          for (std::size_t d = 0; d < dim; ++d) p[d] = (c >> d & 1) ? item.box[d].hi : item.box[d].lo;
          candidates.push_back(std::move(p));
        }
      }
      for (const std::vector<double>& p : candidates) {
        const BernsteinLattice lattice = stage.lattice_at(p);
        const double det = lattice.jacobian(sub.fold->point).determinant();
        if (det <= 0.0) {
          out.verdict = Verdict::Fold;
          out.fold_at = p;
          out.fold = Fold{sub.fold->point, det};
          out.failed_box = item.box;
          std::ostringstream why;
          why << "det J = " << det << " <= 0 at " << point_string(p) << " of the parameter box " << box_string(box)
              << " (sub-box " << box_string(item.box) << ")";
          out.detail = why.str();
          return out;
        }
      }
    }
    // Each parameter sub-box is a whole weight-box certificate (up to 8^4 mixed determinants at its root), so their
    // number is bounded as well as the weight boxes'.
    constexpr long kMaxParameterBoxes = 512;
    const bool budget = out.boxes_examined < options.max_boxes && out.parameter_boxes < kMaxParameterBoxes;
    if (item.depth >= max_depth || !budget || n_examples == 1) {
      out.verdict = Verdict::Undecided;
      out.failed_box = item.box;
      std::ostringstream why;
      why << "not decided on the parameter sub-box " << box_string(item.box) << " of " << box_string(box) << " ("
          << (budget ? "the halving depth ran out" : "the box budget ran out") << "; weight box: " << sub.detail << ")";
      out.detail = why.str();
      return out;
    }
    // Halve the widest parameter; the upper half goes on the stack first so the lower one is examined first.
    std::size_t widest = 0;
    for (std::size_t d = 1; d < item.box.size(); ++d)
      if (item.box[d].hi - item.box[d].lo > item.box[widest].hi - item.box[widest].lo) widest = d;
    const double mid = 0.5 * (item.box[widest].lo + item.box[widest].hi);
    Item lo{item.box, item.depth + 1}, hi{item.box, item.depth + 1};
    lo.box[widest].hi = mid;
    hi.box[widest].lo = mid;
    work.push_back(std::move(hi));
    work.push_back(std::move(lo));
  }
  out.verdict = Verdict::Valid;
  out.min_det_lower_bound = lower;
  std::ostringstream why;
  why.precision(6);
  why << "det J >= " << lower << " > 0 for every p in " << box_string(box) << " (" << out.parameter_boxes
      << " parameter sub-boxes)";
  out.detail = why.str();
  return out;
}

ValidityReport ShapeByExampleStage::certify(const CertifyOptions& options) const {
  const std::string where = "the lattice at " + point_string(at_) + " (weights " + point_string(weights_) + ")";
  if (!parameter_box_) {
    ValidityReport rep = posed().certify(options);
    rep.detail = where + (rep.detail.empty() ? "" : ": " + rep.detail);
    return rep;
  }
  // Half of the progress each: the posed lattice, then the parameter box.
  ValidityReport rep = posed().certify(half_of(options, 0));
  const ParameterBoxCertificate box = certify_parameter_box(*this, *parameter_box_, half_of(options, 1));
  bool at_inside = true;
  for (std::size_t d = 0; d < at_.size(); ++d)
    if (at_[d] < (*parameter_box_)[d].lo || at_[d] > (*parameter_box_)[d].hi) at_inside = false;
  return combine_family_certificate(
      std::move(rep), {box.verdict, box.min_det_lower_bound, box.fold, box.boxes_examined, box.detail}, at_inside,
      local_all_,
      {"parameter_box", "parameter box", where,
       "; every example keeps a rest layer on every face, so the lattice of every p in the box is injective",
       "; an example moves a boundary face, so injectivity is proven at `at` only (by the lattice certificate), not "
       "for every p in the box"});
}

}  // namespace ffd::kernel
