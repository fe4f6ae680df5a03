// The edit report (report/edit.hpp).
#include "ffd/report/edit.hpp"

#include "ffd/report/certificate.hpp"

#include <sstream>

namespace ffd::report {
namespace {

Json optional_number(const std::optional<double>& v) { return v ? number_json(*v) : Json(nullptr); }

}  // namespace

Json edit_json(const kernel::EditResult& r, const EditOutcome& o, const kernel::DeformationStack& written) {
  Json j = report_head("lattice " + o.command, o.stack_path, o.stack_path, written.units());
  j["solid"] = path_json(o.solid_path);
  j["output"] = o.t_written && !o.output_path.empty() ? Json(o.output_path) : Json(nullptr);
  j["stage"] = r.stage;
  j["verdict"] = std::string(kernel::to_string(o.verdict));
  j["written"] = o.t_written.has_value();
  j["t_star"] = r.path.t_star;
  j["t_written"] = optional_number(o.t_written);
  j["pairs"] = o.pairs;
  j["moved"] = r.moved.size();
  j["skipped_rest_points"] = r.skipped;
  j["free_points"] = r.free.indices.size();
  j["rest_layers"] = r.free.kept;
  j["constraints"] = r.constraints;
  j["rank"] = r.rank;
  j["solvable"] = r.solvable;
  j["residual_max"] = o.residual_max;
  j["residual_max_relative"] = o.residual_max / o.diameter;
  j["change_norm"] = r.change_norm * (o.t_written ? *o.t_written : 1.0);
  j["volume_before"] = optional_number(r.volume_before);
  j["volume_after"] = o.t_written ? optional_number(o.volume_after) : optional_number(r.volume_after);
  j["volume_target"] = optional_number(r.volume_target);
  j["volume_steps"] = r.volume_steps;
  Json path;
  path["verdict"] = std::string(kernel::to_string(r.path.verdict));
  path["t_star"] = r.path.t_star;
  path["min_det_lower_bound"] = number_json(r.path.min_det_lower_bound);
  path["boxes_examined"] = r.path.boxes_examined;
  if (r.path.fold) {
    path["fold"] = {{"t", *r.path.fold_t}, {"point", vec_json(r.path.fold->point)}, {"det", number_json(r.path.fold->det)}};
  } else {
    path["fold"] = nullptr;
  }
  path["detail"] = r.path.detail;
  j["path"] = std::move(path);
  j["certificate"] = o.validity ? certificate_json(written, *o.validity, "", o.solid_path) : Json(nullptr);
  return j;
}

Json lattice_report_json(const std::string& command, const std::string& input, const std::string& output,
                         const kernel::DeformationStack& stack) {
  Json j = report_head(command, input, "", stack.units());
  j["output"] = path_json(output);
  Json stages = Json::array();
  for (std::size_t i = 0; i < stack.size(); ++i) {
    const auto* bs = dynamic_cast<const kernel::BernsteinStage*>(&stack.stage(i));
    Json s;
    s["index"] = i;
    s["type"] = std::string(stack.stage(i).type());
    if (bs) {
      const kernel::Frame& f = bs->lattice().frame();
      s["origin"] = vec_json(f.origin());
      s["axes"] = Json::array({vec_json(f.axes().col(0)), vec_json(f.axes().col(1)), vec_json(f.axes().col(2))});
      s["degree"] = bs->lattice().degree();
      s["control_points"] = bs->lattice().num_control_points();
    }
    stages.push_back(std::move(s));
  }
  j["stages"] = std::move(stages);
  return j;
}

std::string edit_text(const kernel::EditResult& r, const EditOutcome& o) {
  std::ostringstream s;
  s << "lattice " << o.command << " on stage " << r.stage << " of " << o.stack_path << ": " << r.free.indices.size()
    << " free control points";
  if (o.pairs) s << ", " << o.pairs << (o.pairs == 1 ? " pair" : " pairs");
  if (!r.moved.empty()) s << ", " << r.moved.size() << " moved";
  s << "\n";
  if (o.pairs) {
    s << "  targets: " << (r.solvable ? "solvable, hit" : "not solvable (more constraints than free coordinates, or "
                                                          "dependent ones): least squares")
      << "; largest miss " << format_double(o.residual_max) << " (" << format_double(o.residual_max / o.diameter)
      << " of the lattice diameter)\n";
  }
  s << "  change of the control points: " << format_double(r.change_norm * (o.t_written ? *o.t_written : 1.0)) << "\n";
  if (r.volume_before) {
    const double after = o.t_written && o.volume_after ? *o.volume_after : *r.volume_after;
    s << "  volume: " << format_double(*r.volume_before) << " before, " << format_double(after) << " after (target "
      << format_double(*r.volume_target) << ", " << r.volume_steps << (r.volume_steps == 1 ? " step" : " steps") << ")\n";
  }
  s << "  path: " << kernel::to_string(r.path.verdict) << ": " << r.path.detail << "\n";
  if (o.t_written) {
    s << "  wrote " << (*o.t_written == 1.0 ? std::string("the whole move") : "t* = " + format_double(*o.t_written) + " of the move")
      << (o.output_path.empty() ? std::string(" to stdout") : " to " + o.output_path) << "; certificate: "
      << kernel::to_string(o.verdict) << "\n";
  } else {
    s << "  nothing written: " << kernel::to_string(o.verdict) << "\n";
  }
  return s.str();
}

}  // namespace ffd::report
