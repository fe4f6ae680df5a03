// `ffd demo [--out DIR]` (docs/cli.md): the telephone handset of Sederberg & Parry's Figures 14–16, end to end —
// the certificate, the level sets, the warped mesh, the exact mass and the pictures. Exit code 3 when the handset
// stack is not certified valid (nothing is written then).
#include "common.hpp"
#include "ffd/report/certificate.hpp"
#include "ffd/report/json.hpp"
#include "ffd/report/mass.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/implicit/file.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/demo/png.hpp"
#include "ffd/io/core/paths.hpp"
#include "ffd/io/solid/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/io/levelset/file.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/solids/implicit/solid.hpp"
#include "ffd/demo/handset.hpp"
#include "ffd/solids/mesh/repair.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"
#include "ffd/demo/render.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <iomanip>
#include <sstream>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>


namespace ffd::cli {
namespace {

using kernel::Box3;
using kernel::Vec3;

// ---------------------------------------------------------------------------------------------------------
// demo

struct DemoArgs {
  std::string out = "out/demo";
  double voxel = 0.5;
  int width = 1280;
  int height = 720;
  bool json = false;
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// Renders one picture of the series, framing `frame_box`, from the side and a little above, with the ground
/// plane at the bottom of the box.
void picture(const solids::VdbSolid& ls, const std::vector<demo::LineOverlay>& overlays, const Box3& frame_box,
             const DemoArgs& a, const std::string& path) {
  demo::RenderOptions ro;
  ro.width = a.width;
  ro.height = a.height;
  ro.camera = demo::frame_camera(frame_box, Vec3(0.35, -1.0, 0.3), Vec3(0, 0, 1), 28.0, double(a.width) / a.height, 1.02);
  ro.key_light = Vec3(-0.3, -0.8, 1.0);
  ro.ground_z = frame_box.lo.z();
  demo::write_png(path, demo::render_level_set(ls, ro, overlays));
}

void run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(a.out);
  const auto file = [&](const std::string& name) { return (fs::path(a.out) / name).string(); };
  const demo::Handset hs = demo::telephone_handset();
  const kernel::DeformationStack& stack = hs.stack;
  const solids::ImplicitSolid bar(hs.bar);

  // Certificate first: nothing is written for a stack that is not valid.
  const solids::SolidValidity validity = solids::certify_for(stack, &bar);
  if (!validity.valid()) throw Failure(kExitInvalidResult, "the handset: " + validity.message(stack));
  const kernel::StackReport& rep = validity.certificate;
  const Json cert = certificate_json(stack, validity, "", "");
  io::write_implicit(hs.bar, file("bar.json"));
  io::write_stack(stack, file("handset.json"));
  write_text_output(file("certificate.json"), cert.dump(2) + "\n");
  std::cout << "certificate: " << kernel::to_string(validity.verdict) << " (";
  for (std::size_t i = 0; i < stack.size(); ++i)
    std::cout << (i ? ", " : "") << stack.stage(i).name() << " " << rep.stages[i].rule << " det J >= "
              << format_double(rep.stages[i].min_det_lower_bound);
  std::cout << ")\n";

  // Level sets: the bar, after the two local FFDs, and the final handset.
  solids::LevelSetOptions lo;
  lo.voxel_size = a.voxel;
  const auto bar_ls = solids::implicit_to_level_set(bar.function(), lo);
  kernel::DeformationStack locals;
  locals.push_back(stack.stage(0).clone());
  locals.push_back(stack.stage(1).clone());
  const solids::VdbWarpResult local = solids::warp_level_set(*bar_ls, locals);
  const solids::VdbWarpResult warped = solids::warp_level_set(*bar_ls, stack);
  io::write_vdb(file("handset.vdb"), *warped.solid, "handset");

  // Mesh of the final solid: the bar's level-set surface warped by the mesh path (adaptive refinement to a
  // chordal tolerance, CGAL checks: closed, manifold, outward, no self-intersections). Its exact mass through the
  // map is skipped: the implicit quadrature below is the reference, and the polyhedron is only an approximation.
  const solids::MeshSolid bar_mesh(solids::level_set_to_mesh(*bar_ls));
  solids::WarpOptions wo;
  wo.tolerance = 0.05;  // mm
  wo.float32_vertices = true;
  wo.compute_exact_volume = false;
  const solids::WarpResult mw = solids::warp_mesh(bar_mesh, stack, wo);
  if (!mw.report.ok()) throw Failure(kExitInvalidResult, "handset mesh: " + mw.report.message);
  io::write_mesh(file("handset.stl"), mw.mesh);

  // Mass properties of the true deformed solid (implicit, adaptive quadrature), with cross-checks.
  solids::MassOptions mo;
  mo.relative_tolerance = 1e-6;
  const solids::MassProperties mi = bar.mass_properties(stack, mo);
  const solids::MassProperties mv = bar_ls->mass_properties(stack, solids::MassOptions());
  const solids::MassProperties mg = warped.solid->mass_properties(kernel::DeformationStack(), solids::MassOptions());
  Json mass = report_head("demo", file("bar.json"), file("handset.json"), "mm");
  mass.update(mass_json(mi));
  mass["cross_checks"] = {
      {"level_set_through_map", {{"volume", mv.volume}, {"error_estimate", mv.error_estimate}, {"method", mv.method}}},
      {"warped_level_set", {{"volume", mg.volume}, {"error_estimate", mg.error_estimate}, {"method", mg.method}}},
      {"warped_mesh", {{"volume", mw.report.volume_mesh}, {"triangles", mw.report.triangles_out},
                       {"max_chordal_error", mw.report.max_chordal_error}}}};
  write_text_output(file("mass.json"), mass.dump(2) + "\n");

