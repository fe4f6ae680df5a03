// Whether a deformation may be applied to a solid, in one place: the stack's certificate (every stage valid)
// and the containment of the solid in every global stage's box (docs/design.md §2). `ffd check`, `mass`, `warp`,
// the demo and warp_mesh all ask certify_for and report its one message.
//
// The contract of the library's operations on deformed solids (docs/design.md §5): every operation that produces
// or measures a deformed solid — warp_mesh, warp_level_set, Solid::mass_properties and mesh_mass_properties —
// refuses a stack that certify_for does not certify valid for that solid, with its one message. The warp of a
// level set and the mass properties throw InvalidDeformation; warp_mesh, whose result is a report, returns it
// with status InvalidMap or SolidOutsideLattice and the same message. Each takes an `assume_valid` option for a
// caller that has certified already (the CLI certifies first to report), or that measures an uncertified map on
// purpose. An empty stack is the identity and needs no certificate.
#pragma once

#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/solid.hpp"

#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ffd::solids {

/// Whether the solid lies strictly inside each global stage's box: the image of the solid under the stages
/// before it. One entry per stage; local stages always fit. Containment is shown, not sampled: with L the
/// product of the earlier stages' Lipschitz bounds, a boundary point within r of a point whose image is inside by
/// more than L r has its image inside too; mesh triangles are subdivided until that holds (at most
/// kFitMaxDepth halvings) and sampled solids are held to their radius. What cannot be shown is a misfit
/// (`undecided`), as an undecided certificate is not valid.
struct StageFit {
  std::size_t stage = 0;
  bool global = false;
  bool fits = true;
  /// Misfit only: no image point was found outside, but the images come too close to the box's faces for
  /// containment to be shown.
  bool undecided = false;
  /// For a misfit: an image point (in that stage's input space) outside the box, or the one nearest its faces.
  Vec3 witness = Vec3::Zero();
  /// Smallest distance of any evaluated image point to the box's faces, world units (negative: outside).
  double margin = std::numeric_limits<double>::infinity();
  /// For a stage whose certificate or Lipschitz bound depends on where the solid is (Stage::needs_solid, or no
  /// finite global Lipschitz bound: a bend, a twist): a box in the orientation of the stage's region that holds the
  /// whole image of the solid in the stage's input space. certify_for certifies such a stage within it.
  std::optional<kernel::Frame> domain;
};
inline constexpr int kFitMaxDepth = 24;
std::vector<StageFit> check_solid_fits(const Solid& solid, const kernel::DeformationStack& stack);
/// The same for a boundary given directly (a bare triangle mesh: HullCover{&mesh}).
std::vector<StageFit> check_solid_fits(const HullCover& cover, const kernel::DeformationStack& stack);
/// Why a misfit is one, for messages: "(a point of the solid's image at (x, y, z) is not strictly inside)" or, when
/// undecided, how close the image comes and where.
std::string describe_misfit(const StageFit& fit);

/// The certificate of a stack together with the containment of a solid (or of none).
struct SolidValidity {
  kernel::StackReport certificate;
  /// One entry per stage when a solid was given, else empty.
  std::vector<StageFit> fits;
  /// Per stage: the certificate's verdict, worsened to solid_outside_lattice where the solid does not fit.
  std::vector<kernel::Verdict> verdicts;
  /// The worst of `verdicts` (the certificate's overall verdict when no solid was given).
  kernel::Verdict verdict = kernel::Verdict::Undecided;
  bool valid() const { return verdict == kernel::Verdict::Valid; }
  /// The first stage that is not valid and why, e.g. `stage 1 ("mouth"): fold at (x, y, z), det J = -0.2 (rule:
  /// bernstein_subdivision)` or `stage 0: solid_outside_lattice: a point of the solid's image at (...) is not
  /// strictly inside`; empty when valid.
  std::string first_problem(const kernel::DeformationStack& stack) const;
  /// One sentence for an error message: "the stack is not certified valid (FIRST_PROBLEM)" when a stage's
  /// certificate fails, "the solid crosses the box of global stage i (MISFIT)" when only containment does;
  /// empty when valid.
  std::string message(const kernel::DeformationStack& stack) const;
};

/// Certifies the stack and, when `solid` is not null, checks that it fits every global stage's box; a stage that
/// needs the solid (a bend) is certified within the box of the solid's image there (StageFit::domain), and without
/// a solid keeps its certificate alone (undecided for a bend).
SolidValidity certify_for(const kernel::DeformationStack& stack, const Solid* solid,
                          const kernel::CertifyOptions& options = {});
/// The same for a boundary given directly (a bare triangle mesh: HullCover{&mesh}).
SolidValidity certify_for(const kernel::DeformationStack& stack, const HullCover& cover);

/// Thrown by warp_level_set and the mass properties when the stack is not certified valid for the solid (see the
/// file comment): what() is SolidValidity::message, the verdicts are in validity().
class InvalidDeformation : public std::runtime_error {
 public:
  InvalidDeformation(SolidValidity validity, const std::string& message)
      : std::runtime_error(message), validity_(std::move(validity)) {}
  const SolidValidity& validity() const { return validity_; }

 private:
  SolidValidity validity_;
};

/// Throws InvalidDeformation unless certify_for(stack, &solid) is valid; returns at once for an empty stack.
void require_certified(const kernel::DeformationStack& stack, const Solid& solid);
/// The same for a boundary given directly.
void require_certified(const kernel::DeformationStack& stack, const HullCover& cover);

}  // namespace ffd::solids
