// Editing a lattice stage of a stack (docs/editing.md): direct manipulation (Hsu, Hughes & Kaufman 1992), exact
// volume preservation (Hahmann, Bonneau, Barbier, Elber & Hagen 2012) and the certificate of the move as a path.
//
// An edit changes the free control points of one Bernstein stage by ΔP. Every edit is certified as the whole path
// P + tΔP, t in [0, 1]: det J of the lattice at t is a polynomial in (s, t_lattice, u, t), cubic in t, and its
// Bernstein coefficients in all four variables bound it (certify_path). When the path folds, t* is the largest
// fraction with det J > 0 proven on [0, t*].
//
// Everything here runs on the calling thread (the volume functional may use TBB inside); nothing is called from a
// TBB worker.
#pragma once

#include "ffd/kernel/progress.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace ffd::kernel {

// ---------------------------------------------------------------------------------------------------------
// The path certificate

struct PathOptions {
  /// Most halvings along one path of the (s, t, u, path t) subdivision.
  int max_depth = 40;
  /// Sub-boxes examined before the rest of the path is left undecided.
  long max_boxes = 100000;
  /// Progress and cancellation (progress.hpp), on the calling thread: the fraction of the path decided or of the
  /// box budget spent, whichever is larger. Returning false throws Cancelled.
  ProgressFn progress;
};

struct PathCertificate {
  /// Valid: det J > 0 on the whole box for every t in [0, 1]. Fold: det J <= 0 found at `fold_t`.
  /// Undecided: the budget ran out at `t_star`.
  Verdict verdict = Verdict::Undecided;
  /// The largest t with det J > 0 proven on the box for every t' in [0, t] (1 when valid).
  double t_star = 0.0;
  /// Where a fold was found: the smallest path fraction, the point (stage input space) and det J there.
  std::optional<double> fold_t;
  std::optional<Fold> fold;
  /// A proven lower bound of det J over the box and t in [0, t_star] (-inf when t_star is 0).
  double min_det_lower_bound = -std::numeric_limits<double>::infinity();
  long boxes_examined = 0;
  std::string detail;
};

/// Certifies det J > 0 along the straight path from lattice `from` to lattice `to` (same frame and degree, else
/// InvalidArgument). Rounding is bounded as in the lattice certificate (docs/certificates.md).
PathCertificate certify_path(const BernsteinLattice& from, const BernsteinLattice& to, const PathOptions& options = {});

// ---------------------------------------------------------------------------------------------------------
// Free control points

/// The control points an edit may move: all but `kept[f]` layers at each face f (Face order). A local lattice
/// keeps its rest layers so it stays continuous (C0 with one, C1 with two) with the identity outside its box.
struct FreePoints {
  std::vector<int> indices;  ///< control point indices (k fastest), increasing
  std::array<int, 6> kept{0, 0, 0, 0, 0, 0};
};

/// rest_layers >= 0: keep that many layers at every face (0: every point is free, the lattice may become global).
/// rest_layers < 0, automatic: a global lattice (a face moved) keeps none; a deformed local lattice keeps each
/// face's rest layers, at most 2 (its continuity); an undeformed lattice keeps 1 layer (C0) on each face of degree
/// >= 2 and none on a face of degree 1. Throws InvalidArgument when no point is left free.
FreePoints free_control_points(const BernsteinLattice& lattice, int rest_layers = -1);

/// The edges of a lattice's control net: pairs of control point indices (k fastest) that are neighbours along s, t
/// or u, each once, the lower index first.
std::vector<std::array<int, 2>> control_net_edges(const Degree& degree);

// ---------------------------------------------------------------------------------------------------------
// Edits

/// A point of the input solid (`from`, input space of the stack) and where it should go after the whole stack.
struct DragPair {
  Vec3 from;
  Vec3 to;
  /// How messages name the pair ("pairs.txt:3"); empty: "pair N", N from 1.
  std::string label = {};
};

/// The volume of a solid after a stack, and its gradient with respect to one lattice stage's control points. The
/// kernel knows no solid: solids/ provides the functionals (ffd/solids/mesh/edit.hpp).
class VolumeFunctional {
 public:
  virtual ~VolumeFunctional() = default;
  /// Volume of the solid after `stack` (the undeformed volume for an empty stack).
  virtual double volume(const DeformationStack& stack) const = 0;
  /// dV/dP_i for every control point i of stage `stage`, a BernsteinStage, in the control point order.
  virtual std::vector<Vec3> gradient(const DeformationStack& stack, std::size_t stage) const = 0;
};

