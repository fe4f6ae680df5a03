// Local-lattice warps of the real mesh fixtures (docs/warp-refinement.md): certified edits that cut the part
// must warp to closed, 2-manifold, outward meshes with no self-intersections and no degenerate triangles,
// within the time budget. The reproductions of the local-lattice failures (a bracket's counterbore crossed by
// the lattice's C0 seam; the holdout-style L-bracket's corner), the refusal paths of the budget (triangle cap,
// time limit, progress per round), the degenerate-triangle report of check_mesh, and a fast subset of the
// sweep of scripts/warp_sweep.py.
#include "ffd/io/mesh/file.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh/repair.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/mesh/warp.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <chrono>
#include <string>
#include <vector>

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Vec3;
using ffd::solids::MeshSolid;
using ffd::solids::WarpOptions;
using ffd::solids::WarpStatus;

namespace {

const std::string kData = std::string(FFD_TEST_DATA_DIR) + "/mesh/";

/// Every fixture warp must end within this (the budget of docs/warp-refinement.md, on 2 shared cores; the
/// fixtures take well under a second, so a slow test machine still has a wide margin).
constexpr double kFixtureSeconds = 5.0;

struct Move {
  int i, j, k;
  Vec3 d;
};

/// A tricubic lattice on the box [lo, hi] (local: its outer layer stays at rest) with interior points moved.
DeformationStack local_stack(const Vec3& lo, const Vec3& hi, const std::vector<Move>& moves) {
  BernsteinLattice lat(Frame::axis_aligned(lo, hi), {3, 3, 3});
  for (const Move& m : moves) lat.set_control_point(m.i, m.j, m.k, lat.control_point(m.i, m.j, m.k) + m.d);
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(lat));
  return s;
}

std::vector<Move> interior(const Vec3& d) {
  std::vector<Move> out;
  for (int i = 1; i <= 2; ++i)
    for (int j = 1; j <= 2; ++j)
      for (int k = 1; k <= 2; ++k) out.push_back({i, j, k, d});
  return out;
}

MeshSolid fixture(const std::string& name) {
  ffd::io::MeshReadResult r = ffd::io::read_mesh(kData + name);
  return MeshSolid(std::move(r.mesh), r.report.repair.shells);
}

/// Warps as `ffd warp` does for a binary STL (float32 output checked), and requires a valid solid in time.
void require_warps(const MeshSolid& solid, const DeformationStack& stack) {
  REQUIRE(stack.certify().verdict == ffd::kernel::Verdict::Valid);
  WarpOptions o;
  o.float32_vertices = true;
  o.compute_exact_volume = false;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = ffd::solids::warp_mesh(solid, stack, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.report.message);
  REQUIRE(r.report.ok());
  CHECK(r.report.degenerate_triangles == 0);
  CHECK(secs < kFixtureSeconds);
  const auto check = ffd::solids::check_mesh(r.mesh);  // independent re-check of what is returned
  INFO(check.first_problem);
  CHECK(check.ok());
}

}  // namespace

TEST_CASE("mesh_warp_local: the bracket's counterbore crossed by a local lattice warps for +1 to +4 mm",
          "[solids][mesh_warp][local]") {
  // The lattice box cuts the counterbore's floor (a fan of long triangles) along y = 9: the C0 seam. Before
  // longest-edge bisection, +2 mm to +4 mm made needle chains whose midpoints met in float32
  // ("triangles 10168 and 10168") and a refusal after 39 s and 580 MB.
  const MeshSolid solid = fixture("bracket.off");
  for (double dx : {1.0, 2.0, 3.0, 4.0}) {
    INFO("control point (1,1,1) moved by +" << dx << " mm");
    require_warps(solid, local_stack({22, 9, -4.8}, {44, 22, 20.8}, {{1, 1, 1, Vec3(dx, 0, 0)}}));
  }
}

