// The damped, box-clamped Newton iteration of a one-point inverse (docs/design.md §3), generic over the stage: it
// needs F and its derivative in the local coordinates of the stage's region, a start and a tolerance, nothing of
// how the stage computes them. A stage type without a closed-form inverse gets its inverse from here (stage.hpp).
//
// Everything here is a pure function of its arguments: safe to call from TBB workers concurrently, as the stages'
// batch inverses do, when the map it is given is (every Stage method is).
#pragma once

#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/types.hpp"

#include <type_traits>

namespace ffd::kernel {

/// Slack (local coordinates) of the box the iterates are clamped to: the map of a polynomial stage is defined a
/// little beyond its box, and clamping keeps far-off iterates from diverging. Returned points are on the closed box.
inline constexpr double kNewtonBoxSlack = 1e-10;

/// A non-owning reference to a callable `void(const Vec3& stu, Vec3& f, Mat3& D)`: the map F at local coordinates
/// stu of a region and D = dF/d(stu). Two pointers, no allocation; the callable must outlive the reference.
class LocalMapRef {
 public:
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, LocalMapRef>>>
  LocalMapRef(const F& f)  // NOLINT: implicit, like std::function
      : object_(&f), call_([](const void* o, const Vec3& stu, Vec3& y, Mat3& D) {
          (*static_cast<const F*>(o))(stu, y, D);
        }) {}
  void operator()(const Vec3& stu, Vec3& y, Mat3& D) const { call_(object_, stu, y, D); }

 private:
  const void* object_;
  void (*call_)(const void*, const Vec3&, Vec3&, Mat3&);
};

/// A stage's map in the local coordinates of a frame (its region): f = F(x), D = J(x) M at x = X0 + M stu, from
/// Stage::map_and_jacobian.
struct StageLocalMap {
  const Stage& stage;
  Frame region;
  void operator()(const Vec3& stu, Vec3& f, Mat3& D) const {
    Mat3 J;
    stage.map_and_jacobian(region.to_world(stu), f, J);
    D = J * region.axes();
  }
};

/// Where a Newton run ended.
struct NewtonOutcome {
  /// The last iterate, local coordinates; on the closed box [0,1]^3 when converged.
  Vec3 stu;
  /// |F(stu) - y| at that very point, world units.
  double residual;
  int iterations;
  /// residual <= tolerance.
  bool converged;
};

/// Damped Newton on |F(stu) - y| from stu0: each step is the Newton step, halved up to 30 times until the residual
/// decreases (backtracking), with the iterate clamped to the box [0,1]^3 expanded by `clamp_slack`; it stops at
/// `tolerance` (world units), after `max_iterations` steps or when no step decreases the residual. A converged
/// iterate outside the closed box (by at most the slack) is clamped onto it and its residual taken again there; if
/// that breaks the tolerance, the iteration goes on from the clamped point on the closed box (at most
/// `max_iterations` more steps). So `residual` is always the residual of the returned `stu`.
NewtonOutcome damped_newton(LocalMapRef f, const Vec3& y, const Vec3& stu0, double tolerance, int max_iterations,
                            double clamp_slack = kNewtonBoxSlack);

/// The result of a one-point inverse from a Newton outcome in `region`: Converged with the world point and its
/// residual, or — not converged — NoPreimage for a global stage (the search covered its region) and Failed for a
/// local one (a valid local stage maps its region onto itself, so a point inside it has a preimage the method
/// missed). `iterations` is the outcome's.
InverseResult newton_result(const NewtonOutcome& outcome, const Frame& region, bool global);

/// The inverse of one point for any stage, through its map_and_jacobian on its region (docs/design.md §3): Failed
/// for a non-finite y; Identity for a local stage and y outside its region; else damped_newton from `start` (world,
/// clamped into the region) with the tolerance options.tolerance_rel * stage.diameter() and
/// options.max_newton_iterations, and newton_result. No subdivision fallback: a stage that has one (Bernstein) runs
/// damped_newton and its fallback itself. Safe from TBB workers.
InverseResult newton_inverse(const Stage& stage, const Vec3& y, const Vec3& start, const InverseOptions& options);

}  // namespace ffd::kernel
