#include "ffd/report/certificate.hpp"


#include "ffd/kernel/stages/bernstein/edit.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include <sstream>

namespace ffd::report {
namespace {

// Where a fold is, for people who must fix it: its place in the stage's input space (where the solid is before
// this stage) and in its output space, and for a lattice the free control points nearest to it (by rest position).
struct FoldPlace {
  kernel::Vec3 input, output;
  std::vector<std::pair<int, std::array<int, 3>>> nearest;  // index, (i, j, k)
};

FoldPlace place_of(const kernel::Stage& st, const kernel::Fold& f) {
  FoldPlace p{f.point, st.map(f.point), {}};
  if (const auto* bs = dynamic_cast<const kernel::BernsteinStage*>(&st)) {
    const kernel::BernsteinLattice& L = bs->lattice();
    const kernel::Degree& d = L.degree();
    std::vector<std::pair<double, int>> by_distance;
    std::vector<int> free;
    try {
      free = kernel::free_control_points(L).indices;
    } catch (const kernel::InvalidArgument&) {  // none free: nothing to point at
    }
    for (int idx : free) {
      const int k = idx % (d[2] + 1), j = (idx / (d[2] + 1)) % (d[1] + 1), i = idx / ((d[2] + 1) * (d[1] + 1));
      by_distance.push_back({(L.rest_position(i, j, k) - f.point).norm(), idx});
    }
    std::sort(by_distance.begin(), by_distance.end());
    for (std::size_t q = 0; q < by_distance.size() && q < 3; ++q) {
      const int idx = by_distance[q].second;
      const int k = idx % (d[2] + 1), j = (idx / (d[2] + 1)) % (d[1] + 1), i = idx / ((d[2] + 1) * (d[1] + 1));
      p.nearest.push_back({idx, {i, j, k}});
    }
  }
  return p;
}

// What to try when a stage is undecided (empty otherwise).
std::string next_step(const kernel::Stage& st, const kernel::ValidityReport& r, kernel::Verdict v) {
  if (v != kernel::Verdict::Undecided) return {};
  if (st.needs_solid()) return "its certificate depends on where the solid is: give --solid SOLID";
  if (!r.jacobian_positive)
    return "det J > 0 was not proven within the budget: try --effort 4 (more sub-boxes, deeper), or a smaller edit near "
           "the smallest det J";
  return "injectivity was not proven within the budget: try --effort 4; a local lattice (rest layers on every face) is "
         "always decided once det J > 0";
}

}  // namespace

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
    for (const kernel::Fold& f : r.folds) {
      const FoldPlace p = place_of(st, f);
      Json near = Json::array();
      for (const auto& [idx, ijk] : p.nearest) near.push_back({{"index", idx}, {"ijk", ijk}});
      folds.push_back({{"point", vec_json(f.point)}, {"det", number_json(f.det)}, {"deformed_point", vec_json(p.output)},
                       {"nearest_free_control_points", near}});
    }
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
    const std::string next = next_step(st, r, v.verdicts[i]);
    s["next"] = next.empty() ? Json(nullptr) : Json(next);
    if (i >= fits.size() && st.is_global()) s["solid_fit"] = {{"checked", false}};
    if (i < fits.size()) {
      Json fit;
      fit["checked"] = true;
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
    for (const kernel::Fold& f : r.folds) {
      const FoldPlace p = place_of(st, f);
      o << "    fold at " << point_text(p.input) << " (before this stage; " << point_text(p.output)
        << " after it): det J = " << format_double(f.det) << "\n";
      if (!p.nearest.empty()) {
        o << "      nearest free control points:";
        for (const auto& [idx, ijk] : p.nearest)
          o << " " << idx << " (" << ijk[0] << " " << ijk[1] << " " << ijk[2] << ")";
        o << "\n";
      }
    }
    if (r.injectivity_witness) {
      o << "    two points with the same image: " << point_text(r.injectivity_witness->first) << " and "
        << point_text(r.injectivity_witness->second) << "\n";
    }
    if (i >= v.fits.size() && st.is_global())
      o << "    solid containment not checked: a global stage needs the solid strictly inside its box; give --solid SOLID "
           "(lattice fit --margin leaves room)\n";
    const std::string next = next_step(st, r, v.verdicts[i]);
    if (!next.empty()) o << "    next: " << next << "\n";
    if (i < v.fits.size() && v.fits[i].global) {
      o << "    solid " << (v.fits[i].fits ? "lies strictly inside the box" : "does not fit: " + solids::describe_misfit(v.fits[i]))
        << "\n";
    }
  }
  return o.str();
}

}  // namespace ffd::report
