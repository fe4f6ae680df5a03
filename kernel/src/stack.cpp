// Deformation stack: composition in order, chain-rule Jacobian, reverse-order inverse, combined certificate; one
// progress hook shared by the stages of a batch inverse or a certificate.
#include "ffd/kernel/stack.hpp"

#include <limits>

namespace ffd::kernel {

namespace {

// Stage k of `count` reports into [k / count, (k + 1) / count] of the caller's hook (empty stays empty), so one
// hook sees one monotone run over the whole stack. Called on the calling thread only, as the hook is.
ProgressFn stage_share(const ProgressFn& whole, std::size_t k, std::size_t count) {
  if (!whole) return {};
  return [&whole, k, count](double f) { return whole((double(k) + f) / double(count)); };
}

}  // namespace

std::string_view to_string(Verdict v) {
  switch (v) {
    case Verdict::Valid: return "valid";
    case Verdict::Undecided: return "undecided";
    case Verdict::NotInjective: return "not_injective";
    case Verdict::Fold: return "fold";
    case Verdict::SolidOutsideLattice: return "solid_outside_lattice";
  }
  return "undecided";
}

Verdict worse(Verdict a, Verdict b) { return static_cast<int>(a) >= static_cast<int>(b) ? a : b; }

DeformationStack::DeformationStack(const DeformationStack& other) : units_(other.units_) {
  for (const auto& s : other.stages_) stages_.push_back(s->clone());
}

DeformationStack& DeformationStack::operator=(const DeformationStack& other) {
  if (this != &other) {
    DeformationStack copy(other);
    *this = std::move(copy);
  }
  return *this;
}

void DeformationStack::push_back(std::unique_ptr<Stage> stage) {
  if (!stage) throw InvalidArgument("DeformationStack::push_back: null stage");
  stages_.push_back(std::move(stage));
}

Vec3 DeformationStack::map(const Vec3& x) const {
  Vec3 y = x;
  for (const auto& s : stages_) y = s->map(y);
  return y;
}

void DeformationStack::map(const double* in, double* out, std::size_t n) const {
  if (stages_.empty()) {
    if (in != out) std::copy(in, in + 3 * n, out);
    return;
  }
  stages_[0]->map(in, out, n);
  for (std::size_t i = 1; i < stages_.size(); ++i) stages_[i]->map(out, out, n);
}

void DeformationStack::map(const float* in, float* out, std::size_t n) const {
  if (stages_.empty()) {
    if (in != out) std::copy(in, in + 3 * n, out);
    return;
  }
  stages_[0]->map(in, out, n);
  for (std::size_t i = 1; i < stages_.size(); ++i) stages_[i]->map(out, out, n);
}

Mat3 DeformationStack::jacobian(const Vec3& x) const {
  Vec3 y;
  Mat3 J;
  map_and_jacobian(x, y, J);
  return J;
}

void DeformationStack::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  y = x;
  J = Mat3::Identity();
  for (const auto& s : stages_) {
    Vec3 ys;
    Mat3 Js;
    s->map_and_jacobian(y, ys, Js);
    J = Js * J;
    y = ys;
  }
}

InverseResult DeformationStack::inverse(const Vec3& y, const InverseOptions& options) const {
  InverseResult r;
  r.point = y;
  r.status = InverseStatus::Identity;
  r.residual = 0.0;
  for (std::size_t i = stages_.size(); i-- > 0;) {
    const InverseResult s = stages_[i]->inverse(r.point, options);
    r.iterations += s.iterations;
    if (!s.ok()) {
      r.status = s.status;
      r.point = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
      r.residual = std::numeric_limits<double>::infinity();
      return r;
    }
    if (s.status == InverseStatus::Converged) r.status = InverseStatus::Converged;
    r.point = s.point;
  }
  if (!stages_.empty()) r.residual = (map(r.point) - y).norm();
  return r;
}

void DeformationStack::inverse(const double* in, double* out, InverseStatus* status, std::size_t n,
                               const InverseOptions& options) const {
  if (stages_.size() == 1 && status) {
    // One stage (the common case, called per leaf by the level-set warp from TBB workers): its statuses are the
    // stack's, and nothing is allocated. Points without a preimage are NaN, as the stage interface promises.
    stages_[0]->inverse(in, out, status, n, options);
    for (std::size_t p = 0; p < n; ++p)
      if (status[p] == InverseStatus::NoPreimage || status[p] == InverseStatus::Failed)
        for (int c = 0; c < 3; ++c) out[3 * p + c] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  if (in != out) std::copy(in, in + 3 * n, out);
  std::vector<InverseStatus> st(n, InverseStatus::Identity), tmp(n);
  InverseOptions share = options;
  for (std::size_t i = stages_.size(); i-- > 0;) {
    share.progress = stage_share(options.progress, stages_.size() - 1 - i, stages_.size());
    stages_[i]->inverse(out, out, tmp.data(), n, share);
    for (std::size_t p = 0; p < n; ++p) {
      if (st[p] == InverseStatus::NoPreimage || st[p] == InverseStatus::Failed) continue;
      if (tmp[p] == InverseStatus::NoPreimage || tmp[p] == InverseStatus::Failed) {
        st[p] = tmp[p];
        for (int c = 0; c < 3; ++c) out[3 * p + c] = std::numeric_limits<double>::quiet_NaN();
      } else if (tmp[p] == InverseStatus::Converged) {
        st[p] = InverseStatus::Converged;
      }
    }
  }
  if (status) std::copy(st.begin(), st.end(), status);
}

StackReport DeformationStack::certify(const CertifyOptions& options) const {
  StackReport r;
  CertifyOptions share = options;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    share.progress = stage_share(options.progress, i, stages_.size());
    r.stages.push_back(stages_[i]->certify(share));
    r.verdict = worse(r.verdict, r.stages.back().verdict);
    // A stage type that reports nothing still moves the stack's progress on.
    if (share.progress && !share.progress(1.0)) throw Cancelled();
  }
  return r;
}

}  // namespace ffd::kernel
