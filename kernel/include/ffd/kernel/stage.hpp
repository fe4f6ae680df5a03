// The stage interface of a deformation stack (docs/design.md §1): every stage type — the Bernstein lattice, the
// procedural twist/taper/bend/stretch, RBF and skinning later — offers the same four things: forward map,
// Jacobian, inverse and a validity certificate. Warping, classification and mass properties talk to this
// interface only.
//
// Coordinates: a stage maps its input space ("world" of that stage) to its output space, model units.
#pragma once

#include "ffd/kernel/progress.hpp"
#include "ffd/kernel/types.hpp"

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ffd::kernel {

/// Verdict of a validity check. Ordered by severity for combining (worst wins, see `worse`).
enum class Verdict { Valid, Undecided, NotInjective, Fold, SolidOutsideLattice };

/// "valid", "fold", "not_injective", "undecided", "solid_outside_lattice" (docs/cli.md spelling).
std::string_view to_string(Verdict v);
/// The more severe of two verdicts.
Verdict worse(Verdict a, Verdict b);

/// A place where det J <= 0: the point in the stage's input space (world units) and the value there.
struct Fold {
  Vec3 point;
  double det = 0.0;
};

/// Options of a validity certificate.
struct CertifyOptions {
  /// Maximum de Casteljau subdivision depth (number of halvings along one path).
  int max_depth = 24;
  /// Maximum number of sub-boxes examined before answering `undecided`.
  long max_boxes = 20000;
  /// Stop collecting folds after this many.
  int max_folds = 16;
  /// Number of boundary samples per face edge used to look for a witness of non-injectivity.
  int witness_samples = 12;
  /// Run the boundary-embedding rule for global stages the near-affine rule does not decide (off: the
  /// certificate as it was before that rule existed, for comparisons).
  bool boundary_embedding = true;
  /// Budget of the boundary-embedding rule: sub-patch pairs examined before `undecided`.
  long max_patch_pairs = 1'000'000;
  /// Progress and cancellation (progress.hpp): called on the thread that called certify, with the fraction of the
  /// work done (or of a budget, when that is further), monotone, 1 at the end; returning false makes certify throw
  /// Cancelled. Empty: none. A stack's certify shares it among its stages.
  ProgressFn progress;
};

/// The report of a check (docs/design.md §2): data, not prose.
struct ValidityReport {
  Verdict verdict = Verdict::Undecided;
  /// A proven lower bound of det J over the stage's region (world Jacobian); -inf when none was proven.
  double min_det_lower_bound = -std::numeric_limits<double>::infinity();
  /// The smallest true value of det J seen (at a sub-box corner or sample), world Jacobian.
  double min_det_found = std::numeric_limits<double>::infinity();
  std::vector<Fold> folds;
  /// Which rule decided: e.g. "bernstein_coefficients", "subdivision", "rest_boundary",
  /// "jacobian_near_affine", "boundary_embedding", "witness_two_preimages", or what was tried when undecided.
  std::string rule;
  /// Free text for people: why undecided, which bound was reached.
  std::string detail;
  /// Sub-boxes examined for the det J bound.
  long boxes_examined = 0;
  /// Whether det J > 0 was proven on the whole region.
  bool jacobian_positive = false;
  /// Whether injectivity was proven (implies the verdict is Valid when jacobian_positive).
  bool injective = false;
  /// For not_injective: two distinct inputs with the same image.
  std::optional<std::pair<Vec3, Vec3>> injectivity_witness;
  /// Cost of the boundary-embedding rule when it ran (global stages the near-affine rule did not decide): face
  /// sub-patches made, sub-patch pairs examined, and wall time in seconds. All 0 when it did not run.
  long patches_examined = 0;
  long patch_pairs_examined = 0;
  double injectivity_seconds = 0.0;
};

enum class InverseStatus {
  Converged,   ///< a preimage inside the stage's region, residual within tolerance
  Identity,    ///< the point lies where the map is the identity (outside a local lattice's box)
  NoPreimage,  ///< no preimage: outside the deformed region of a global stage
  Failed       ///< neither Newton nor subdivision reached the tolerance
};
/// True for the statuses whose point is a preimage (Converged, Identity): the one test every caller uses.
constexpr bool converged(InverseStatus s) { return s == InverseStatus::Converged || s == InverseStatus::Identity; }


struct InverseOptions {
  /// Residual tolerance relative to the stage's diameter: |F(x) - y| <= tolerance_rel * diameter.
  double tolerance_rel = 1e-12;
  int max_newton_iterations = 40;
  /// Fall back to Bézier subdivision when Newton fails.
  bool subdivision_fallback = true;
  /// Progress and cancellation of the batch inverses (progress.hpp): called on the thread that called the batch
  /// inverse, never on a TBB worker, with the fraction of points done, monotone, 1 at the end; returning false
  /// makes it throw Cancelled (the output is then unspecified). The one-point inverse ignores it. Empty: none.
  ProgressFn progress;
};

struct InverseResult {
  Vec3 point = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  InverseStatus status = InverseStatus::Failed;
  /// |F(point) - y|, world units (0 for Identity).
  double residual = std::numeric_limits<double>::infinity();
  int iterations = 0;
  bool ok() const { return converged(status); }
};

/// Where a stage is polynomial: inside the parallelepiped `box` the map is a tensor polynomial of
/// `degree` in the box's local coordinates; outside it is the identity. Exact quadrature (docs/design.md §5)
/// splits triangles along the box's faces and picks rules of the matching degree from this.
/// `net`, when not empty, is that polynomial's Bernstein control net over the whole box (world units,
/// (l+1)(m+1)(n+1) points in the lattice index order (i*(m+1)+j)*(n+1)+k, k fastest):
/// F(box.to_world(s,t,u)) = sum_ijk B_i^l(s) B_j^m(t) B_k^n(u) net[(i*(m+1)+j)*(n+1)+k]. A stage that does not
/// provide it leaves it empty, and exact quadrature recovers the net from the map.
struct PolynomialPiece {
  Frame box;
  Degree degree{1, 1, 1};
  std::vector<Vec3> net;
};

/// A plane {x : normal·x = offset} in a stage's input space (world units; `normal` unit length).
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;
};

