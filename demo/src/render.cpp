// Ray-cast pictures of level sets with lattice overlays (see ffd/demo/render.hpp).
//
// Every pixel of a supersampled frame casts a primary ray (LevelSetRayIntersector: hierarchical DDA over the
// tree, then a linear search in the band); hits are shaded with the level set's normal, a key light with a
// shadow ray, a fill light and a specular term; misses show a vertical gradient or the ground plane (with
// the solid's shadow). Overlays are splatted into per-overlay coverage buffers with a depth test against the
// primary hits, composited, and the frame is box-filtered down and gamma-encoded.
#include "ffd/demo/render.hpp"

#include "ffd/kernel/stages/bernstein/edit.hpp"

#include "ffd/solids/levelset/grid.hpp"

#include <openvdb/math/Ray.h>
#include <openvdb/tools/RayIntersector.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace ffd::demo {
namespace {

using RayT = openvdb::math::Ray<double>;
using Intersector = openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid>;

constexpr double kPi = 3.14159265358979323846;

struct View {
  Vec3 eye, forward, right, up;
  double tan_half;
  int w, h;
  /// Ray direction through the centre of hi-res pixel (x, y).
  Vec3 direction(double x, double y) const {
    const double aspect = double(w) / double(h);
    const double u = (2.0 * (x + 0.5) / w - 1.0) * tan_half * aspect;
    const double v = (1.0 - 2.0 * (y + 0.5) / h) * tan_half;
    return (forward + u * right + v * up).normalized();
  }
  /// Screen position (hi-res pixels) and depth along the view axis; false when behind the eye.
  bool project(const Vec3& p, double& x, double& y, double& depth) const {
    const Vec3 d = p - eye;
    const double z = d.dot(forward);
    if (z <= 1e-9) return false;
    const double aspect = double(w) / double(h);
    const double u = d.dot(right) / (z * tan_half * aspect);
    const double v = d.dot(up) / (z * tan_half);
    x = (u + 1.0) * 0.5 * w - 0.5;
    y = (1.0 - v) * 0.5 * h - 0.5;
    depth = d.norm();
    return true;
  }
};

View make_view(const Camera& c, int w, int h) {
  View v;
  v.eye = c.eye;
  v.forward = (c.target - c.eye).normalized();
  v.right = v.forward.cross(c.up).normalized();
  v.up = v.right.cross(v.forward);
  v.tan_half = std::tan(0.5 * c.fov_degrees * kPi / 180.0);
  v.w = w;
  v.h = h;
  return v;
}

Vec3 to_eigen(const openvdb::Vec3d& v) { return Vec3(v.x(), v.y(), v.z()); }
openvdb::Vec3d to_vdb(const Vec3& v) { return openvdb::Vec3d(v.x(), v.y(), v.z()); }

double srgb(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

}  // namespace

Camera frame_camera(const Box3& box, const Vec3& direction, const Vec3& up, double fov_degrees, double aspect,
                    double margin) {
  Camera c;
  c.target = 0.5 * (box.lo + box.hi);
  c.up = up;
  c.fov_degrees = fov_degrees;
  const Vec3 dir = direction.normalized();
  const Vec3 right = dir.cross(up).normalized();
  const Vec3 vup = right.cross(dir);
  // Largest projected half extent of the box's corners, against the tighter of the two half angles.
  const double tv = std::tan(0.5 * fov_degrees * kPi / 180.0);
  const double th = tv * aspect;
  double dist = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Vec3 p((k & 1) ? box.hi.x() : box.lo.x(), (k & 2) ? box.hi.y() : box.lo.y(), (k & 4) ? box.hi.z() : box.lo.z());
    const Vec3 d = p - c.target;
    const double along = d.dot(dir);  // towards the eye
    dist = std::max(dist, along + std::abs(d.dot(right)) / th);
    dist = std::max(dist, along + std::abs(d.dot(vup)) / tv);
  }
  c.eye = c.target + dir * dist * margin;
  return c;
}

LineOverlay lattice_overlay(const kernel::BernsteinLattice& lattice, const Vec3& colour) {
  LineOverlay o;
  o.colour = colour;
  const std::vector<Vec3>& p = lattice.control_points();
  o.points = p;
  for (const auto& e : kernel::control_net_edges(lattice.degree())) o.segments.push_back({p[e[0]], p[e[1]]});
  return o;
}

