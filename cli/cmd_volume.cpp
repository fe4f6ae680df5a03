// The level-set commands of `ffd` (CLI.md): `convert IN OUT [--voxel H]` between meshes, level sets and
// implicit solids, and `demo [--out DIR]` (the telephone handset of Sederberg & Parry's Figures 14–16, end to
// end). (`ffd warp` of level sets lives with the other warp code in cmd_mesh.cpp.)
//
// Exit codes: 0 success, 1 invalid input (also a --voxel so small the level set would exceed --max-voxels),
// 2 usage, 3 the result would be invalid (an uncertified stack, a solid crossing a global box, a mesh that
// is not a closed solid) — nothing is written then.
#include "common.hpp"

#include "ffd/io/errors.hpp"
#include "ffd/io/implicit_json.hpp"
#include "ffd/io/mesh_file.hpp"
#include "ffd/io/png.hpp"
#include "ffd/io/solid_file.hpp"
#include "ffd/io/stack_json.hpp"
#include "ffd/io/vdb_file.hpp"
#include "ffd/kernel/lattice.hpp"
#include "ffd/solids/implicit.hpp"
#include "ffd/solids/implicit_handset.hpp"
#include "ffd/solids/mesh_repair.hpp"
#include "ffd/solids/mesh_solid.hpp"
#include "ffd/solids/mesh_warp.hpp"
#include "ffd/solids/render.hpp"
#include "ffd/solids/triangle_mesh.hpp"
#include "ffd/solids/vdb.hpp"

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

using kernel::Box3;
using kernel::Vec3;
using Json = nlohmann::ordered_json;

namespace {

Json vec_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json finite_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json mass_json(const solids::MassProperties& p) {
  Json j;
  j["volume"] = p.volume;
  j["mass"] = p.mass;
  j["centroid"] = vec_json(p.centroid);
  Json inertia = Json::array(), axes = Json::array();
  for (int r = 0; r < 3; ++r) inertia.push_back(vec_json(p.inertia.row(r).transpose()));
  for (int c = 0; c < 3; ++c) axes.push_back(vec_json(p.principal_axes.col(c)));
  j["inertia"] = inertia;
  j["principal_moments"] = vec_json(p.principal_moments);
  j["principal_axes"] = axes;
  j["error_estimate"] = p.error_estimate;
  j["method"] = p.method;
  return j;
}

Json certificate_json(const kernel::DeformationStack& stack, const kernel::StackReport& rep,
                      const std::vector<solids::StageFit>& fits) {
  Json out;
  kernel::Verdict verdict = rep.verdict;
  for (const auto& f : fits)
    if (!f.fits) verdict = kernel::worse(verdict, kernel::Verdict::SolidOutsideLattice);
  out["verdict"] = std::string(kernel::to_string(verdict));
  Json stages = Json::array();
  for (std::size_t i = 0; i < rep.stages.size(); ++i) {
    const kernel::ValidityReport& r = rep.stages[i];
    Json s;
    s["index"] = i;
    s["name"] = stack.stage(i).name();
    s["verdict"] = std::string(kernel::to_string(r.verdict));
    s["global"] = stack.stage(i).is_global();
    s["min_det_lower_bound"] = finite_or_null(r.min_det_lower_bound);
    s["min_det_found"] = finite_or_null(r.min_det_found);
    s["rule"] = r.rule;
    Json folds = Json::array();
    for (const kernel::Fold& f : r.folds) folds.push_back({{"point", vec_json(f.point)}, {"det", f.det}});
    s["folds"] = folds;
    if (i < fits.size() && fits[i].global) {
      s["solid_inside_box"] = fits[i].fits;
      s["solid_margin"] = finite_or_null(fits[i].margin);  // nearest approach of the image to the box's faces
      if (!fits[i].fits) s["solid_misfit"] = solids::describe_misfit(fits[i]);
    }
    stages.push_back(s);
  }
  out["stages"] = stages;
  return out;
}

/// ResourceLimit: the solid cannot be converted at that voxel size within the voxel budget. Invalid input (exit
/// 1) naming the input file, the budget and the flag that raises it.
template <class Fn>
auto with_voxel_guard(const std::string& in, std::size_t max_voxels, Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const solids::ResourceLimit& e) {
    std::string what = e.what();
    const std::string advice = "; choose a larger voxel";
    if (what.size() > advice.size() && what.compare(what.size() - advice.size(), advice.size(), advice) == 0)
      what.resize(what.size() - advice.size());
    throw Failure(kExitInvalidInput, in + ": " + what + "; choose a larger --voxel or raise --max-voxels (now " +
                                         std::to_string(max_voxels) + ")");
  }
}

