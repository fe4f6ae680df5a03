// Edits of a lattice stage: free control points, drag, volume preservation (edit.hpp, docs/editing.md).
//
// The map of a lattice is linear in its control points: F_P(y) = sum_i B_i(stu(y)) P_i. Moving the free points by
// ΔP moves the image of y by sum_{i free} B_i(stu(y)) ΔP_i, the same basis row for x, y and z. A drag pair asks for
// that motion to be z - F_P(y) (y: the source pushed through the earlier stages, z: the target pulled back through
// the later ones): one c×f system B ΔP = ΔQ per coordinate, solved least-norm (Eigen's complete orthogonal
// decomposition: ΔP = Bᵀ(BBᵀ)⁻¹ΔQ at full row rank, the minimum-norm least-squares solution otherwise).
//
// The volume after the stack is trilinear in the x-, y- and z-arrays of the control net when the stages after the
// edited one keep volume (det J is, and the solid's part outside the box does not move). A volume row couples the
// three coordinates: drag then solves one (3c+1)×3f system, Newton on the volume row; preserve_volume corrects one
// array at a time, which is exact in one pass when the volume is trilinear.
#include "ffd/kernel/stages/bernstein/edit.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ffd::kernel {
namespace {

std::string point_text(const Vec3& p) {
  std::ostringstream s;
  s.precision(10);
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

const BernsteinStage& lattice_stage(const DeformationStack& stack, std::size_t stage, const char* what) {
  if (stage >= stack.size())
    throw InvalidArgument(std::string(what) + ": stage " + std::to_string(stage) + " does not exist (the stack has " +
                          std::to_string(stack.size()) + " stages, numbered from 0)");
  const auto* bs = dynamic_cast<const BernsteinStage*>(&stack.stage(stage));
  if (!bs)
    throw InvalidArgument(std::string(what) + ": stage " + std::to_string(stage) + " is a " +
                          std::string(stack.stage(stage).type()) + " stage; only a bernstein lattice has control points");
  return *bs;
}

// The values of the free points' basis functions at stu (one row of B).
void basis_row(const BernsteinLattice& L, const FreePoints& fp, const Vec3& stu, double* row) {
  const Degree& d = L.degree();
  double bs[kMaxDegree + 1], bt[kMaxDegree + 1], bu[kMaxDegree + 1];
  bernstein_basis(d[0], stu.x(), bs);
  bernstein_basis(d[1], stu.y(), bt);
  bernstein_basis(d[2], stu.z(), bu);
  for (std::size_t c = 0; c < fp.indices.size(); ++c) {
    const int idx = fp.indices[c];
    const int k = idx % (d[2] + 1), j = (idx / (d[2] + 1)) % (d[1] + 1), i = idx / ((d[2] + 1) * (d[1] + 1));
    row[c] = bs[i] * bt[j] * bu[k];
  }
}

std::string pair_name(const std::vector<DragPair>& pairs, int i) {
  return pairs[i].label.empty() ? "pair " + std::to_string(i + 1) : pairs[i].label;
}

double norm_of(const std::vector<Vec3>& v) {
  double s = 0.0;
  for (const Vec3& p : v) s += p.squaredNorm();
  return std::sqrt(s);
}

}  // namespace

FreePoints free_control_points(const BernsteinLattice& L, int rest_layers) {
  const Degree& d = L.degree();
  const RestLayers r = L.rest_layers();
  FreePoints fp;
  const bool undeformed = r.layers[0] == d[0] + 1;
  for (int f = 0; f < 6; ++f) {
    const int dir = f / 2;
    int keep;
    if (rest_layers >= 0) {
      keep = rest_layers;
    } else if (undeformed) {
      keep = d[dir] >= 2 ? 1 : 0;
    } else if (!r.is_local()) {
      keep = 0;
    } else {
      keep = std::min(r.layers[f], 2);
    }
    fp.kept[f] = std::min(keep, d[dir] + 1);
  }
  for (int i = fp.kept[0]; i <= d[0] - fp.kept[1]; ++i)
    for (int j = fp.kept[2]; j <= d[1] - fp.kept[3]; ++j)
      for (int k = fp.kept[4]; k <= d[2] - fp.kept[5]; ++k) fp.indices.push_back(L.index(i, j, k));
  if (fp.indices.empty()) {
    std::ostringstream s;
    s << "no control point is free: degree (" << d[0] << ", " << d[1] << ", " << d[2] << ") keeping ";
    if (rest_layers >= 0)
      s << rest_layers;
    else
      s << "the rest layers (" << fp.kept[0] << ", " << fp.kept[1] << ", " << fp.kept[2] << ", " << fp.kept[3] << ", "
        << fp.kept[4] << ", " << fp.kept[5] << ")";
    s << " at each face leaves none; raise the degree or keep fewer rest layers";
    throw InvalidArgument(s.str());
  }
  return fp;
}

std::vector<std::array<int, 2>> control_net_edges(const Degree& d) {
  std::vector<std::array<int, 2>> edges;
  auto index = [&](int i, int j, int k) { return (i * (d[1] + 1) + j) * (d[2] + 1) + k; };
  for (int i = 0; i <= d[0]; ++i)
    for (int j = 0; j <= d[1]; ++j)
      for (int k = 0; k <= d[2]; ++k) {
        if (i < d[0]) edges.push_back({index(i, j, k), index(i + 1, j, k)});
        if (j < d[1]) edges.push_back({index(i, j, k), index(i, j + 1, k)});
        if (k < d[2]) edges.push_back({index(i, j, k), index(i, j, k + 1)});
      }
  return edges;
}

EditResult move_points(const DeformationStack& stack, std::size_t stage, const std::vector<int>& indices, const Vec3& by,
                       const EditOptions& options) {
  const BernsteinLattice& L = lattice_stage(stack, stage, "move").lattice();
  if (!by.allFinite()) throw InvalidArgument("move: the displacement is not finite");
  EditResult res;
  res.stage = stage;
  res.free = free_control_points(L, options.rest_layers);
  std::vector<char> is_free(static_cast<std::size_t>(L.num_control_points()), 0);
  for (int i : res.free.indices) is_free[static_cast<std::size_t>(i)] = 1;
  res.delta.assign(static_cast<std::size_t>(L.num_control_points()), Vec3::Zero());
  for (int i : indices) {
    if (i < 0 || i >= L.num_control_points())
      throw InvalidArgument("move: control point " + std::to_string(i) + " does not exist (stage " + std::to_string(stage) +
                            " has " + std::to_string(L.num_control_points()) + ")");
    if (!is_free[static_cast<std::size_t>(i)]) {
      ++res.skipped;
      continue;
    }
    if (res.delta[static_cast<std::size_t>(i)] != Vec3::Zero()) continue;  // listed twice
    res.delta[static_cast<std::size_t>(i)] = by;
    res.moved.push_back(i);
  }
  if (res.moved.empty())
    throw InvalidArgument("move: none of the " + std::to_string(indices.size()) + " control points chosen is free (stage " +
                          std::to_string(stage) + " keeps its rest layers; --rest-layers frees them)");
  res.change_norm = norm_of(res.delta);
  res.stack = apply_move(stack, stage, res.delta, 1.0);
  res.path = certify_path(L, dynamic_cast<const BernsteinStage&>(res.stack.stage(stage)).lattice(), options.path);
  return res;
}

DeformationStack apply_move(const DeformationStack& stack, std::size_t stage, const std::vector<Vec3>& delta, double t) {
  const BernsteinLattice& L = lattice_stage(stack, stage, "apply_move").lattice();
  if (delta.size() != static_cast<std::size_t>(L.num_control_points()))
    throw InvalidArgument("apply_move: " + std::to_string(delta.size()) + " displacements for " +
                          std::to_string(L.num_control_points()) + " control points");
  std::vector<Vec3> pts = L.control_points();
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] += t * delta[i];
  DeformationStack out(stack);
  auto& bs = dynamic_cast<BernsteinStage&>(out.stage(stage));
  bs.set_lattice(BernsteinLattice(L.frame(), L.degree(), std::move(pts)));
  return out;
}

