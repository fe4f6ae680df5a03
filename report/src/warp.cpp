#include "ffd/report/warp.hpp"

namespace ffd::report {
namespace {

Json head(const WarpFiles& f, const char* kind, double volume_exact, double volume_exact_error, double seconds) {
  Json j = report_head("warp", f.input, f.stack, f.units);
  j["output"] = f.output;
  j["kind"] = kind;
  // `volume` and `error_estimate` are the names every report uses; `volume_exact` and its estimate those of the
  // warp contract, the same numbers.
  j["volume"] = number_json(volume_exact);
  j["error_estimate"] = number_json(volume_exact_error);
  j["volume_exact"] = number_json(volume_exact);
  j["volume_exact_error_estimate"] = number_json(volume_exact_error);
  j["seconds"] = number_json(seconds);
  return j;
}

}  // namespace

Json mesh_warp_json(const WarpFiles& files, const solids::WarpReport& rep) {
  Json j = head(files, "mesh", rep.volume_exact, rep.volume_exact_error, rep.seconds);
  j["volume_mesh"] = number_json(rep.volume_mesh);
  j["tolerance"] = number_json(rep.tolerance);
  j["max_chordal_error"] = number_json(rep.max_chordal_error);
  j["triangles_in"] = rep.triangles_in;
  j["triangles_out"] = rep.triangles_out;
  j["vertices_out"] = rep.vertices_out;
  j["closed"] = rep.closed;
  j["manifold"] = rep.manifold;
  j["outward"] = rep.outward;
  j["self_intersections"] = rep.self_intersections;
  j["degenerate_triangles"] = rep.degenerate_triangles;
  j["refinement_rounds"] = rep.rounds;
  j["slivers_removed"] = rep.slivers_removed;
  j["intersection_rounds"] = rep.intersection_rounds;
  return j;
}

Json level_set_warp_json(const WarpFiles& files, const solids::VdbWarpResult& r, double voxel_size,
                         const solids::MassProperties& exact, const solids::MassProperties& written) {
  Json j = head(files, "level_set", exact.volume, exact.error_estimate, r.seconds);
  j["volume_level_set"] = number_json(written.volume);
  j["volume_level_set_error_estimate"] = number_json(written.error_estimate);
  j["voxel_size"] = number_json(voxel_size);
  j["source_active_voxels"] = r.source_active_voxels;
  j["candidate_voxels"] = r.candidate_voxels;
  j["target_active_voxels"] = r.target_active_voxels;
  j["inverse_failures"] = r.inverse_failures;
  return j;
}

}  // namespace ffd::report