double default_voxel(const Box3& b) {
  constexpr double kCellsAcross = 200.0;  // a default resolution: 200 voxels along the longest side
  return (b.hi - b.lo).maxCoeff() / kCellsAcross;
}

}  // namespace

// OpenVDB places each cell's point inside the cell; where the part's faces lie on voxel planes (a bracket
// 40 x 20 x 4 at voxel 0.25) the zero crossings fall on voxel corners and two cells' points coincide in float:
// the quads between them are then degenerate triangles (CGAL reports each as a pair (f, f), "triangles N and
// N"), and the extraction was refused. The polygons go through the readers' repair instead: coincident points
// merged, collapsed polygons dropped, zero-area triangles removed by edge collapses and flips, then the closed,
// manifold and self-intersection checks (docs/warp-refinement.md).
solids::TriangleMesh solid_mesh_of_level_set(const solids::VdbSolid& ls, double adaptivity, const std::string& what) {
  solids::TriangleMesh raw = solids::level_set_to_mesh(ls, adaptivity);
  solids::PolygonSoup soup;
  soup.points = std::move(raw.vertices);
  soup.polygons.reserve(raw.triangles.size());
  for (const auto& t : raw.triangles) soup.polygons.push_back({t[0], t[1], t[2]});
  raw.triangles.clear();
  raw.triangles.shrink_to_fit();
  const solids::MeshRepairResult r = solids::repair_polygon_soup(std::move(soup));
  if (!r.ok())
    throw Failure(kExitInvalidResult, what + ": the extracted surface is not a valid solid (" + r.report.problem + "); nothing written");
  return r.mesh;
}