double drag_residual(const DeformationStack& stack, const std::vector<DragPair>& pairs) {
  double r = 0.0;
  for (const DragPair& p : pairs) r = std::max(r, (stack.map(p.from) - p.to).norm());
  return r;
}

EditResult drag(const DeformationStack& stack, std::size_t stage, const std::vector<DragPair>& pairs,
                const VolumeFunctional* volume, const EditOptions& options) {
  const BernsteinStage& bs = lattice_stage(stack, stage, "drag");
  const BernsteinLattice& L = bs.lattice();
  if (pairs.empty() && !volume) throw InvalidArgument("drag: no pair of points to move");
  EditResult res;
  res.stage = stage;
  res.free = free_control_points(L, options.rest_layers);
  const int f = static_cast<int>(res.free.indices.size());
  const int c = static_cast<int>(pairs.size());

  // The system B ΔP = ΔQ in the stage's own spaces.
  Eigen::MatrixXd B(c, f);
  Eigen::MatrixXd dQ(c, 3);
  std::vector<double> row(static_cast<std::size_t>(f));
  for (int i = 0; i < c; ++i) {
    Vec3 y = pairs[i].from;
    for (std::size_t s = 0; s < stage; ++s) y = stack.stage(s).map(y);
    const Vec3 stu = L.frame().to_local(y);
    if (!in_unit_cube(stu, 1e-12))
      throw InvalidArgument("drag: " + pair_name(pairs, i) + ": the point " + point_text(pairs[i].from) +
                            " lies outside stage " + std::to_string(stage) + "'s box" +
                            (stage > 0 ? " after the stages before it (at " + point_text(y) + ")" : std::string()) +
                            "; only points inside the lattice box can be dragged");
    Vec3 z = pairs[i].to;
    for (std::size_t s = stack.size(); s-- > stage + 1;) {
      const InverseResult inv = stack.stage(s).inverse(z, options.inverse);
      if (!inv.ok())
        throw InvalidArgument("drag: " + pair_name(pairs, i) + ": the target " + point_text(pairs[i].to) +
                              " has no preimage through stage " + std::to_string(s) + " (" +
                              std::string(stack.stage(s).type()) + ")");
      z = inv.point;
    }
    const Vec3 stu_in = stu.cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones());
    basis_row(L, res.free, stu_in, row.data());
    for (int k = 0; k < f; ++k) B(i, k) = row[static_cast<std::size_t>(k)];
    dQ.row(i) = (z - L.map_local(stu_in)).transpose();
  }

  auto to_delta = [&](const Eigen::VectorXd& u) {  // u: [x of the free points; y; z]
    std::vector<Vec3> delta(static_cast<std::size_t>(L.num_control_points()), Vec3::Zero());
    for (int k = 0; k < f; ++k) delta[res.free.indices[k]] = Vec3(u[k], u[f + k], u[2 * f + k]);
    return delta;
  };

  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * f);
  if (c > 0) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(B.rows(), B.cols());
    cod.setThreshold(options.rank_tolerance);
    cod.compute(B);
    const Eigen::MatrixXd X = cod.solve(dQ);
    for (int a = 0; a < 3; ++a) u.segment(a * f, f) = X.col(a);
    res.rank = 3 * static_cast<int>(cod.rank());
  }
  res.constraints = 3 * c;

  if (volume) {
    const double v0 = volume->volume(stack);
    res.volume_before = v0;
    res.volume_target = v0;
    // Newton on the volume row; the position rows stay exact at every step.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * c + 1, 3 * f);
    Eigen::VectorXd rhs(3 * c + 1);
    for (int a = 0; a < 3; ++a) {
      A.block(a * c, a * f, c, f) = B;
      rhs.segment(a * c, c) = dQ.col(a);
    }
    res.constraints = 3 * c + 1;
    double v = volume->volume(apply_move(stack, stage, to_delta(u), 1.0));
    for (res.volume_steps = 0; res.volume_steps < options.max_newton_steps; ++res.volume_steps) {
      if (std::abs(v - v0) <= options.volume_tolerance_rel * std::abs(v0)) break;
      const DeformationStack cur = apply_move(stack, stage, to_delta(u), 1.0);
      const std::vector<Vec3> g = volume->gradient(cur, stage);
      Eigen::VectorXd gr(3 * f);
      for (int k = 0; k < f; ++k)
        for (int a = 0; a < 3; ++a) gr[a * f + k] = g[res.free.indices[k]][a];
      const double gn = gr.norm();
      if (!(gn > 0.0))
        throw InvalidArgument("drag: the volume does not depend on stage " + std::to_string(stage) +
                              "'s free control points (does the solid meet its box?)");
      A.row(3 * c) = gr.transpose() / gn;
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A.rows(), A.cols());
      cod.setThreshold(options.rank_tolerance);
      cod.compute(A);
      if (res.volume_steps == 0) {
        // The first step: the least-norm move of the linearised system as a whole.
        rhs[3 * c] = (v0 - v + gr.dot(u)) / gn;
        u = cod.solve(rhs);
      } else {
        // Then the least-norm corrections of the volume alone (the position rows stay met): Newton, quadratic; the
        // whole move stays within O(first error) of the least-norm one.
        Eigen::VectorXd r = Eigen::VectorXd::Zero(3 * c + 1);
        r[3 * c] = (v0 - v) / gn;
        u += cod.solve(r);
      }
      res.rank = static_cast<int>(cod.rank());
      v = volume->volume(apply_move(stack, stage, to_delta(u), 1.0));
    }
    res.volume_after = v;
    // Met before any step: the volume row holds without entering the system.
    if (res.volume_steps == 0) res.rank += 1;
  }
  res.solvable = res.rank == res.constraints;
  res.delta = to_delta(u);
  res.change_norm = norm_of(res.delta);
  res.stack = apply_move(stack, stage, res.delta, 1.0);
  res.residual_max = drag_residual(res.stack, pairs);
  res.path = certify_path(L, dynamic_cast<const BernsteinStage&>(res.stack.stage(stage)).lattice(), options.path);
  return res;
}