/// A stage type implements the map, its Jacobian, the one-point inverse, every preimage, the certificate, its
/// region, globality and a Lipschitz bound (kernel/stages/<type>/, docs/design.md §7); the batch paths, the float
/// map and the diameter have generic defaults that a stage overrides where it has a faster way. Every method is
/// const and may be called from TBB workers concurrently.
class Stage {
 public:
  virtual ~Stage() = default;

  /// Stage type as spelled in the stack file ("bernstein", "twist", "taper", "bend", "stretch").
  virtual std::string_view type() const = 0;
  /// User-facing name (may be empty).
  virtual const std::string& name() const = 0;

  /// Forward map of one point.
  virtual Vec3 map(const Vec3& x) const = 0;
  /// Forward map of n points, row-major n×3 (in and out may alias). The default runs the one-point map over TBB
  /// chunks; a stage with a vectorised path overrides it.
  virtual void map(const double* xyz_in, double* xyz_out, std::size_t n) const;
  /// The same in float. The default goes through the double batch map in chunks.
  virtual void map(const float* xyz_in, float* xyz_out, std::size_t n) const;

  /// Jacobian dF/dx at x (identity where the map is the identity).
  virtual Mat3 jacobian(const Vec3& x) const = 0;
  /// Value and Jacobian together (cheaper than two calls).
  virtual void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
    y = map(x);
    J = jacobian(x);
  }

  /// Inverse of one point (docs/design.md §3). How a new stage type gets one: its own closed form where it has one
  /// (an affine or rigid map, a twist about an axis), or the generic damped Newton of ffd/kernel/newton.hpp —
  /// newton_inverse(*this, y, start, options) with a start near the preimage (the inverse of an affine
  /// approximation; the Bernstein stage's is its least-squares affine part) — plus, where Newton may miss, a
  /// fallback of its own (the Bernstein stage's subdivision search).
  virtual InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const = 0;
  /// Inverse of n points, row-major n×3; status[i] per point (may be null); points without preimage are NaN.
  /// The default runs the one-point inverse over TBB chunks.
  virtual void inverse(const double* xyz_in, double* xyz_out, InverseStatus* status, std::size_t n,
                       const InverseOptions& options = {}) const;
  /// Every preimage of y in the stage's region (subdivision search); more than one means not injective.
  virtual std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const = 0;

  /// Validity certificate (docs/design.md §2).
  virtual ValidityReport certify(const CertifyOptions& options = {}) const = 0;

  /// True when the stage moves the boundary of its region (a global lattice): the solid it acts on
  /// must lie strictly inside `region()`, or the result tears.
  virtual bool is_global() const = 0;
  /// The region where the stage differs from the identity, in its input space. A procedural stage (twist, taper,
  /// bend, stretch) returns the slab between its trim planes (ffd/kernel/axial.hpp, slab_region): beyond it the map
  /// is the identity on one side and the end plane's motion on the other.
  virtual Frame region() const = 0;
  /// Diameter of the region, world units (scale for tolerances). The default: region().diameter().
  virtual double diameter() const { return region().diameter(); }
  /// An upper bound L of |F(a) - F(b)| / |a - b|: for a global stage over its region, for a local one over all
  /// of space (the identity outside its region, so L >= 1). Bounds how far the image of a patch can stray from
  /// the images of sample points (check_solid_fits).
  virtual double lipschitz_bound() const = 0;
  /// For polynomial stages, the piece description used by exact quadrature; nullopt otherwise.
  virtual std::optional<PolynomialPiece> polynomial_piece() const { return std::nullopt; }

  /// Planes of the input space across which the map is not smooth: its Jacobian jumps (a linear profile's trim
  /// planes) or the Jacobian's derivatives do (a smooth profile's, C1 there). The adaptive mass path splits triangles
  /// along those of the first stage and subdivides where later ones cut: quadrature converges slowly across either.
  /// Default: none.
  virtual std::vector<Plane> kink_planes() const { return {}; }
  /// True when the certificate depends on where the solid lies (a bend is valid only on the near side of its
  /// centre of curvature): certify() alone cannot say valid, certify_within(box) can. Default false.
  virtual bool needs_solid() const { return false; }
  /// The certificate for inputs inside `box` (a parallelepiped of the input space containing the solid's image
  /// there). Default: certify(options).
  virtual ValidityReport certify_within(const Frame& box, const CertifyOptions& options = {}) const {
    return certify(options);
  }
  /// An upper bound of the Lipschitz constant |F(a) - F(b)| / |a - b| over a, b in `box` (a parallelepiped of the
  /// input space). Default: lipschitz_bound().
  virtual double lipschitz_bound_within(const Frame& box) const { return lipschitz_bound(); }

  virtual std::unique_ptr<Stage> clone() const = 0;
};

}  // namespace ffd::kernel