RgbImage render_level_set(const VdbSolid& solid, const RenderOptions& opt, const std::vector<LineOverlay>& overlays) {
  if (opt.width < 1 || opt.height < 1 || opt.width > 16384 || opt.height > 16384 || opt.supersample < 1 ||
      opt.supersample > 8)
    throw kernel::InvalidArgument("render: image size must be 1..16384 pixels and supersample 1..8");
  const int ss = opt.supersample;
  const int W = opt.width * ss, H = opt.height * ss;
  const View view = make_view(opt.camera, W, H);
  const openvdb::FloatGrid& grid = vdb_grid(solid);
  const Intersector prototype(grid);
  const Vec3 L = opt.key_light.normalized();
  const Vec3 fill = Vec3(0.6, 0.3, 0.4).normalized();
  const double h = solid.voxel_size();
  const double offset = 2.0 * h;  // shadow rays start off the surface, past the band's linear search

  std::vector<Vec3> colour(static_cast<std::size_t>(W) * H);
  std::vector<double> depth(static_cast<std::size_t>(W) * H, std::numeric_limits<double>::infinity());
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 4), [&](const tbb::blocked_range<int>& rows) {
    Intersector isect(prototype);
    for (int y = rows.begin(); y != rows.end(); ++y) {
      for (int x = 0; x < W; ++x) {
        const Vec3 dir = view.direction(x, y);
        const std::size_t idx = static_cast<std::size_t>(y) * W + x;
        openvdb::Vec3d hit, nrm;
        auto in_shadow = [&](const Vec3& from) {
          if (!opt.shadows) return false;
          const RayT shadow(to_vdb(from), to_vdb(L));
          return isect.intersectsWS(shadow);
        };
        if (isect.intersectsWS(RayT(to_vdb(view.eye), to_vdb(dir)), hit, nrm)) {
          const Vec3 p = to_eigen(hit);
          Vec3 n = to_eigen(nrm);
          if (n.norm() > 0) n.normalize();
          if (n.dot(dir) > 0) n = -n;
          const bool shadowed = in_shadow(p + n * offset);
          const double key = shadowed ? 0.0 : std::max(0.0, n.dot(L));
          const double fl = std::max(0.0, n.dot(fill));
          const Vec3 half = (L - dir).normalized();
          const double spec = shadowed ? 0.0 : std::pow(std::max(0.0, n.dot(half)), 48.0);
          // Rim light from behind the viewer's shoulder keeps silhouettes readable.
          const double rim = std::pow(1.0 - std::max(0.0, -n.dot(dir)), 3.0);
          colour[idx] = opt.surface_colour * (0.18 + 0.72 * key + 0.22 * fl) + Vec3::Constant(0.35 * spec + 0.10 * rim);
          depth[idx] = (p - view.eye).norm();
          continue;
        }
        const double t = double(y) / std::max(1, H - 1);
        Vec3 bg = (1.0 - t) * opt.background_top + t * opt.background_bottom;
        if (std::isfinite(opt.ground_z) && dir.z() < -1e-9) {
          const double s = (opt.ground_z - view.eye.z()) / dir.z();
          if (s > 0) {
            const Vec3 g = view.eye + s * dir;
            const double fade = std::exp(-0.5 * ((g - opt.camera.target).head<2>().norm() /
                                                 std::max(1e-9, (opt.camera.target - view.eye).norm())));
            Vec3 ground = Vec3(0.90, 0.90, 0.91) * (0.55 + 0.45 * std::max(0.0, L.z()));
            if (in_shadow(g + Vec3(0, 0, offset))) ground *= 0.62;
            bg = fade * ground + (1.0 - fade) * bg;
          }
        }
        colour[idx] = bg;
      }
    }
  });

  // Overlays: per-overlay coverage (max of splats), visible parts opaque, hidden parts faint.
  const double scene = (opt.camera.target - view.eye).norm();
  const double depth_slack = 1e-3 * scene + 2.0 * h;
  for (const LineOverlay& ov : overlays) {
    std::vector<float> cover(static_cast<std::size_t>(W) * H, 0.0f);
    auto splat = [&](double px, double py, double d, double radius) {
      const int x0 = static_cast<int>(std::floor(px - radius - 1)), x1 = static_cast<int>(std::ceil(px + radius + 1));
      const int y0 = static_cast<int>(std::floor(py - radius - 1)), y1 = static_cast<int>(std::ceil(py + radius + 1));
      for (int yy = std::max(0, y0); yy <= std::min(H - 1, y1); ++yy)
        for (int xx = std::max(0, x0); xx <= std::min(W - 1, x1); ++xx) {
          const double dist = std::hypot(xx - px, yy - py);
          const double c = std::clamp(radius + 0.5 - dist, 0.0, 1.0);
          if (c <= 0) continue;
          const std::size_t idx = static_cast<std::size_t>(yy) * W + xx;
          const double alpha = d <= depth[idx] + depth_slack ? 1.0 : ov.hidden_alpha;
          cover[idx] = std::max(cover[idx], static_cast<float>(c * alpha));
        }
    };
    const double lr = 0.5 * ov.line_width_px * ss;
    for (const auto& s : ov.segments) {
      double xa, ya, da, xb, yb, db;
      if (!view.project(s[0], xa, ya, da) || !view.project(s[1], xb, yb, db)) continue;
      const int steps = std::max(1, static_cast<int>(std::ceil(std::hypot(xb - xa, yb - ya) / 0.5)));
      for (int k = 0; k <= steps; ++k) {
        const Vec3 p = s[0] + (s[1] - s[0]) * (double(k) / steps);
        double px, py, d;
        if (view.project(p, px, py, d)) splat(px, py, d, lr);
      }
    }
    for (const Vec3& p : ov.points) {
      double px, py, d;
      if (view.project(p, px, py, d)) splat(px, py, d, ov.point_radius_px * ss);
    }
    for (std::size_t i = 0; i < colour.size(); ++i) colour[i] = colour[i] * (1.0 - cover[i]) + ov.colour * cover[i];
  }

  RgbImage img;
  img.width = opt.width;
  img.height = opt.height;
  img.rgb.resize(static_cast<std::size_t>(3) * opt.width * opt.height);
  for (int y = 0; y < opt.height; ++y)
    for (int x = 0; x < opt.width; ++x) {
      Vec3 acc = Vec3::Zero();
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) acc += colour[static_cast<std::size_t>(y * ss + j) * W + (x * ss + i)];
      acc /= double(ss * ss);
      for (int c = 0; c < 3; ++c)
        img.rgb[3 * (static_cast<std::size_t>(y) * opt.width + x) + c] =
            static_cast<std::uint8_t>(std::lround(255.0 * srgb(acc[c])));
    }
  return img;
}

}  // namespace ffd::demo