EditResult preserve_volume(const DeformationStack& stack, std::size_t stage, const VolumeFunctional& volume,
                           std::optional<double> target, const EditOptions& options) {
  const BernsteinLattice& L = lattice_stage(stack, stage, "preserve_volume").lattice();
  EditResult res;
  res.stage = stage;
  res.free = free_control_points(L, options.rest_layers);
  res.constraints = 1;
  const double vt = target ? *target : volume.volume(DeformationStack());
  if (!std::isfinite(vt) || vt == 0.0) throw InvalidArgument("preserve_volume: the target volume must be finite and non-zero");
  res.volume_target = vt;
  res.delta.assign(static_cast<std::size_t>(L.num_control_points()), Vec3::Zero());
  double v = volume.volume(stack);
  res.volume_before = v;
  DeformationStack cur(stack);
  for (res.volume_steps = 0; res.volume_steps < options.max_volume_passes; ++res.volume_steps) {
    if (std::abs(v - vt) <= options.volume_tolerance_rel * std::abs(vt)) break;
    const std::vector<Vec3> g = volume.gradient(cur, stage);
    // The array whose correction is smallest: the axis with the largest gradient over the free points.
    Vec3 g2 = Vec3::Zero();
    for (int idx : res.free.indices) g2 += g[idx].cwiseAbs2();
    int axis = 0;
    g2.maxCoeff(&axis);
    if (!(g2[axis] > 0.0))
      throw InvalidArgument("preserve_volume: the volume does not depend on stage " + std::to_string(stage) +
                            "'s free control points (does the solid meet its box?)");
    const double scale = (vt - v) / g2[axis];
    for (int idx : res.free.indices) res.delta[idx][axis] += scale * g[idx][axis];
    cur = apply_move(stack, stage, res.delta, 1.0);
    v = volume.volume(cur);
  }
  res.volume_after = v;
  res.rank = 1;
  res.solvable = true;
  res.change_norm = norm_of(res.delta);
  res.stack = std::move(cur);
  res.path = certify_path(L, dynamic_cast<const BernsteinStage&>(res.stack.stage(stage)).lattice(), options.path);
  return res;
}

}  // namespace ffd::kernel
