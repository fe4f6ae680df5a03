// Adaptive warping of mesh solids (see ffd/solids/mesh/warp.hpp). The refinement works on plain arrays: source positions
// (for mapping midpoints through the stack), deformed positions, triangles; each round tests only the triangles
// created by the previous one, maps the midpoints and centroids it needs in one batch, and splits conformingly.
#include "ffd/solids/mesh/warp.hpp"

#include "ffd/solids/mesh/mass.hpp"
#include "ffd/solids/mesh/repair.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <unordered_set>

namespace ffd::solids {
namespace {

using Tri = std::array<std::uint32_t, 3>;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
}

// Longest-edge bisection (Rivara, "Algorithms for refining triangular grids suitable for adaptive and multigrid
// techniques", IJNME 1984; the 4T-LE partition): every triangle that is split is bisected at the midpoint of
// its longest edge, measured in the SOURCE (where the triangle is flat and its shape is what the refinement
// controls), and the midpoints of its other split edges are joined to that midpoint. A triangle with a split
// edge therefore always has its longest edge split too (the closure below), so refinement never cuts a triangle
// from a short edge. Repeated splits from short edges (the former "split the marked edges, cut the rest along
// the shorter diagonal" closure) made needles that never got shorter: near the C0 seam of a local lattice their
// centroids kept deviating, each round split them again from the same two far vertices, and the new midpoints
// converged onto existing ones until float32 output made them coincide (the "triangles N and N" refusals of
// docs/warp-refinement.md). Longest-edge bisection keeps every angle above a fixed fraction of the source
// triangle's smallest angle, so sizes shrink geometrically and no triangle degenerates.
/// A flat image triangle whose normal is farther than this from the mapped normal (cof(J) n) gets split. The
/// PL image of a valid map converges to it (normals included) as the triangles shrink with bounded shape; 60
/// degrees leaves room for the kink of a C0 seam while catching triangles turned over or on edge.
constexpr double kMaxNormalTurnDegrees = 60.0;

/// count_slivers' test for one triangle: a needle (longest / shortest edge above kSliverNeedleRatio) or a cap
/// (an angle above kSliverCapDegrees).
bool is_sliver(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 p[3] = {a, b, c};
  const double cap_cos = std::cos(kSliverCapDegrees * M_PI / 180.0);
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
    const double lu = u.norm(), den = lu * v.norm();
    lo = std::min(lo, lu);
    hi = std::max(hi, lu);
    if (den > 0.0 && u.dot(v) / den < cap_cos) return true;
  }
  return !(hi <= kSliverNeedleRatio * lo);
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

