// `ffd render SOLID [--stack STACK] [-o PNG] [--lattices] [--size W H]` (docs/cli.md): a shaded picture of the
// (deformed) solid, so that an edit can be looked at before exporting it. The solid becomes a level set (a .vdb as
// read, a mesh or implicit solid at --voxel), the stack must be certified valid for it (exit 3 otherwise, nothing
// written), the level set is warped through it and ray cast with the demo's renderer (demo/render.hpp), the
// lattice stages' control nets drawn over it with --lattices (each where the stages after it take it).
#include "common.hpp"
#include "ffd/report/json.hpp"

#include "ffd/demo/png.hpp"
#include "ffd/demo/render.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace ffd::cli {
namespace {

using kernel::Box3;
using kernel::Vec3;

struct RenderArgs {
  std::string in, stack, out = "render.png", grid;
  bool lattices = false;
  std::vector<int> size{1280, 720};
  double voxel = 0.0;
  std::size_t max_voxels = solids::LevelSetOptions().max_voxels;
  bool json = false;
};

void run_render(const RenderArgs& a) {
  if (a.size.size() != 2 || a.size[0] < 16 || a.size[1] < 16 || a.size[0] > 8192 || a.size[1] > 8192)
    throw Failure(kExitUsage, "--size takes a width and a height between 16 and 8192 pixels");
  if (a.voxel != 0.0 && !(a.voxel > 0.0 && std::isfinite(a.voxel)))
    throw Failure(kExitUsage, "--voxel must be a positive number (model units)");
  if (a.max_voxels == 0) throw Failure(kExitUsage, "--max-voxels must be a positive integer");
  check_grid_option(a.in, a.grid);
  const kernel::DeformationStack stack = a.stack.empty() ? kernel::DeformationStack{} : io::read_stack(a.stack);

  solids::LevelSetOptions lo;
  lo.max_voxels = a.max_voxels;
  lo.progress = terminal_progress("ffd render: level set");
  const std::unique_ptr<solids::VdbSolid> source = level_set_of_file(a.in, a.grid, a.voxel, lo);
  std::unique_ptr<solids::VdbSolid> warped;
  if (!stack.empty()) {
    require_valid_for(*source, stack, a.stack);
    solids::VdbWarpOptions wo;
    wo.assume_valid = true;  // require_valid_for above
    wo.max_voxels = a.max_voxels;
    wo.progress = terminal_progress("ffd render: warp");
    try {
      warped = solids::warp_level_set(*source, stack, wo).solid;
    } catch (const solids::ResourceLimit& e) {
      throw Failure(kExitInvalidInput, a.in + ": " + e.what() + "; raise --max-voxels (now " + std::to_string(a.max_voxels) + ")");
    }
  }
  const solids::VdbSolid& shown = warped ? *warped : *source;

  // The lattice stages' control nets, one colour per stage in turn; the frame holds them and the solid.
  std::vector<demo::LineOverlay> overlays;
  Box3 frame = shown.bounds();
  if (a.lattices) {
    const Vec3 colours[3] = {Vec3(0.75, 0.08, 0.06), Vec3(0.10, 0.22, 0.70), Vec3(0.05, 0.45, 0.12)};
    for (std::size_t i = 0; i < stack.size(); ++i) {
      const auto* lattice = dynamic_cast<const kernel::BernsteinStage*>(&stack.stage(i));
      if (!lattice) continue;  // procedural stages have no control net to draw
      demo::LineOverlay net = demo::lattice_overlay(lattice->lattice(), colours[overlays.size() % 3]);
      // A stage's net lives in its input space: drawn where the later stages take it (its control points mapped,
      // the segments between them straight).
      const auto later = [&](Vec3 p) {
        for (std::size_t j = i + 1; j < stack.size(); ++j) p = stack.stage(j).map(p);
        return p;
      };
      for (auto& seg : net.segments) seg = {later(seg[0]), later(seg[1])};
      for (Vec3& p : net.points) {
        p = later(p);
        frame.extend(p);
      }
      overlays.push_back(std::move(net));
    }
  }
  demo::RenderOptions ro;
  ro.width = a.size[0];
  ro.height = a.size[1];
  ro.camera = demo::frame_camera(frame, Vec3(0.35, -1.0, 0.3), Vec3(0, 0, 1), 28.0, double(ro.width) / ro.height, 1.05);
  ro.ground_z = frame.lo.z();
  demo::write_png(a.out, demo::render_level_set(shown, ro, overlays));
  if (a.json) {
    Json j = report_head("render", a.in, a.stack, stack.units());
    j["output"] = a.out;
    j["width"] = ro.width;
    j["height"] = ro.height;
    j["voxel_size"] = shown.voxel_size();
    j["active_voxels"] = shown.active_voxels();
    j["lattices_drawn"] = overlays.size();
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << a.out << ": " << ro.width << " x " << ro.height << ", " << a.in;
  if (!stack.empty()) std::cout << " deformed by " << a.stack;
  std::cout << " (level set, voxel " << format_double(shown.voxel_size()) << ", " << shown.active_voxels()
            << " active voxels)";
  if (a.lattices) std::cout << ", " << overlays.size() << " lattice" << (overlays.size() == 1 ? "" : "s") << " drawn";
  std::cout << "\n";
}

const Registrar kRegistrar(65, [](CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "A shaded PNG of a (deformed) solid, with the stack's lattices if asked");
  cmd->add_option("SOLID", args->in, "Solid (" + io::extension_list(io::mesh_input_extensions()) + ", .vdb, or an implicit .json)")
      ->required();
  cmd->add_option("--stack", args->stack, "Deformation stack (JSON); the picture shows the deformed solid");
  cmd->add_option("-o,--out", args->out, "Output PNG (default render.png; written atomically)");
  cmd->add_flag("--lattices", args->lattices, "Draw the lattice stages' control nets");
  cmd->add_option("--size", args->size, "Width and height in pixels (default 1280 720)")->expected(2);
  cmd->add_option("--voxel", args->voxel, "Voxel size of the level set a mesh or implicit solid becomes (default 1/200 of its longest side)");
  cmd->add_option("--max-voxels", args->max_voxels, "Voxel budget of the level set and of the warp");
  cmd->add_flag("--json", args->json, "Print one JSON object instead of the summary line");
  add_grid_option(cmd, args->grid);
  cmd->callback([args] { run_render(*args); });
});

}  // namespace
}  // namespace ffd::cli