TEST_CASE("mesh_warp_local: the holdout-style L-bracket's corner lattice warps for every edit of the report",
          "[solids][mesh_warp][local]") {
  const MeshSolid solid = fixture("holdout_bracket.off");
  const Vec3 lo(45, 25, -6), hi(72, 52, 12);
  SECTION("one interior point +1 mm and +3 mm") {
    require_warps(solid, local_stack(lo, hi, {{1, 1, 1, Vec3(1, 0, 0)}}));
    require_warps(solid, local_stack(lo, hi, {{1, 1, 1, Vec3(3, 0, 0)}}));
  }
  SECTION("all eight by (+2, +2, 0), (+3, +3, 0), (+6, +6, 0), (+2, +2, +0.7)") {
    // (+6, +6, 0) once left flipped thin triangles on the plate's bottom (the map keeps z = 0 plane there) and
    // (+2, +2, +0.7) reported intersections outside the box, where the map is the identity.
    for (const Vec3& d : {Vec3(2, 2, 0), Vec3(3, 3, 0), Vec3(6, 6, 0), Vec3(2, 2, 0.7)}) {
      INFO("move " << d.transpose());
      require_warps(solid, local_stack(lo, hi, interior(d)));
    }
  }
  SECTION("one interior point +25 mm (certified, det J >= 0.658): no runaway") {
    require_warps(solid, local_stack(lo, hi, {{1, 1, 1, Vec3(25, 0, 0)}}));
  }
}

TEST_CASE("mesh_warp_local: the budget refuses in time, naming what ran out, and reports each round",
          "[solids][mesh_warp][local]") {
  const MeshSolid solid = fixture("holdout_bracket.off");
  const auto stack = local_stack({45, 25, -6}, {72, 52, 12}, {{1, 1, 1, Vec3(25, 0, 0)}});
  SECTION("triangle cap") {
    WarpOptions o;
    o.max_triangles = solid.mesh().triangles.size() + 10;
    const auto r = ffd::solids::warp_mesh(solid, stack, o);
    CHECK(r.report.status == WarpStatus::TooManyTriangles);
    CHECK(r.report.message.find(std::to_string(o.max_triangles)) != std::string::npos);
    CHECK(r.mesh.triangles.empty());
  }
  SECTION("time limit") {
    WarpOptions o;
    o.max_seconds = 1e-9;  // gone before the first round
    const auto r = ffd::solids::warp_mesh(solid, stack, o);
    CHECK(r.report.status == WarpStatus::TimeLimit);
    CHECK(ffd::solids::to_string(r.report.status) == "time_limit");
    CHECK(r.report.message.find("took more than") != std::string::npos);
  }
  SECTION("one call per round, in order, ending with the check that found nothing left") {
    std::vector<ffd::solids::WarpRoundInfo> seen;
    WarpOptions o;
    o.compute_exact_volume = false;
    o.on_round = [&](const ffd::solids::WarpRoundInfo& i) {
      seen.push_back(i);
      return true;
    };
    const auto r = ffd::solids::warp_mesh(solid, stack, o);
    REQUIRE(r.report.ok());
    REQUIRE(seen.size() >= 2);
    for (std::size_t n = 1; n < seen.size(); ++n) {
      CHECK(seen[n].round >= seen[n - 1].round);
      CHECK(seen[n].triangles >= seen[n - 1].triangles);
    }
    CHECK(seen.back().checked);
    CHECK(seen.back().pairs_left == 0);
    CHECK(seen.back().triangles == r.report.triangles_out);
  }
  SECTION("returning false cancels") {
    WarpOptions o;
    o.on_round = [](const ffd::solids::WarpRoundInfo&) { return false; };
    CHECK_THROWS_AS(ffd::solids::warp_mesh(solid, stack, o), ffd::solids::Cancelled);
  }
}

