// Pictures of level-set solids: a ray caster over the narrow band (openvdb::tools::LevelSetRayIntersector),
// Lambert + Blinn-Phong shading with a key light that casts shadows (also onto a ground plane), supersampled,
// and line overlays (lattice control nets) drawn with a depth test so the parts behind the solid are faint —
// the look of Sederberg & Parry's Figures 14–16. OpenVDB stays inside render.cpp.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace ffd::demo {

using kernel::Box3;
using kernel::Vec3;
using solids::VdbSolid;

/// 8-bit RGB image, row-major from the top row, 3 bytes per pixel.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

/// A pinhole camera: eye looking at target, `up` roughly vertical, vertical field of view in degrees.
struct Camera {
  Vec3 eye = Vec3(0, -10, 0);
  Vec3 target = Vec3::Zero();
  Vec3 up = Vec3(0, 0, 1);
  double fov_degrees = 30.0;
};

/// Line segments and points in world space, drawn in one colour (linear RGB in [0, 1]).
struct LineOverlay {
  std::vector<std::array<Vec3, 2>> segments;
  std::vector<Vec3> points;
  Vec3 colour = Vec3(0.8, 0.1, 0.1);
  double line_width_px = 1.6;
  double point_radius_px = 3.0;
  /// Opacity of the parts hidden behind the solid.
  double hidden_alpha = 0.3;
};

struct RenderOptions {
  int width = 1280;
  int height = 720;
  /// Samples per pixel along each axis (anti-aliasing).
  int supersample = 2;
  Camera camera;
  Vec3 surface_colour = Vec3(0.78, 0.80, 0.86);
  /// Direction towards the key light (any length).
  Vec3 key_light = Vec3(-0.4, -0.6, 1.0);
  bool shadows = true;
  /// A ground plane z = ground_z under the solid receives shadows; NaN: none.
  double ground_z = std::numeric_limits<double>::quiet_NaN();
  Vec3 background_top = Vec3(0.97, 0.97, 0.98);
  Vec3 background_bottom = Vec3(0.82, 0.84, 0.88);
};

/// Renders the level set with the overlays. Throws kernel::InvalidArgument on a bad size.
RgbImage render_level_set(const VdbSolid& solid, const RenderOptions& options,
                          const std::vector<LineOverlay>& overlays = {});

/// A camera looking at the centre of `box` from `direction` (from the target towards the eye), far enough that
/// the box fits the view of the given aspect ratio with `margin` (1 = tight).
Camera frame_camera(const Box3& box, const Vec3& direction, const Vec3& up, double fov_degrees, double aspect,
                    double margin = 1.15);

/// The control net of a lattice: segments between neighbouring control points, and the points.
LineOverlay lattice_overlay(const kernel::BernsteinLattice& lattice, const Vec3& colour);

}  // namespace ffd::demo
