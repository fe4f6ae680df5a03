#include "report/certificate.hpp"

#include "common.hpp"

#include <sstream>

namespace ffd::cli {

Json certificate_json(const kernel::DeformationStack& stack, const solids::SolidValidity& v,
                      const std::string& stack_path, const std::string& solid_path) {
  const auto& fits = v.fits;
  Json out;
  out["verdict"] = std::string(kernel::to_string(v.verdict));
  if (!stack_path.empty()) out["stack"] = stack_path;
  if (!solid_path.empty()) out["solid"] = solid_path;
  Json stages = Json::array();
  for (std::size_t i = 0; i < v.certificate.stages.size(); ++i) {
    const kernel::ValidityReport& r = v.certificate.stages[i];
    const kernel::Stage& st = stack.stage(i);
    Json s;
    s["index"] = i;
    s["name"] = st.name();
    s["type"] = std::string(st.type());
    s["global"] = st.is_global();
    s["verdict"] = std::string(kernel::to_string(v.verdicts[i]));
    s["certificate_verdict"] = std::string(kernel::to_string(r.verdict));
    s["min_det_lower_bound"] = number_json(r.min_det_lower_bound);
    s["min_det_found"] = number_json(r.min_det_found);
    Json folds = Json::array();
    for (const kernel::Fold& f : r.folds) folds.push_back({{"point", vec_json(f.point)}, {"det", number_json(f.det)}});
    s["folds"] = folds;
    s["rule"] = r.rule;
    s["detail"] = r.detail;
    s["jacobian_positive"] = r.jacobian_positive;
    s["injective"] = r.injective;
    s["boxes_examined"] = r.boxes_examined;
    if (r.patch_pairs_examined > 0) {
      s["boundary_embedding"] = {{"patches_examined", r.patches_examined},
                                 {"patch_pairs_examined", r.patch_pairs_examined},
                                 {"seconds", r.injectivity_seconds}};
    }
    if (r.injectivity_witness)
      s["injectivity_witness"] = {vec_json(r.injectivity_witness->first), vec_json(r.injectivity_witness->second)};
    if (i < fits.size()) {
      Json fit;
      fit["fits"] = fits[i].fits;
      if (!fits[i].fits) {
        fit["undecided"] = fits[i].undecided;
        fit["witness"] = vec_json(fits[i].witness);
        fit["reason"] = solids::describe_misfit(fits[i]);
      }
      fit["margin"] = number_json(fits[i].margin);  // nearest approach of the image to the box's faces
      s["solid_fit"] = fit;
    }
    stages.push_back(s);
  }
  out["stages"] = stages;
  return out;
}

std::string certificate_text(const kernel::DeformationStack& stack, const solids::SolidValidity& v,
                             const std::string& stack_path, const std::string& solid_path) {
  std::ostringstream o;
  o << (stack_path.empty() ? "stack" : stack_path) << ": " << kernel::to_string(v.verdict) << " (" << stack.size()
    << (stack.size() == 1 ? " stage" : " stages") << (solid_path.empty() ? std::string() : ", solid " + solid_path) << ")\n";
  for (std::size_t i = 0; i < v.certificate.stages.size(); ++i) {
    const kernel::ValidityReport& r = v.certificate.stages[i];
    const kernel::Stage& st = stack.stage(i);
    o << "  stage " << i;
    if (!st.name().empty()) o << " \"" << st.name() << "\"";
    o << " (" << st.type() << ", " << (st.is_global() ? "global" : "local") << "): " << kernel::to_string(v.verdicts[i]) << "\n";
    o << "    det J >= " << (std::isfinite(r.min_det_lower_bound) ? format_double(r.min_det_lower_bound) : "(no bound proven)")
      << ", smallest det J seen " << (std::isfinite(r.min_det_found) ? format_double(r.min_det_found) : "(none)") << "\n";
    o << "    rule: " << (r.rule.empty() ? "(none)" : r.rule) << "; injective: " << (r.injective ? "yes" : "not proven") << "\n";
    if (!r.detail.empty()) o << "    " << r.detail << "\n";
    for (const kernel::Fold& f : r.folds) o << "    fold at " << point_text(f.point) << ": det J = " << format_double(f.det) << "\n";
    if (r.injectivity_witness) {
      o << "    two points with the same image: " << point_text(r.injectivity_witness->first) << " and "
        << point_text(r.injectivity_witness->second) << "\n";
    }
    if (i < v.fits.size() && v.fits[i].global) {
      o << "    solid " << (v.fits[i].fits ? "lies strictly inside the box" : "does not fit: " + solids::describe_misfit(v.fits[i]))
        << "\n";
    }
  }
  return o.str();
}

}  // namespace ffd::cli
