// Adaptive warping of mesh solids (see mesh_warp.hpp). The refinement works on plain arrays: source positions
// (for mapping midpoints through the stack), deformed positions, triangles; each round tests only the triangles
// created by the previous one, maps the midpoints and centroids it needs in one batch, and splits conformingly.
#include "ffd/solids/mesh_warp.hpp"

#include "ffd/solids/mesh_mass.hpp"
#include "ffd/solids/mesh_repair.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace ffd::solids {
namespace {

using Tri = std::array<std::uint32_t, 3>;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
}

class Refiner {
 public:
  Refiner(const TriangleMesh& mesh, const kernel::DeformationStack& stack) : stack_(stack) {
    xs_ = mesh.vertices;
    ys_.resize(xs_.size());
    stack_.map(xs_.front().data(), ys_.front().data(), xs_.size());
    tris_ = mesh.triangles;
    fresh_.assign(tris_.size(), 1);
  }

  const std::vector<Vec3>& deformed() const { return ys_; }
  const std::vector<Tri>& triangles() const { return tris_; }

  /// Returned by refine_round when the round would exceed its triangle cap (nothing is split then).
  static constexpr std::size_t kOverCap = static_cast<std::size_t>(-1);

  /// One round: test the fresh triangles' edges and centroids; split what deviates. Returns edges split, or
  /// kOverCap without splitting when the result would hold more than max_triangles (each split edge of a
  /// closed mesh adds two triangles).
  std::size_t refine_round(double tol, std::size_t max_triangles) {
    std::vector<std::uint64_t> keys;
    for (std::size_t t = 0; t < tris_.size(); ++t) {
      if (!fresh_[t]) continue;
      const Tri& tr = tris_[t];
      for (int c = 0; c < 3; ++c) keys.push_back(edge_key(tr[c], tr[(c + 1) % 3]));
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    std::vector<Vec3> mid_src(keys.size()), mid_img(keys.size());
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const auto a = static_cast<std::uint32_t>(keys[e] >> 32), b = static_cast<std::uint32_t>(keys[e] & 0xffffffffu);
      mid_src[e] = 0.5 * (xs_[a] + xs_[b]);
    }
    map_points(mid_src, mid_img);
    std::unordered_map<std::uint64_t, std::uint32_t> split;
    auto mark = [&](std::size_t e) {
      if (split.count(keys[e])) return;
      split.emplace(keys[e], static_cast<std::uint32_t>(xs_.size()));
      xs_.push_back(mid_src[e]);
      ys_.push_back(mid_img[e]);
    };
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const auto a = static_cast<std::uint32_t>(keys[e] >> 32), b = static_cast<std::uint32_t>(keys[e] & 0xffffffffu);
      if ((mid_img[e] - 0.5 * (ys_[a] + ys_[b])).norm() > tol) mark(e);
    }
    // Centroids: a triangle whose interior bends more than its edges show gets its longest edge split.
    std::vector<std::size_t> fresh_ids;
    std::vector<Vec3> cen_src, cen_img;
    for (std::size_t t = 0; t < tris_.size(); ++t) {
      if (!fresh_[t]) continue;
      const Tri& tr = tris_[t];
      fresh_ids.push_back(t);
      cen_src.push_back((xs_[tr[0]] + xs_[tr[1]] + xs_[tr[2]]) / 3.0);
    }
    cen_img.resize(cen_src.size());
    map_points(cen_src, cen_img);
    for (std::size_t i = 0; i < fresh_ids.size(); ++i) {
      const Tri& tr = tris_[fresh_ids[i]];
      const Vec3 flat = (ys_[tr[0]] + ys_[tr[1]] + ys_[tr[2]]) / 3.0;
      if ((cen_img[i] - flat).norm() <= tol) continue;
      int longest = 0;
      double len = -1.0;
      for (int c = 0; c < 3; ++c) {
        const double l = (ys_[tr[c]] - ys_[tr[(c + 1) % 3]]).squaredNorm();
        if (l > len) {
          len = l;
          longest = c;
        }
      }
      const std::uint64_t k = edge_key(tr[longest], tr[(longest + 1) % 3]);
      const auto it = std::lower_bound(keys.begin(), keys.end(), k);
      mark(static_cast<std::size_t>(it - keys.begin()));
    }
    if (tris_.size() + 2 * split.size() > max_triangles) {
      xs_.resize(xs_.size() - split.size());
      ys_.resize(ys_.size() - split.size());
      return kOverCap;
    }
    subdivide(split);
    return split.size();
  }

  /// Splits every edge of the given triangles (used against self-intersections).
  std::size_t split_triangles(const std::vector<std::uint32_t>& ids) {
    std::vector<std::uint64_t> keys;
    for (std::uint32_t t : ids) {
      const Tri& tr = tris_[t];
      for (int c = 0; c < 3; ++c) keys.push_back(edge_key(tr[c], tr[(c + 1) % 3]));
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    std::vector<Vec3> mid_src(keys.size()), mid_img(keys.size());
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const auto a = static_cast<std::uint32_t>(keys[e] >> 32), b = static_cast<std::uint32_t>(keys[e] & 0xffffffffu);
      mid_src[e] = 0.5 * (xs_[a] + xs_[b]);
    }
    map_points(mid_src, mid_img);
    std::unordered_map<std::uint64_t, std::uint32_t> split;
    for (std::size_t e = 0; e < keys.size(); ++e) {
      split.emplace(keys[e], static_cast<std::uint32_t>(xs_.size()));
      xs_.push_back(mid_src[e]);
      ys_.push_back(mid_img[e]);
    }
    subdivide(split);
    return split.size();
  }

  /// Largest deviation over all edge midpoints and centroids of the current mesh.
  double max_deviation() {
    std::vector<std::uint64_t> keys;
    keys.reserve(3 * tris_.size());
    for (const Tri& tr : tris_)
      for (int c = 0; c < 3; ++c) keys.push_back(edge_key(tr[c], tr[(c + 1) % 3]));
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    std::vector<Vec3> src(keys.size() + tris_.size()), img(src.size());
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const auto a = static_cast<std::uint32_t>(keys[e] >> 32), b = static_cast<std::uint32_t>(keys[e] & 0xffffffffu);
      src[e] = 0.5 * (xs_[a] + xs_[b]);
    }
    for (std::size_t t = 0; t < tris_.size(); ++t)
      src[keys.size() + t] = (xs_[tris_[t][0]] + xs_[tris_[t][1]] + xs_[tris_[t][2]]) / 3.0;
    map_points(src, img);
    double worst = 0.0;
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const auto a = static_cast<std::uint32_t>(keys[e] >> 32), b = static_cast<std::uint32_t>(keys[e] & 0xffffffffu);
      worst = std::max(worst, (img[e] - 0.5 * (ys_[a] + ys_[b])).norm());
    }
    for (std::size_t t = 0; t < tris_.size(); ++t) {
      const Tri& tr = tris_[t];
      worst = std::max(worst, (img[keys.size() + t] - (ys_[tr[0]] + ys_[tr[1]] + ys_[tr[2]]) / 3.0).norm());
    }
    return worst;
  }

  void round_to_float() {
    for (Vec3& y : ys_)
      for (int c = 0; c < 3; ++c) y[c] = static_cast<double>(static_cast<float>(y[c]));
  }

  TriangleMesh result() const {
    TriangleMesh m;
    m.vertices = ys_;
    m.triangles = tris_;
    return m;
  }

 private:
  void map_points(const std::vector<Vec3>& in, std::vector<Vec3>& out) const {
    if (in.empty()) return;
    stack_.map(in.front().data(), out.front().data(), in.size());
  }

  // Conforming split: a triangle with k split edges becomes k+1 triangles, same winding.
  void subdivide(const std::unordered_map<std::uint64_t, std::uint32_t>& split) {
    if (split.empty()) {
      std::fill(fresh_.begin(), fresh_.end(), 0);
      return;
    }
    std::vector<Tri> out;
    std::vector<unsigned char> fresh;
    out.reserve(tris_.size() + 3 * split.size());
    fresh.reserve(out.capacity());
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      out.push_back({a, b, c});
      fresh.push_back(1);
    };
    for (const Tri& tr : tris_) {
      std::uint32_t m[3];
      int count = 0;
      for (int c = 0; c < 3; ++c) {
        const auto it = split.find(edge_key(tr[c], tr[(c + 1) % 3]));
        m[c] = it == split.end() ? UINT32_MAX : it->second;
        count += it != split.end();
      }
      if (count == 0) {
        out.push_back(tr);
        fresh.push_back(0);
        continue;
      }
      if (count == 3) {
        emit(tr[0], m[0], m[2]);
        emit(m[0], tr[1], m[1]);
        emit(m[2], m[1], tr[2]);
        emit(m[0], m[1], m[2]);
        continue;
      }
      // Rotate so that edge 0 (v0 -> v1) is split, and for two splits edge 1 (v1 -> v2) too when possible.
      int r = 0;
      if (count == 1) {
        while (m[r] == UINT32_MAX) ++r;
      } else {
        while (!(m[r] != UINT32_MAX && m[(r + 1) % 3] != UINT32_MAX)) ++r;
      }
      const std::uint32_t v0 = tr[r], v1 = tr[(r + 1) % 3], v2 = tr[(r + 2) % 3];
      const std::uint32_t m0 = m[r], m1 = m[(r + 1) % 3];
      if (count == 1) {
        emit(v0, m0, v2);
        emit(m0, v1, v2);
      } else {
        emit(m0, v1, m1);
        // Quad v0, m0, m1, v2: cut along the shorter diagonal (deformed lengths).
        if ((ys_[v0] - ys_[m1]).squaredNorm() <= (ys_[m0] - ys_[v2]).squaredNorm()) {
          emit(v0, m0, m1);
          emit(v0, m1, v2);
        } else {
          emit(v0, m0, v2);
          emit(m0, m1, v2);
        }
      }
    }
    tris_.swap(out);
    fresh_.swap(fresh);
  }

  const kernel::DeformationStack& stack_;
  std::vector<Vec3> xs_, ys_;
  std::vector<Tri> tris_;
  std::vector<unsigned char> fresh_;
};

