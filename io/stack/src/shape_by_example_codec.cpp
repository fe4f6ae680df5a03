// The "shape_by_example" stage of a stack file (docs/stack-format.md "shape_by_example"): the frame and degree as for
// "bernstein", `parameters` (the names of the parameter space's axes), `examples` (each `at` a point of that space
// and a net as `displacements` or `control_points`; an example may repeat `origin`, `axes` and `degree`, which must
// then be the stage's), the optional `pseudo_examples` (`at` and one weight per example), `at` and the optional
// `parameter_box` that `ffd check` certifies as a whole. Written with each example's `control_points`.
#include "lattice_fields.hpp"

#include "ffd/kernel/stages/shape_by_example/shape_by_example.hpp"

#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace ffd::io::detail {
namespace {

using kernel::Vec3;

// An example's own origin/axes/degree, when given, must be the stage's: every example is a lattice of one frame.
void check_same_frame(const json& example, const std::string& path, const kernel::Frame& frame,
                      const kernel::Degree& degree, const StackFields& fields) {
  if (!example.contains("origin") && !example.contains("axes") && !example.contains("degree")) return;
  const bool has_all = example.contains("origin") && example.contains("axes") && example.contains("degree");
  if (!has_all) {
    fields.fail(example, path + " gives only part of a frame (origin, axes and degree go together; or leave all three "
                                "out: the example is then a lattice of the stage's frame)");
  }
  const kernel::Frame own = read_frame(example, path, fields);
  const kernel::Degree own_degree = read_degree(example, path, fields);
  if (own_degree != degree) {
    fields.fail(example.at("degree"), path + ".degree differs from the stage's degree (every example is a lattice of "
                                             "the same frame and degree)");
  }
  const double scale = frame.axes().norm() + frame.origin().norm();
  if ((own.origin() - frame.origin()).norm() > 1e-12 * scale) {
    fields.fail(example.at("origin"), path + ".origin differs from the stage's origin (every example is a lattice of "
                                             "the same frame and degree)");
  }
  if ((own.axes() - frame.axes()).norm() > 1e-12 * scale) {
    fields.fail(example.at("axes"), path + ".axes differ from the stage's axes (every example is a lattice of the "
                                           "same frame and degree)");
  }
}

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "origin", "axes", "degree", "parameters", "examples",
                                  "pseudo_examples", "at", "parameter_box"});
  std::string name;
  if (stage.contains("name")) name = fields.string(stage.at("name"), child_path(path, "name"));
  const kernel::Frame frame = read_frame(stage, path, fields);
  const kernel::Degree degree = read_degree(stage, path, fields);

  const std::string params_path = child_path(path, "parameters");
  const json& params_json =
      fields.require(stage, path, "parameters", " (the names of the parameter space's axes, e.g. [\"bend\"])");
  if (!params_json.is_array() || params_json.empty()) {
    fields.fail(params_json, params_path + " must be a non-empty array of names, not " +
                                 (params_json.is_array() ? std::string("an empty array") : type_name(params_json)));
  }
  std::vector<std::string> parameters;
  std::set<std::string> seen;
  for (std::size_t d = 0; d < params_json.size(); ++d) {
    const std::string p = fields.string(params_json[d], child_path(params_path, d));
    if (p.empty()) fields.fail(params_json[d], child_path(params_path, d) + " is an empty name");
    if (!seen.insert(p).second) fields.fail(params_json[d], child_path(params_path, d) + " repeats the name \"" + p + "\"");
    parameters.push_back(p);
  }
  const std::size_t dim = parameters.size();

  const std::string examples_path = child_path(path, "examples");
  const json& examples_json = fields.require(
      stage, path, "examples", " (the example lattices: [{\"at\": [...], \"displacements\": [...]}, ...])");
  if (!examples_json.is_array() || examples_json.empty()) {
    fields.fail(examples_json, examples_path + " must be a non-empty array of example objects, not " +
                                   (examples_json.is_array() ? std::string("an empty array") : type_name(examples_json)));
  }
  std::vector<kernel::ShapeExample> examples;
  for (std::size_t e = 0; e < examples_json.size(); ++e) {
    const json& ex = examples_json[e];
    const std::string ex_path = child_path(examples_path, e);
    if (!ex.is_object()) {
      fields.fail(ex, ex_path + " must be an object {\"at\": [...], \"displacements\": [...]}, not " + type_name(ex));
    }
    fields.allow_only(ex, ex_path, {"name", "at", "displacements", "control_points", "origin", "axes", "degree"});
    check_same_frame(ex, ex_path, frame, degree, fields);
    kernel::ShapeExample se;
    if (ex.contains("name")) se.name = fields.string(ex.at("name"), child_path(ex_path, "name"));
    se.at = read_numbers(fields.require(ex, ex_path, "at", " (the example's point of the parameter space)"),
                         child_path(ex_path, "at"), dim, "parameter", fields);
    se.control_points = read_control_net(ex, ex_path, frame, degree, fields, " (the example's lattice)");
    examples.push_back(std::move(se));
  }

  std::vector<kernel::PseudoExample> pseudo;
  if (stage.contains("pseudo_examples")) {
    const std::string pseudo_path = child_path(path, "pseudo_examples");
    const json& pj = stage.at("pseudo_examples");
    if (!pj.is_array()) fields.fail(pj, pseudo_path + " must be an array of {\"at\", \"weights\"} objects, not " + type_name(pj));
    for (std::size_t k = 0; k < pj.size(); ++k) {
      const json& ps = pj[k];
      const std::string ps_path = child_path(pseudo_path, k);
      if (!ps.is_object()) fields.fail(ps, ps_path + " must be an object {\"at\": [...], \"weights\": [...]}, not " + type_name(ps));
      fields.allow_only(ps, ps_path, {"at", "weights"});
      kernel::PseudoExample pe;
      pe.at = read_numbers(fields.require(ps, ps_path, "at", " (the pseudo-example's point of the parameter space)"),
                           child_path(ps_path, "at"), dim, "parameter", fields);
      pe.weights = read_numbers(fields.require(ps, ps_path, "weights", " (the bases' values there, one per example)"),
                                child_path(ps_path, "weights"), examples.size(), "example", fields);
      pseudo.push_back(std::move(pe));
    }
  }

  std::vector<double> at = read_numbers(fields.require(stage, path, "at", " (the stage's point of the parameter space)"),
                                        child_path(path, "at"), dim, "parameter", fields);
  std::optional<std::vector<kernel::WeightInterval>> box;
  if (stage.contains("parameter_box")) {
    box = read_intervals(stage.at("parameter_box"), child_path(path, "parameter_box"), dim, "parameter", fields);
  }

  try {
    return std::make_unique<kernel::ShapeByExampleStage>(frame, degree, std::move(parameters), std::move(examples),
                                                         std::move(pseudo), std::move(at), std::move(box),
                                                         std::move(name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel refuses after the checks above: examples or pseudo-examples at the same point, pseudo weights
    // not summing to 1, a singular radial system, a net that overflows. Its message names the entry.
    std::string what = e.what();
    const std::string prefix = "shape_by_example: ";
    if (what.compare(0, prefix.size(), prefix) == 0) what = what.substr(prefix.size());
    const bool about_pseudo = what.find("pseudo-example") != std::string::npos && stage.contains("pseudo_examples");
    fields.fail(about_pseudo ? stage.at("pseudo_examples") : examples_json, path + ": " + what);
  }
}

std::string write(const kernel::Stage& stage) {
  const auto* sbe = dynamic_cast<const kernel::ShapeByExampleStage*>(&stage);
  if (sbe == nullptr) {
    throw kernel::InvalidArgument("the shape_by_example stack codec was given a stage of type \"" +
                                  std::string(stage.type()) + "\" that is not a kernel::ShapeByExampleStage");
  }
  std::string out = "    {\n      \"type\": \"shape_by_example\",\n";
  if (!stage.name().empty()) out += "      \"name\": " + quoted(stage.name()) + ",\n";
  append_frame_and_degree(out, sbe->frame(), sbe->degree());
  out += "      \"parameters\": [";
  for (std::size_t d = 0; d < sbe->parameters().size(); ++d) out += (d ? ", " : "") + quoted(sbe->parameters()[d]);
  out += "],\n      \"examples\": [";
  const std::vector<kernel::ShapeExample>& examples = sbe->examples();
  for (std::size_t e = 0; e < examples.size(); ++e) {
    out += e == 0 ? "\n        {" : ",\n        {";
    if (!examples[e].name.empty()) out += "\"name\": " + quoted(examples[e].name) + ", ";
    out += "\"at\": ";
    append_numbers(out, examples[e].at);
    out += ", \"control_points\": ";
    append_net(out, examples[e].control_points, "            ");
    out += "}";
  }
  out += "\n      ]";
  if (!sbe->pseudo_examples().empty()) {
    out += ",\n      \"pseudo_examples\": [";
    for (std::size_t k = 0; k < sbe->pseudo_examples().size(); ++k) {
      out += k == 0 ? "\n        {\"at\": " : ",\n        {\"at\": ";
      append_numbers(out, sbe->pseudo_examples()[k].at);
      out += ", \"weights\": ";
      append_numbers(out, sbe->pseudo_examples()[k].weights);
      out += "}";
    }
    out += "\n      ]";
  }
  out += ",\n      \"at\": ";
  append_numbers(out, sbe->at());
  if (sbe->parameter_box()) {
    out += ",\n      \"parameter_box\": ";
    append_intervals(out, *sbe->parameter_box());
  }
  out += "\n    }";
  return out;
}

}  // namespace

StageCodec shape_by_example_codec() { return {"shape_by_example", read, write}; }

}  // namespace ffd::io::detail
