// Mass properties of deformed mesh solids by the divergence theorem over the original triangles
// (see ffd/solids/mesh/mass.hpp for the method; docs/design.md §5). The driver: options, the one forward map of
// the vertices (reference point and image scale), then the exact path (exact.hpp) or the adaptive path
// (adaptive.hpp), and the report.
#include "ffd/solids/mesh/mass.hpp"

#include "adaptive.hpp"
#include "exact.hpp"
#include "sums.hpp"

#include "ffd/kernel/progress.hpp"
#include "ffd/solids/core/validity.hpp"
#include "ffd/solids/mesh/quadrature.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace ffd::solids {
namespace {

using detail::mass::Sums;

constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Rounding-error estimate of a sum: a few ulps per accumulated term (products of about ten roundings each).
constexpr double kRoundingUlps = 16.0;

void check_arguments(const TriangleMesh& mesh, const MassOptions& options, const MeshMassTuning& tuning) {
  if (mesh.triangles.empty() || mesh.vertices.empty())
    throw kernel::InvalidArgument("mesh_mass_properties: the mesh has no triangles");
  if (!(std::isfinite(options.density) && options.density > 0.0))
    throw kernel::InvalidArgument("mesh_mass_properties: density must be finite and positive");
  if (!(options.relative_tolerance > 0.0))
    throw kernel::InvalidArgument("mesh_mass_properties: relative_tolerance must be positive");
  if (tuning.adaptive_rule_degree < 1 || tuning.adaptive_rule_degree > kMaxTriangleRuleDegree)
    throw kernel::InvalidArgument("mesh_mass_properties: adaptive_rule_degree out of range");
}

/// The box of the deformed vertices: its centre is the reference point r, its diagonal the adaptive path's scale.
Box3 image_box(const TriangleMesh& mesh, const kernel::DeformationStack& stack) {
  std::vector<double> y(3 * mesh.vertices.size());
  stack.map(mesh.vertices.front().data(), y.data(), mesh.vertices.size());
  Box3 b;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) b.extend(Vec3(y[3 * i], y[3 * i + 1], y[3 * i + 2]));
  return b;
}

MassProperties finish(const Sums& s, const Vec3& r, double density, double error_estimate, std::string method) {
  MassProperties p = mass_properties_from_moments(detail::mass::to_moments(s), density);
  p.centroid += r;
  p.error_estimate = error_estimate;
  p.method = std::move(method);
  return p;
}

/// The report's properties and counts from the sums: the relative error estimate is the rounding bound plus
/// `quadrature_error` (the rules' bound, or the adaptive estimate; volume units) over |V|.
void fill_report(MeshMassReport& report, const Sums& total, const Vec3& r, double density, double quadrature_error,
                 const char* method, bool exact) {
  const double volume = total.value(0) / 3.0;
  const double round = kRoundingUlps * kEps * total.abs_v / 3.0;
  const double err = volume != 0.0 ? (round + quadrature_error) / std::abs(volume) : std::numeric_limits<double>::infinity();
  report.properties = finish(total, r, density, err, method);
  report.exact = exact;
  report.pieces = total.pieces;
  report.quadrature_points = total.points;
  report.moments_about_reference = detail::mass::to_moments(total);
}

}  // namespace

MeshMassReport mesh_mass_properties(const TriangleMesh& mesh, const kernel::DeformationStack& stack,
                                    const MassOptions& options, const MeshMassTuning& tuning) {
  check_arguments(mesh, options, tuning);
  // The one contract of operations on deformed solids (ffd/solids/core/validity.hpp, docs/design.md §5).
  if (!options.assume_valid) {
    HullCover cover;
    cover.mesh = &mesh;
    require_certified(stack, cover);
  }
  MeshMassReport report;
  report.triangles = mesh.triangles.size();
  const Box3 image = image_box(mesh, stack);
  const Vec3 r = 0.5 * (image.lo + image.hi);
  report.reference_point = r;
  kernel::ProgressReporter progress(options.progress, mesh.triangles.size());

  // Exact path: no stage, or one stage with a polynomial piece whose net the stage reproduces.
  if (const auto plan = detail::mass::plan_exact(mesh, stack, r)) {
    const Sums total = detail::mass::exact_sums(mesh, *plan, r, tuning.adapt_degree, progress);
    fill_report(report, total, r, options.density, total.rule_bound / 3.0, "divergence_theorem_exact_gauss", true);
    report.max_rule_degree = total.max_degree;
    return report;
  }
  const detail::mass::AdaptiveSums a =
      detail::mass::adaptive_sums(mesh, stack, r, image.diagonal(), options, tuning, progress);
  fill_report(report, a.total, r, options.density, a.total.adapt_error / 3.0, "divergence_theorem_adaptive", false);
  report.max_rule_degree = a.max_rule_degree;
  report.max_depth = a.total.max_depth;
  return report;
}

}  // namespace ffd::solids