std::string stage_label(const kernel::DeformationStack& stack, std::size_t i) {
  const std::string& name = stack.stage(i).name();
  return "stage " + std::to_string(i) + (name.empty() ? "" : " (" + name + ")");
}

}  // namespace

std::string_view to_string(WarpStatus s) {
  switch (s) {
    case WarpStatus::Ok: return "ok";
    case WarpStatus::InvalidMap: return "invalid_map";
    case WarpStatus::SolidOutsideLattice: return "solid_outside_lattice";
    case WarpStatus::SelfIntersecting: return "self_intersecting";
    case WarpStatus::TooManyTriangles: return "too_many_triangles";
  }
  return "invalid_map";
}

WarpResult warp_mesh(const MeshSolid& solid, const kernel::DeformationStack& stack, const WarpOptions& options) {
  if (options.max_rounds < 0 || options.max_intersection_rounds < 0)
    throw kernel::InvalidArgument("warp_mesh: max_rounds and max_intersection_rounds must be >= 0");
  if (!(options.tolerance >= 0.0) && !(options.tolerance <= 0.0))
    throw kernel::InvalidArgument("warp_mesh: tolerance is not a number");
  WarpResult result;
  WarpReport& rep = result.report;
  const TriangleMesh& mesh = solid.mesh();
  rep.triangles_in = mesh.triangles.size();
  auto progress = [&](double f) {
    if (options.progress && !options.progress(f)) throw Cancelled();
  };
  // A zero-area input triangle (coincident or collinear vertices) stays degenerate under any map, and CGAL's
  // self-intersection test reports it as intersecting itself: refining it only multiplies it. The mesh readers
  // drop such faces; a mesh built in code must not have them.
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3& a = mesh.vertices[tri[0]];
    if ((mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a) == Vec3::Zero())
      throw kernel::InvalidArgument("warp_mesh: triangle " + std::to_string(t) + " has zero area (vertices " +
                                    std::to_string(tri[0]) + ", " + std::to_string(tri[1]) + ", " +
                                    std::to_string(tri[2]) + " near " + format_point(a) +
                                    "); remove degenerate faces first");
  }

  // The map must be certified valid, and the solid must lie inside every global stage's box.
  const kernel::StackReport cert = stack.certify();
  rep.verdict = cert.verdict;
  if (cert.verdict != kernel::Verdict::Valid) {
    rep.status = WarpStatus::InvalidMap;
    for (std::size_t i = 0; i < cert.stages.size(); ++i) {
      const auto& s = cert.stages[i];
      if (s.verdict == kernel::Verdict::Valid) continue;
      rep.message = stage_label(stack, i) + " is not certified valid: " + std::string(kernel::to_string(s.verdict));
      if (!s.folds.empty())
        rep.message += " at " + format_point(s.folds.front().point) + ", det J = " + std::to_string(s.folds.front().det);
      if (!s.rule.empty()) rep.message += " (rule: " + s.rule + ")";
      break;
    }
    return result;
  }
  for (const StageFit& f : check_solid_fits(solid, stack)) {
    if (f.fits) continue;
    rep.status = WarpStatus::SolidOutsideLattice;
    rep.verdict = kernel::Verdict::SolidOutsideLattice;
    rep.message = "the solid crosses the box of global " + stage_label(stack, f.stage) + " (" + describe_misfit(f) + ")";
    return result;
  }
  progress(0.02);

  // Slivers of the input (CAD tessellators leave needles along fillets and T-junctions) would cross their
  // neighbours once bent; they are collapsed or flipped on the source mesh first, moving no vertex farther than
  // kSliverCollapseFraction of the bounding-box diagonal, far below any chordal tolerance. The exact volume
  // below still comes from the original triangles.
  TriangleMesh cleaned;
  const TriangleMesh* source = &mesh;
  if (count_slivers(mesh) > 0) {
    constexpr double kSliverCollapseFraction = 1e-6;
    Box3 b;
    for (const Vec3& v : mesh.vertices) b.extend(v);
    cleaned = mesh;
    rep.slivers_removed = remove_slivers(cleaned, kSliverCollapseFraction * b.diagonal());
    source = &cleaned;
  }
  Refiner ref(*source, stack);
  double tol = options.tolerance;
  if (!(tol > 0.0)) {
    Box3 b;
    for (const Vec3& y : ref.deformed()) b.extend(y);
    tol = WarpOptions::kDefaultRelativeTolerance * b.diagonal();
  }
  rep.tolerance = tol;
  auto refine = [&](int max_rounds, double p0, double p1) {
    for (int r = 0; r < max_rounds; ++r) {
      if (ref.triangles().size() > options.max_triangles) return false;
      progress(p0 + (p1 - p0) * (1.0 - std::exp2(-r)));
      const std::size_t split = ref.refine_round(tol, options.max_triangles);
      if (split == Refiner::kOverCap) return false;
      ++rep.rounds;
      if (split == 0) return true;
    }
    return ref.triangles().size() <= options.max_triangles;
  };
  if (!refine(options.max_rounds, 0.05, 0.6)) {
    rep.status = WarpStatus::TooManyTriangles;
    rep.message = "refinement to a chordal tolerance of " + std::to_string(tol) + " needs more than " +
                  std::to_string(options.max_triangles) + " triangles";
    return result;
  }

  for (;;) {
    TriangleMesh out = ref.result();
    if (options.float32_vertices) {
      for (Vec3& y : out.vertices)
        for (int c = 0; c < 3; ++c) y[c] = static_cast<double>(static_cast<float>(y[c]));
    }
    progress(0.7);
    MeshCheck check;
    if (options.check_self_intersections) {
      check = check_mesh(out);
    } else {
      std::size_t nm_edges = 0, inconsistent = 0;
      check_mesh_combinatorics(out, check.boundary_edges, nm_edges, check.non_manifold_vertices, inconsistent,
                               check.first_problem);
      check.closed = check.boundary_edges == 0;
      check.manifold = nm_edges == 0 && check.non_manifold_vertices == 0;
      check.volume = signed_volume(out);
      check.outward = check.closed && check.manifold && inconsistent == 0 && check.volume > 0.0;
    }
    rep.closed = check.closed;
    rep.manifold = check.manifold;
    rep.outward = check.outward;
    rep.self_intersections = check.self_intersections;
    rep.volume_mesh = check.volume;
    if (check.self_intersections == 0 || rep.intersection_rounds >= options.max_intersection_rounds) {
      if (check.self_intersections > 0) {
        rep.status = WarpStatus::SelfIntersecting;
        rep.message = "the warped mesh still self-intersects after " + std::to_string(rep.intersection_rounds) +
                      " extra refinements: " + check.first_problem;
      }
      result.mesh = std::move(out);
      break;
    }
    // Refine the intersecting triangles (their neighbours get conforming splits), then settle the tolerance again.
    ++rep.intersection_rounds;
    ref.split_triangles(self_intersecting_triangles(out));
    if (!refine(options.max_rounds, 0.75, 0.8)) {
      rep.status = WarpStatus::TooManyTriangles;
      rep.message = "removing self-intersections needs more than " + std::to_string(options.max_triangles) + " triangles";
      return result;
    }
  }
  rep.triangles_out = result.mesh.triangles.size();
  rep.vertices_out = result.mesh.vertices.size();
  progress(0.85);
  rep.max_chordal_error = ref.max_deviation();
  if (options.compute_exact_volume) {
    MassOptions mo;
    const MeshMassReport mass = mesh_mass_properties(mesh, stack, mo);
    rep.volume_exact = mass.properties.volume;
    rep.volume_exact_error = mass.properties.error_estimate;
  }
  if (rep.status == WarpStatus::Ok && !(rep.closed && rep.manifold && rep.outward)) {
    // Conforming splits of a closed outward mesh cannot open or turn it; reaching this is a bug, reported.
    rep.status = WarpStatus::SelfIntersecting;
    rep.message = "the warped mesh failed the solid checks: closed " + std::to_string(rep.closed) + ", manifold " +
                  std::to_string(rep.manifold) + ", outward " + std::to_string(rep.outward);
  }
  progress(1.0);
  return result;
}

}  // namespace ffd::solids