struct EditOptions {
  /// Rest layers kept per face (free_control_points); < 0 automatic.
  int rest_layers = -1;
  /// Singular values below this fraction of the largest count as zero (rank of the constraint system).
  double rank_tolerance = 1e-10;
  /// The volume is met when |V - V_target| <= volume_tolerance_rel * |V_target| ...
  double volume_tolerance_rel = 1e-12;
  /// ... within this many axis passes (preserve_volume; one is exact when the volume is trilinear in the arrays) ...
  int max_volume_passes = 3;
  /// ... or Newton steps (drag with a volume functional: the first is the least-norm move of the linearised system,
  /// the next ones least-norm corrections of the volume alone, quadratically convergent).
  int max_newton_steps = 8;
  PathOptions path;
  InverseOptions inverse;
};

struct EditResult {
  /// The stack with the whole move (t = 1) applied to stage `stage`.
  DeformationStack stack;
  std::size_t stage = 0;
  /// ΔP for every control point of the stage (zero for the points kept at rest).
  std::vector<Vec3> delta;
  FreePoints free;
  /// Scalar constraints (3 per drag pair, 1 for a volume) and the rank of their system.
  int constraints = 0;
  int rank = 0;
  /// At most as many constraints as free coordinates and full rank: the targets are met exactly (to rounding);
  /// otherwise the move is the least-norm least-squares one and `residual_max` says how far it is.
  bool solvable = false;
  /// max_i |stack(from_i) - to_i| after the whole move (drag), world units; 0 when there are no pairs.
  double residual_max = 0.0;
  /// |ΔP| over all control points (Frobenius), world units.
  double change_norm = 0.0;
  /// With a volume functional: the volume before, after the move and its target; the passes or steps taken.
  std::optional<double> volume_before, volume_after, volume_target;
  int volume_steps = 0;
  /// The path certificate of P + tΔP.
  PathCertificate path;
  /// move_points: the control points moved, and how many of those asked for were kept at rest instead.
  std::vector<int> moved;
  int skipped = 0;
};

/// The least-norm change ΔP = Bᵀ(BBᵀ)⁻¹ΔQ of stage `stage`'s free control points that takes each pair's `from`
/// (pushed through the stages before it) to its `to` (pulled back through the stages after it by their inverses);
/// least squares when the system is not solvable. With `volume`, the volume after the stack is kept equal to its
/// value before the edit, by Newton steps on the same least-norm system with the volume row added. The move is
/// then certified as a path. Throws InvalidArgument naming the pair when a `from` lies outside the stage's box after
/// the earlier stages, a `to` has no preimage through the later stages, or the stage is not a lattice.
EditResult drag(const DeformationStack& stack, std::size_t stage, const std::vector<DragPair>& pairs,
                const VolumeFunctional* volume = nullptr, const EditOptions& options = {});

/// The least-norm change of stage `stage`'s free control points that makes the volume after the stack equal
/// `target` (the undeformed volume when absent): axis passes, each the exact least-norm correction of the
/// x-, y- or z-array (the volume is trilinear in them), on the axis with the largest gradient. Certified as a path.
EditResult preserve_volume(const DeformationStack& stack, std::size_t stage, const VolumeFunctional& volume,
                           std::optional<double> target = std::nullopt, const EditOptions& options = {});

/// Moves the control points `indices` of stage `stage` by `by` (`ffd lattice move`): those kept at rest
/// (free_control_points) stay and are counted in `skipped`. Certified as a path. Throws InvalidArgument naming the
/// stage when an index is out of range or none of the points is free.
EditResult move_points(const DeformationStack& stack, std::size_t stage, const std::vector<int>& indices, const Vec3& by,
                       const EditOptions& options = {});

/// `stack` with stage `stage`'s control points moved by t·delta (delta: one entry per control point).
DeformationStack apply_move(const DeformationStack& stack, std::size_t stage, const std::vector<Vec3>& delta, double t);

/// max_i |stack(from_i) - to_i|, world units (0 for no pairs).
double drag_residual(const DeformationStack& stack, const std::vector<DragPair>& pairs);

}  // namespace ffd::kernel