  // Pictures (Figures 14, 15, 16): every frame fits the global lattice so the three line up.
  const kernel::BernsteinLattice& mouth = demo::stage_lattice(stack, 0);
  const kernel::BernsteinLattice& ear = demo::stage_lattice(stack, 1);
  const kernel::BernsteinLattice& bend = demo::stage_lattice(stack, 2);
  const Vec3 red(0.75, 0.08, 0.06), green(0.05, 0.45, 0.12), blue(0.10, 0.22, 0.70);
  auto rest = [](const kernel::BernsteinLattice& L) { return kernel::BernsteinLattice(L.frame(), L.degree()); };
  Box3 frame_box = bend.frame().bounds();
  for (const Vec3& p : bend.control_points()) frame_box.extend(p);
  auto thin = [](demo::LineOverlay o) {
    o.line_width_px = 1.1;
    o.point_radius_px = 2.2;
    return o;
  };
  picture(*bar_ls, {thin(demo::lattice_overlay(rest(mouth), red)), thin(demo::lattice_overlay(rest(ear), blue))},
          frame_box, a, file("1_bar_with_lattices.png"));
  picture(*local.solid, {thin(demo::lattice_overlay(mouth, red)), thin(demo::lattice_overlay(ear, blue))}, frame_box, a,
          file("2_local_ffds.png"));
  demo::LineOverlay global = demo::lattice_overlay(bend, green);
  global.point_radius_px = 4.0;
  picture(*warped.solid, {global}, frame_box, a, file("3_handset.png"));

  // The summary line is for people (8 significant digits, the estimate 2); mass.json keeps every digit.
  const auto sig = [](double v, int digits = 8) {
    std::ostringstream o;
    o << std::setprecision(digits) << v;
    return o.str();
  };
  if (a.json) {
    Json j = report_head("demo", "", "", "mm");
    j["output"] = a.out;
    j["verdict"] = "valid";
    j["volume"] = mi.volume;
    j["error_estimate"] = mi.error_estimate;
    j["files"] = {"bar.json", "handset.json", "certificate.json", "handset.vdb", "handset.stl", "mass.json",
                  "1_bar_with_lattices.png", "2_local_ffds.png", "3_handset.png"};
    j["seconds"] = seconds_since(t0);
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "handset: volume " << sig(mi.volume) << " mm^3 (+-" << sig(mi.error_estimate * 100, 2)
            << "%; level set " << sig(mg.volume) << ", mesh " << sig(mw.report.volume_mesh) << ")\n"
            << "  centroid " << sig(mi.centroid.x()) << " " << sig(mi.centroid.y()) << " "
            << sig(mi.centroid.z()) << " mm, principal moments " << sig(mi.principal_moments[0]) << " "
            << sig(mi.principal_moments[1]) << " " << sig(mi.principal_moments[2]) << " mm^5\n"
            << "  level set: " << warped.target_active_voxels << " voxels of " << format_double(a.voxel)
            << " mm; mesh: " << mw.report.triangles_out << " triangles, closed, manifold, outward, "
            << mw.report.self_intersections << " self-intersections\n";
  std::cout << "wrote " << a.out << "/\n"
            << "  bar.json                 the rounded bar (implicit solid)\n"
            << "  handset.json             the deformation stack (mouthpiece, earphone: local C1; bend: global)\n"
            << "  certificate.json         validity certificate of every stage\n"
            << "  handset.vdb              the warped level set\n"
            << "  handset.stl              the warped mesh\n"
            << "  mass.json                volume, centroid, inertia, principal axes (+ cross-checks)\n"
            << "  1_bar_with_lattices.png  Figure 14: the bar and the two local lattices\n"
            << "  2_local_ffds.png         Figure 15: mouthpiece and earphone drawn by the local FFDs\n"
            << "  3_handset.png            Figure 16: the handset bent by the global FFD\n"
            << "in " << format_double(std::round(seconds_since(t0) * 10) / 10) << " s\n";
}

const Registrar kRegistrar(70, [](CLI::App& app) {
  {
    auto args = std::make_shared<DemoArgs>();
    CLI::App* cmd = app.add_subcommand("demo", "The telephone handset of Sederberg & Parry (Figures 14-16), end to end");
    cmd->add_option("--out", args->out, "Output directory (default out/demo)");
    cmd->add_option("--voxel", args->voxel, "Level-set voxel size, mm (default 0.5)")->check(CLI::PositiveNumber);
    cmd->add_option("--width", args->width, "Picture width, pixels (default 1280)")->check(CLI::Range(64, 8192));
    cmd->add_option("--height", args->height, "Picture height, pixels (default 720)")->check(CLI::Range(64, 8192));
    cmd->add_flag("--json", args->json, "Print one JSON object instead of the summary");
    cmd->callback([args] { run_demo(*args); });
  }
});

}  // namespace
}  // namespace ffd::cli
