// The certificate of a posed lattice stage with a family of poses (posed.hpp).
#include "ffd/kernel/stages/bernstein/posed.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

namespace ffd::kernel {

ValidityReport combine_family_certificate(ValidityReport rep, const FamilyCertificate& family, bool pose_in_family,
                                          bool local_for_every_pose, const FamilyWords& words) {
  std::ostringstream why;
  why << words.family << ": " << family.detail << "; " << words.pose << ": " << to_string(rep.verdict)
      << (rep.detail.empty() ? "" : " (" + rep.detail + ")");
  rep.boxes_examined += family.boxes_examined;
  if (family.fold) {
    rep.folds.insert(rep.folds.begin(), *family.fold);
    rep.min_det_found = std::min(rep.min_det_found, family.fold->det);
  }
  if (family.verdict == Verdict::Valid) {
    // The family's bound covers the posed lattice when the pose lies in the family.
    rep.min_det_lower_bound = pose_in_family ? family.min_det_lower_bound
                                             : std::min(family.min_det_lower_bound, rep.min_det_lower_bound);
    if (local_for_every_pose) {
      // Every pose is a local lattice: det J > 0 and the identity on the boundary make each one injective.
      rep.rule = words.rule + "+rest_boundary";
      why << words.local;
      rep.verdict = worse(rep.verdict, Verdict::Valid);
      rep.jacobian_positive = rep.jacobian_positive || pose_in_family;
      rep.injective = rep.injective || pose_in_family;
    } else {
      rep.rule = words.rule + "+" + rep.rule;
      why << words.not_local;
      rep.verdict = worse(rep.verdict, Verdict::Undecided);
      rep.injective = false;
    }
  } else {
    rep.rule = words.rule;
    rep.verdict = worse(rep.verdict, family.verdict);
    rep.jacobian_positive = false;
    rep.injective = false;
    rep.min_det_lower_bound = -std::numeric_limits<double>::infinity();
  }
  rep.detail = why.str();
  return rep;
}

CertifyOptions half_of(const CertifyOptions& options, int half) {
  CertifyOptions o = options;
  if (options.progress) {
    const double offset = half == 0 ? 0.0 : 0.5;
    o.progress = [&options, offset](double f) { return options.progress(offset + 0.5 * f); };
  }
  return o;
}

}  // namespace ffd::kernel
