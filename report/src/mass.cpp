#include "ffd/report/mass.hpp"


#include <sstream>

namespace ffd::report {

Json mass_json(const solids::MassProperties& p) {
  Json j;
  j["volume"] = number_json(p.volume);
  j["mass"] = number_json(p.mass);
  j["centroid"] = vec_json(p.centroid);
  Json inertia = Json::array(), axes = Json::array();  // rows of the tensor; one unit axis per principal moment
  for (int r = 0; r < 3; ++r) inertia.push_back(vec_json(p.inertia.row(r).transpose()));
  for (int c = 0; c < 3; ++c) axes.push_back(vec_json(p.principal_axes.col(c)));
  j["inertia"] = inertia;
  j["principal_moments"] = vec_json(p.principal_moments);
  j["principal_axes"] = axes;
  j["error_estimate"] = number_json(p.error_estimate);
  j["method"] = p.method;
  j["density"] = number_json(p.density);
  return j;
}

std::string mass_text(const solids::MassProperties& p, const std::string& units_in) {
  const std::string u = units_in.empty() ? "mm" : units_in;
  const std::string mass_unit = p.density == 1.0 ? u + "^3 (density 1)" : "density x " + u + "^3";
  std::ostringstream o;
  o << "  volume            " << format_double(p.volume) << " " << u << "^3\n";
  o << "  mass              " << format_double(p.mass) << " " << mass_unit << "\n";
  o << "  centroid          " << point_text(p.centroid) << " " << u << "\n";
  o << "  inertia (about the centroid; rho * integral of (r.r) I - r r^T: products of inertia with their minus sign),"
    << " mass x " << u << "^2\n";
  for (int r = 0; r < 3; ++r)
    o << "    " << format_double(p.inertia(r, 0)) << " " << format_double(p.inertia(r, 1)) << " "
      << format_double(p.inertia(r, 2)) << "\n";
  o << "  principal moments " << format_double(p.principal_moments[0]) << " " << format_double(p.principal_moments[1])
    << " " << format_double(p.principal_moments[2]) << "\n";
  o << "  principal axes    ";
  for (int c = 0; c < 3; ++c) o << (c ? " " : "") << point_text(p.principal_axes.col(c));
  o << "\n  error estimate    " << format_double(p.error_estimate) << " (relative, volume)";
  if (p.method == "divergence_theorem_exact_gauss") o << ": exact for this tessellation, up to rounding";
  o << "\n  method            " << p.method << "\n";
  return o.str();
}

}  // namespace ffd::report