namespace {

// ---------------------------------------------------------------------------------------------------------
// convert

struct ConvertArgs {
  std::string in, out, grid;
  double voxel = 0.0;
  double adaptivity = 0.0;
  double half_width = 3.0;
  std::size_t max_voxels = solids::LevelSetOptions().max_voxels;
};

void run_convert(const ConvertArgs& a) {
  const std::string ie = io::file_extension(a.in), oe = io::file_extension(a.out);
  const bool in_mesh = io::is_mesh_file_extension(ie) || ie == ".3mf", out_mesh = io::is_mesh_file_extension(oe);
  if (a.voxel != 0.0 && !(a.voxel > 0.0 && std::isfinite(a.voxel))) throw Failure(kExitUsage, "--voxel must be a positive number (model units)");
  if (!(a.half_width >= 2.0 && a.half_width <= 64.0)) throw Failure(kExitUsage, "--half-width must be between 2 and 64 voxels");
  if (!(a.adaptivity >= 0.0 && a.adaptivity <= 1.0)) throw Failure(kExitUsage, "--adaptivity must be between 0 and 1");
  if (!(in_mesh || ie == ".vdb" || ie == ".json")) throw Failure(kExitUsage, a.in + ": IN must be a mesh (.stl .off .obj .ply .3mf), a .vdb level set or an implicit .json");
  if (!(out_mesh || oe == ".vdb")) throw Failure(kExitUsage, a.out + ": OUT must be a mesh (.stl .off .obj .ply) or a .vdb level set");
  if ((in_mesh && out_mesh) || (ie == ".vdb" && oe == ".vdb"))
    throw Failure(kExitUsage, "convert changes the representation: mesh <-> level set, or implicit -> either");
  check_grid_option(a.in, a.grid);
  const auto t0 = std::chrono::steady_clock::now();
  solids::LevelSetOptions lo;
  lo.half_width_voxels = a.half_width;
  if (a.max_voxels == 0) throw Failure(kExitUsage, "--max-voxels must be a positive integer");
  lo.max_voxels = a.max_voxels;

  std::unique_ptr<solids::VdbSolid> ls;
  if (ie == ".vdb") {
    ls = io::read_vdb(a.in, a.grid);
  } else if (ie == ".json") {
    const solids::ImplicitFunction f(io::read_implicit(a.in));
    lo.voxel_size = a.voxel > 0 ? a.voxel : default_voxel(f.bounds());
    ls = with_voxel_guard(a.in, lo.max_voxels, [&] { return solids::implicit_to_level_set(f, lo); });
  } else {
    io::MeshReadResult m = io::read_mesh(a.in);
    for (const std::string& w : m.report.repair.warnings) std::cerr << "ffd: warning: " << a.in << ": " << w << "\n";
    Box3 b;
    for (const Vec3& v : m.mesh.vertices) b.extend(v);
    lo.voxel_size = a.voxel > 0 ? a.voxel : default_voxel(b);
    ls = with_voxel_guard(a.in, lo.max_voxels, [&] { return solids::mesh_to_level_set(m.mesh, lo); });
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (oe == ".vdb") {
    io::write_vdb(a.out, *ls);
    const solids::MassProperties mp = ls->mass_properties(kernel::DeformationStack(), solids::MassOptions());
    // The half width is a float ratio (background / voxel size): 6 digits, not 3.0000001192092896.
    std::ostringstream line;
    line << a.out << ": level set, voxel " << format_double(ls->voxel_size()) << ", half width "
         << std::setprecision(6) << ls->half_width_voxels() << " voxels, " << ls->active_voxels()
         << " active voxels, volume " << format_double(mp.volume) << " (+-" << std::setprecision(3)
         << mp.error_estimate * 100 << "%), " << secs << " s\n";
    std::cout << line.str();
    return;
  }
  const solids::TriangleMesh mesh = solid_mesh_of_level_set(*ls, a.adaptivity, a.in);
  io::write_mesh(a.out, mesh);
  // The volume change against the level set's own volume (its voxel quadrature): what the extraction (and the
  // adaptivity's coarser polygons) cost.
  const double v_mesh = solids::mesh_volume(mesh);
  const double v_ls = ls->mass_properties(kernel::DeformationStack(), solids::MassOptions()).volume;
  std::ostringstream line;
  line << a.out << ": " << mesh.triangles.size() << " triangles (adaptivity " << a.adaptivity
       << "), closed, manifold, outward; volume " << format_double(v_mesh) << " (level set " << format_double(v_ls)
       << ", change " << std::showpos << std::setprecision(3) << 100.0 * (v_mesh - v_ls) / v_ls << "%)\n";
  std::cout << line.str();
}

// ---------------------------------------------------------------------------------------------------------
// demo

struct DemoArgs {
  std::string out = "out/demo";
  double voxel = 0.5;
  int width = 1280;
  int height = 720;
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// Renders one picture of the series, framing `frame_box`, from the side and a little above, with the ground
/// plane at the bottom of the box.
void picture(const solids::VdbSolid& ls, const std::vector<solids::LineOverlay>& overlays, const Box3& frame_box,
             const DemoArgs& a, const std::string& path) {
  solids::RenderOptions ro;
  ro.width = a.width;
  ro.height = a.height;
  ro.camera = solids::frame_camera(frame_box, Vec3(0.35, -1.0, 0.3), Vec3(0, 0, 1), 28.0, double(a.width) / a.height, 1.02);
  ro.key_light = Vec3(-0.3, -0.8, 1.0);
  ro.ground_z = frame_box.lo.z();
  io::write_png(path, solids::render_level_set(ls, ro, overlays));
}

void run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(a.out);
  const auto file = [&](const std::string& name) { return (fs::path(a.out) / name).string(); };
  const solids::Handset hs = solids::telephone_handset();
  const kernel::DeformationStack& stack = hs.stack;
  const solids::ImplicitSolid bar(hs.bar);

  // Certificate first: nothing is written for a stack that is not valid.
  const kernel::StackReport rep = stack.certify();
  const std::vector<solids::StageFit> fits = solids::check_solid_fits(bar, stack);
  const Json cert = certificate_json(stack, rep, fits);
  if (cert["verdict"] != "valid") throw Failure(kExitInvalidResult, "the handset stack is not certified valid: " + cert.dump());
  io::write_implicit(hs.bar, file("bar.json"));
  io::write_stack(stack, file("handset.json"));
  write_text_output(file("certificate.json"), cert.dump(2) + "\n");
  std::cout << "certificate: " << std::string(cert["verdict"]) << " (";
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
  Json mass = mass_json(mi);
  mass["units"] = "mm";
  mass["cross_checks"] = {
      {"level_set_through_map", {{"volume", mv.volume}, {"error_estimate", mv.error_estimate}, {"method", mv.method}}},
      {"warped_level_set", {{"volume", mg.volume}, {"error_estimate", mg.error_estimate}, {"method", mg.method}}},
      {"warped_mesh", {{"volume", mw.report.volume_mesh}, {"triangles", mw.report.triangles_out},
                       {"max_chordal_error", mw.report.max_chordal_error}}}};
  write_text_output(file("mass.json"), mass.dump(2) + "\n");

  // Pictures (Figures 14, 15, 16): every frame fits the global lattice so the three line up.
  const kernel::BernsteinLattice& mouth = solids::stage_lattice(stack, 0);
  const kernel::BernsteinLattice& ear = solids::stage_lattice(stack, 1);
  const kernel::BernsteinLattice& bend = solids::stage_lattice(stack, 2);
  const Vec3 red(0.75, 0.08, 0.06), green(0.05, 0.45, 0.12), blue(0.10, 0.22, 0.70);
  auto rest = [](const kernel::BernsteinLattice& L) { return kernel::BernsteinLattice(L.frame(), L.degree()); };
  Box3 frame_box = bend.frame().bounds();
  for (const Vec3& p : bend.control_points()) frame_box.extend(p);
  auto thin = [](solids::LineOverlay o) {
    o.line_width_px = 1.1;
    o.point_radius_px = 2.2;
    return o;
  };
  picture(*bar_ls, {thin(solids::lattice_overlay(rest(mouth), red)), thin(solids::lattice_overlay(rest(ear), blue))},
          frame_box, a, file("1_bar_with_lattices.png"));
  picture(*local.solid, {thin(solids::lattice_overlay(mouth, red)), thin(solids::lattice_overlay(ear, blue))}, frame_box, a,
          file("2_local_ffds.png"));
  solids::LineOverlay global = solids::lattice_overlay(bend, green);
  global.point_radius_px = 4.0;
  picture(*warped.solid, {global}, frame_box, a, file("3_handset.png"));

  // The summary line is for people (8 significant digits, the estimate 2); mass.json keeps every digit.
  const auto sig = [](double v, int digits = 8) {
    std::ostringstream o;
    o << std::setprecision(digits) << v;
    return o.str();
  };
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

const Registrar kVolumeCommands(60, [](CLI::App& app) {
  {
    auto args = std::make_shared<ConvertArgs>();
    CLI::App* cmd = app.add_subcommand("convert", "Mesh <-> level set, implicit -> level set or mesh");
    cmd->add_option("IN", args->in, "Input: mesh (.stl .off .obj .ply .3mf), level set (.vdb) or implicit (.json)")->required();
    cmd->add_option("OUT", args->out, "Output: level set (.vdb) or mesh")->required();
    cmd->add_option("--voxel", args->voxel, "Voxel size, model units (default: 1/200 of the longest side)");
    cmd->add_option("--half-width", args->half_width, "Narrow-band half width, voxels (default 3)");
    cmd->add_option("--adaptivity", args->adaptivity,
                    "Level set -> mesh: OpenVDB's volumeToMesh adaptivity, 0 (every voxel, default) to 1 (fewest "
                    "triangles where the surface is flat)");
    add_grid_option(cmd, args->grid);
    cmd->add_option("--max-voxels", args->max_voxels,
                    "Refuse a level set of more narrow-band voxels than this (default " +
                        std::to_string(solids::LevelSetOptions().max_voxels) + ")");
    cmd->callback([args] { run_convert(*args); });
  }
  {
    auto args = std::make_shared<DemoArgs>();
    CLI::App* cmd = app.add_subcommand("demo", "The telephone handset of Sederberg & Parry (Figures 14-16), end to end");
    cmd->add_option("--out", args->out, "Output directory (default out/demo)");
    cmd->add_option("--voxel", args->voxel, "Level-set voxel size, mm (default 0.5)")->check(CLI::PositiveNumber);
    cmd->add_option("--width", args->width, "Picture width, pixels (default 1280)")->check(CLI::Range(64, 8192));
    cmd->add_option("--height", args->height, "Picture height, pixels (default 720)")->check(CLI::Range(64, 8192));
    cmd->callback([args] { run_demo(*args); });
  }
});

}  // namespace
}  // namespace ffd::cli