  /// One round: test the fresh triangles' edges and centroids; split what deviates (with the longest-edge
  /// closure). Returns edges split, or kOverCap without splitting when the result would hold more than
  /// max_triangles (each split edge of a closed mesh adds two triangles).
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
    for (std::size_t e = 0; e < keys.size(); ++e) mid_src[e] = midpoint(keys[e]);
    map_points(mid_src, mid_img);
    std::vector<std::uint64_t> marked;
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const auto a = key_a(keys[e]), b = key_b(keys[e]);
      if ((mid_img[e] - 0.5 * (ys_[a] + ys_[b])).norm() > tol) marked.push_back(keys[e]);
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
      if ((cen_img[i] - flat).norm() > tol || !normal_follows_map(tr, cen_src[i])) marked.push_back(longest_edge_key(tr));
    }
    return split_edges(std::move(marked), max_triangles);
  }

  /// Splits every edge of the given triangles (used against self-intersections), with the closure. Returns
  /// edges split, or kOverCap without splitting when the result would exceed max_triangles.
  std::size_t split_triangles(const std::vector<std::uint32_t>& ids, std::size_t max_triangles) {
    std::vector<std::uint64_t> marked;
    for (std::uint32_t t : ids) {
      const Tri& tr = tris_[t];
      for (int c = 0; c < 3; ++c) marked.push_back(edge_key(tr[c], tr[(c + 1) % 3]));
    }
    return split_edges(std::move(marked), max_triangles);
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
    for (std::size_t e = 0; e < keys.size(); ++e) src[e] = midpoint(keys[e]);
    for (std::size_t t = 0; t < tris_.size(); ++t)
      src[keys.size() + t] = (xs_[tris_[t][0]] + xs_[tris_[t][1]] + xs_[tris_[t][2]]) / 3.0;
    map_points(src, img);
    double worst = 0.0;
    for (std::size_t e = 0; e < keys.size(); ++e)
      worst = std::max(worst, (img[e] - 0.5 * (ys_[key_a(keys[e])] + ys_[key_b(keys[e])])).norm());
    for (std::size_t t = 0; t < tris_.size(); ++t) {
      const Tri& tr = tris_[t];
      worst = std::max(worst, (img[keys.size() + t] - (ys_[tr[0]] + ys_[tr[1]] + ys_[tr[2]]) / 3.0).norm());
    }
    return worst;
  }

  TriangleMesh result() const {
    TriangleMesh m;
    m.vertices = ys_;
    m.triangles = tris_;
    return m;
  }

 private:
  static std::uint32_t key_a(std::uint64_t k) { return static_cast<std::uint32_t>(k >> 32); }
  static std::uint32_t key_b(std::uint64_t k) { return static_cast<std::uint32_t>(k & 0xffffffffu); }
  Vec3 midpoint(std::uint64_t k) const { return 0.5 * (xs_[key_a(k)] + xs_[key_b(k)]); }

  /// Corner c such that edge c (corner c to c+1) is the triangle's longest in the source; ties go to the
  /// smallest edge key, so both triangles of a mesh agree on which of two equal edges is "the" longest.
  int longest_corner(const Tri& tr) const {
    int best = 0;
    double best_len = -1.0;
    std::uint64_t best_key = 0;
    for (int c = 0; c < 3; ++c) {
      const double l = (xs_[tr[c]] - xs_[tr[(c + 1) % 3]]).squaredNorm();
      const std::uint64_t k = edge_key(tr[c], tr[(c + 1) % 3]);
      if (l > best_len || (l == best_len && k < best_key)) {
        best = c;
        best_len = l;
        best_key = k;
      }
    }
    return best;
  }
  std::uint64_t longest_edge_key(const Tri& tr) const {
    const int c = longest_corner(tr);
    return edge_key(tr[c], tr[(c + 1) % 3]);
  }

  /// Whether the flat image triangle faces the way the map turns the source triangle's normal: within
  /// kMaxNormalTurnDegrees of cof(J) n at the centroid or at one of the corners (J jumps across the seam of a
  /// local lattice, where a triangle that straddles it is a blend of the two sides). The chordal test alone
  /// misses a thin triangle whose image is flipped over within the tolerance (in a face the map keeps plane,
  /// such as the bottom of a plate sheared sideways), and a flipped triangle overlaps its neighbours.
  ///
  /// Slivers of the source (needles and caps in the sense of kSliverNeedleRatio and kSliverCapDegrees that the
  /// sliver removal left) are exempt: bisection keeps their shape, so their image normal, off by about the
  /// map's curvature times their aspect ratio, would never settle; the chordal test and the solid check still
  /// hold them.
  bool normal_follows_map(const Tri& tr, const Vec3& centroid) const {
    if (is_sliver(xs_[tr[0]], xs_[tr[1]], xs_[tr[2]])) return true;
    const Vec3 n_src = (xs_[tr[1]] - xs_[tr[0]]).cross(xs_[tr[2]] - xs_[tr[0]]);
    const Vec3 n_img = (ys_[tr[1]] - ys_[tr[0]]).cross(ys_[tr[2]] - ys_[tr[0]]);
    const double len = n_img.norm();
    if (!(len > 0.0)) return false;
    const double cos_limit = std::cos(kMaxNormalTurnDegrees * M_PI / 180.0);
    const Vec3 samples[4] = {centroid, xs_[tr[0]], xs_[tr[1]], xs_[tr[2]]};
    for (const Vec3& p : samples) {
      // cof(J) n = det J J^-T n; det J > 0 where the stack is certified, so J^-T n has the same direction.
      const Vec3 n_true = stack_.jacobian(p).inverse().transpose() * n_src;
      const double d = n_true.norm();
      if (d > 0.0 && n_img.dot(n_true) >= cos_limit * len * d) return true;
    }
    return false;
  }

  /// Marks `marked` plus the longest edge of every triangle that has a marked edge (transitively), checks the
  /// cap, maps the new midpoints and subdivides.
  std::size_t split_edges(std::vector<std::uint64_t> marked, std::size_t max_triangles) {
    std::sort(marked.begin(), marked.end());
    marked.erase(std::unique(marked.begin(), marked.end()), marked.end());
    if (marked.empty()) {
      std::fill(fresh_.begin(), fresh_.end(), 0);
      return 0;
    }
    // Edge -> triangles, as a sorted list (16 bytes per half-edge; no hash table).
    std::vector<std::pair<std::uint64_t, std::uint32_t>> incident;
    incident.reserve(3 * tris_.size());
    for (std::size_t t = 0; t < tris_.size(); ++t)
      for (int c = 0; c < 3; ++c)
        incident.emplace_back(edge_key(tris_[t][c], tris_[t][(c + 1) % 3]), static_cast<std::uint32_t>(t));
    std::sort(incident.begin(), incident.end());
    std::unordered_set<std::uint64_t> split(marked.begin(), marked.end());
    std::vector<std::uint64_t> queue = std::move(marked);
    while (!queue.empty()) {
      const std::uint64_t k = queue.back();
      queue.pop_back();
      auto it = std::lower_bound(incident.begin(), incident.end(), std::make_pair(k, std::uint32_t(0)));
      for (; it != incident.end() && it->first == k; ++it) {
        const std::uint64_t l = longest_edge_key(tris_[it->second]);
        if (split.insert(l).second) queue.push_back(l);
      }
    }
    incident.clear();
    incident.shrink_to_fit();
    if (tris_.size() + 2 * split.size() > max_triangles) return kOverCap;
    std::vector<std::uint64_t> keys(split.begin(), split.end());
    std::sort(keys.begin(), keys.end());  // deterministic vertex numbering
    std::vector<Vec3> mid_src(keys.size()), mid_img(keys.size());
    for (std::size_t e = 0; e < keys.size(); ++e) mid_src[e] = midpoint(keys[e]);
    map_points(mid_src, mid_img);
    std::unordered_map<std::uint64_t, std::uint32_t> index;
    index.reserve(keys.size());
    for (std::size_t e = 0; e < keys.size(); ++e) {
      index.emplace(keys[e], static_cast<std::uint32_t>(xs_.size()));
      xs_.push_back(mid_src[e]);
      ys_.push_back(mid_img[e]);
    }
    subdivide(index);
    return keys.size();
  }

  void map_points(const std::vector<Vec3>& in, std::vector<Vec3>& out) const {
    if (in.empty()) return;
    stack_.map(in.front().data(), out.front().data(), in.size());
  }

  // The 4T-LE partition: a triangle with its longest edge split is bisected there; each other split edge's
  // midpoint is joined to the longest edge's midpoint. 1, 2 or 3 split edges give 2, 3 or 4 triangles, same
  // winding. The closure guarantees that a triangle with any split edge has its longest edge split.
  void subdivide(const std::unordered_map<std::uint64_t, std::uint32_t>& split) {
    std::vector<Tri> out;
    std::vector<unsigned char> fresh;
    out.reserve(tris_.size() + 2 * split.size());
    fresh.reserve(out.capacity());
    auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      out.push_back({a, b, c});
      fresh.push_back(1);
    };
    for (const Tri& tr : tris_) {
      const int r = longest_corner(tr);
      const std::uint32_t v0 = tr[r], v1 = tr[(r + 1) % 3], v2 = tr[(r + 2) % 3];
      const auto it0 = split.find(edge_key(v0, v1));
      if (it0 == split.end()) {
        out.push_back(tr);
        fresh.push_back(0);
        continue;
      }
      const std::uint32_t m0 = it0->second;
      const auto it1 = split.find(edge_key(v1, v2)), it2 = split.find(edge_key(v2, v0));
      // Half (m0, v1, v2), with edge v1 -> v2.
      if (it1 == split.end()) {
        emit(m0, v1, v2);
      } else {
        emit(m0, v1, it1->second);
        emit(it1->second, v2, m0);
      }
      // Half (v0, m0, v2), with edge v2 -> v0.
      if (it2 == split.end()) {
        emit(v0, m0, v2);
      } else {
        emit(m0, v2, it2->second);
        emit(it2->second, v0, m0);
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

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string format_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

}  // namespace

std::string_view to_string(WarpStatus s) {
  switch (s) {
    case WarpStatus::Ok: return "ok";
    case WarpStatus::InvalidMap: return "invalid_map";
    case WarpStatus::SolidOutsideLattice: return "solid_outside_lattice";
    case WarpStatus::SelfIntersecting: return "self_intersecting";
    case WarpStatus::TooManyTriangles: return "too_many_triangles";
    case WarpStatus::TimeLimit: return "time_limit";
  }
  return "invalid_map";
}

WarpResult warp_mesh(const MeshSolid& solid, const kernel::DeformationStack& stack, const WarpOptions& options) {
  if (options.max_rounds < 0 || options.max_intersection_rounds < 0)
    throw kernel::InvalidArgument("warp_mesh: max_rounds and max_intersection_rounds must be >= 0");
  if (!(options.tolerance >= 0.0) && !(options.tolerance <= 0.0))
    throw kernel::InvalidArgument("warp_mesh: tolerance is not a number");
  const auto t0 = std::chrono::steady_clock::now();
  if (std::isnan(options.max_seconds)) throw kernel::InvalidArgument("warp_mesh: max_seconds is not a number");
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
  const SolidValidity validity = certify_for(stack, &solid);
  rep.verdict = validity.verdict;
  if (!validity.valid()) {
    rep.status = validity.certificate.verdict != kernel::Verdict::Valid ? WarpStatus::InvalidMap
                                                                          : WarpStatus::SolidOutsideLattice;
    rep.message = validity.message(stack);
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
  std::size_t pairs_left = 0;
  int round = 0;
  auto report_round = [&](std::size_t split, bool checked) {
    if (!options.on_round) return;
    WarpRoundInfo info;
    info.round = round;
    info.triangles = ref.triangles().size();
    info.split_edges = split;
    info.pairs_left = pairs_left;
    info.checked = checked;
    if (!options.on_round(info)) throw Cancelled();
  };
  auto out_of_time = [&] { return options.max_seconds > 0.0 && seconds_since(t0) > options.max_seconds; };
  auto time_limit = [&](const std::string& during) {
    rep.status = WarpStatus::TimeLimit;
    rep.message = "the warp took more than " + format_seconds(options.max_seconds) + " (" + during + ", " +
                  std::to_string(ref.triangles().size()) + " triangles after " + std::to_string(round) + " rounds)";
    rep.seconds = seconds_since(t0);
    return result;
  };
  // Returns false when a round would exceed the triangle cap; `timed_out` is set when the time is up.
  bool timed_out = false;
  auto refine = [&](int max_rounds, double p0, double p1) {
    for (int r = 0; r < max_rounds; ++r) {
      if (out_of_time()) {
        timed_out = true;
        return true;
      }
      progress(p0 + (p1 - p0) * (1.0 - std::exp2(-r)));
      const std::size_t split = ref.refine_round(tol, options.max_triangles);
      if (split == Refiner::kOverCap) return false;
      ++rep.rounds;
      ++round;
      report_round(split, false);
      if (split == 0) return true;
    }
    return true;
  };
  if (!refine(options.max_rounds, 0.05, 0.6)) {
    rep.status = WarpStatus::TooManyTriangles;
    rep.message = "refinement to a chordal tolerance of " + std::to_string(tol) + " needs more than " +
                  std::to_string(options.max_triangles) + " triangles";
    rep.seconds = seconds_since(t0);
    return result;
  }
  if (timed_out) return time_limit("refining to the chordal tolerance");

  for (;;) {
    if (out_of_time()) return time_limit("before the solid check");
    TriangleMesh out = ref.result();
    if (options.float32_vertices) {
      for (Vec3& y : out.vertices)
        for (int c = 0; c < 3; ++c) y[c] = static_cast<double>(static_cast<float>(y[c]));
    }
    progress(0.7);
    MeshCheck check;
    std::vector<std::uint32_t> intersecting;
    if (options.check_self_intersections) {
      check = check_mesh(out, &intersecting);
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
    rep.degenerate_triangles = check.degenerate_triangles;
    rep.volume_mesh = check.volume;
    pairs_left = check.self_intersections + check.degenerate_triangles;
    report_round(0, true);
    if (pairs_left == 0 || rep.intersection_rounds >= options.max_intersection_rounds) {
      if (pairs_left > 0) {
        rep.status = WarpStatus::SelfIntersecting;
        rep.message = "the warped mesh still self-intersects after " + std::to_string(rep.intersection_rounds) +
                      " extra refinements: " + check.first_problem;
      }
      result.mesh = std::move(out);
      break;
    }
    out = TriangleMesh();
    // Refine the intersecting triangles (their neighbours get conforming splits), then settle the tolerance again.
    ++rep.intersection_rounds;
    const std::size_t split = ref.split_triangles(intersecting, options.max_triangles);
    ++round;
    if (split != Refiner::kOverCap) report_round(split, false);
    if (split == Refiner::kOverCap || !refine(options.max_rounds, 0.75, 0.8)) {
      rep.status = WarpStatus::TooManyTriangles;
      rep.message = "removing self-intersections needs more than " + std::to_string(options.max_triangles) +
                    " triangles (" + check.first_problem + ")";
      rep.seconds = seconds_since(t0);
      return result;
    }
    if (timed_out) return time_limit("removing self-intersections (" + check.first_problem + ")");
  }
  rep.triangles_out = result.mesh.triangles.size();
  rep.vertices_out = result.mesh.vertices.size();
  progress(0.85);
  rep.max_chordal_error = ref.max_deviation();
  if (options.compute_exact_volume) {
    MassOptions mo;
    mo.assume_valid = true;  // certified above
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
  rep.seconds = seconds_since(t0);
  progress(1.0);
  return result;
}

}  // namespace ffd::solids