TEST_CASE("check_mesh: a zero-area triangle is reported as degenerate, not as a triangle crossing itself",
          "[solids][mesh_warp][local]") {
  // A closed cube whose edge (a, b) is split at its midpoint m on one side only, closed by the collinear
  // triangle (m, a, b): combinatorially a closed 2-manifold, geometrically a zero-area face.
  ffd::solids::TriangleMesh m = ffd::solids::box_mesh({0, 0, 0}, {1, 1, 1}, 1);
  const auto t = m.triangles[0];
  const std::uint32_t a = t[0], b = t[1], c = t[2];
  const auto mid = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
  m.triangles[0] = {a, mid, c};
  m.triangles.push_back({mid, b, c});
  m.triangles.push_back({mid, a, b});
  const auto check = ffd::solids::check_mesh(m);
  INFO(check.first_problem);
  CHECK(check.closed);
  CHECK(check.degenerate_triangles == 1);
  CHECK_FALSE(check.ok());
  CHECK(check.first_problem.find("1 degenerate triangle") != std::string::npos);
  const std::string self = "triangles " + std::to_string(m.triangles.size() - 1) + " and " +
                           std::to_string(m.triangles.size() - 1);
  CHECK(check.first_problem.find(self) == std::string::npos);
  std::vector<std::uint32_t> listed;
  ffd::solids::check_mesh(m, &listed);
  CHECK(std::find(listed.begin(), listed.end(), m.triangles.size() - 1) != listed.end());
}

namespace {

/// Edit n of scripts/warp_sweep.py, generated the same way (fixtures, box centres, selections, fractions of a
/// cell, directions; the box half size is 0.3 of the part's extent, the part's box that of `lattice fit
/// --margin 1e-9`).
struct SweepEdit {
  std::string fixture;
  DeformationStack stack;
};

SweepEdit sweep_edit(int n) {
  static const char* const kFixtures[] = {"bracket.off", "freecad_part.off", "rounded_bin.stl", "holdout_bracket.off"};
  static const Vec3 kCentres[] = {{0.5, 0.5, 0.5}, {1.0, 1.0, 0.5}, {0.0, 0.5, 0.0}, {0.75, 0.25, 1.0}, {0.3, 0.8, 0.3}};
  static const double kFractions[] = {0.005, 0.05, 0.15, 0.30};
  static const Vec3 kDirections[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.577, 0.577, 0.577}, {1, 1, 0}};
  constexpr int kSelections = 3, kPerFixture = 5 * kSelections * 4;
  const int f = n / kPerFixture, ci = n % kPerFixture / (kSelections * 4), si = n % (kSelections * 4) / 4, fi = n % 4;
  const MeshSolid solid = fixture(kFixtures[f]);
  const ffd::kernel::Box3 box = solid.bounds();
  const double pad = 1e-9 * (box.hi - box.lo).maxCoeff();
  const Vec3 lo0 = box.lo - Vec3::Constant(pad), ext = box.hi - box.lo + Vec3::Constant(2 * pad);
  const Vec3 c = lo0 + kCentres[ci].cwiseProduct(ext);
  const Vec3 lo = c - 0.3 * ext, hi = c + 0.3 * ext;
  const Vec3 cell = (hi - lo) / 3.0;
  const Vec3 d = kDirections[(ci + si + fi) % 5];
  const Vec3 move = kFractions[fi] * cell.cwiseProduct(d) / d.norm();
  std::vector<Move> moves;
  if (si == 0) moves = {{1, 1, 1, move}};
  if (si == 1) moves = {{1, 1, 1, move}, {2, 1, 1, move}};
  if (si == 2) moves = interior(move);
  return {kFixtures[f], local_stack(lo, hi, moves)};
}

}  // namespace

TEST_CASE("mesh_warp_local: sweep subset, local lattices cutting each real fixture", "[solids][mesh_warp][sweep]") {
  // The fast part of scripts/warp_sweep.py (which runs all 240 edits through the program): every edit that
  // failed at the head before longest-edge bisection (25, each refused or still running after 5 s), and every
  // 16th of the rest.
  std::vector<int> edits = {30,  34,  35,  46,  58,  59,  67,  75,  78,  79,  82,  91, 94,
                            95, 107, 115, 159, 166, 167, 178, 179, 187, 215, 238, 239};
  for (int n = 0; n < 240; n += 16) edits.push_back(n);
  for (int n : edits) {
    const SweepEdit e = sweep_edit(n);
    INFO("sweep edit " << n << " (" << e.fixture << ")");
    require_warps(fixture(e.fixture), e.stack);
  }
}
