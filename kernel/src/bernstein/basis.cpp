// Bernstein polynomials on [0,1]^3: evaluation, exact products (product rule of the basis), degree
// elevation and de Casteljau subdivision. Coefficients are stored k fastest.
#include "ffd/kernel/bernstein/basis.hpp"

#include <algorithm>
#include <cmath>

namespace ffd::kernel {

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  k = std::min(k, n - k);
  // Integer recurrence r_i = r_{i-1} (n-k+i) / i, exact at each step (r_{i-1}(n-k+i) = i C(n-k+i, i)).
  unsigned __int128 r = 1;
  for (int i = 1; i <= k; ++i) r = r * static_cast<unsigned>(n - k + i) / static_cast<unsigned>(i);
  return static_cast<double>(r);
}

namespace {

int size_of(const Degree& d) { return (d[0] + 1) * (d[1] + 1) * (d[2] + 1); }

// Evaluates a 1D basis of degree n at t into a small vector.
std::vector<double> basis(int n, double t) {
  std::vector<double> b(n + 1);
  bernstein_basis(n, t, b.data());
  return b;
}

}  // namespace

BernsteinPoly3::BernsteinPoly3(const Degree& degree) : degree_(degree), coeffs_(size_of(degree), 0.0) {
  for (int d : degree)
    if (d < 0) throw InvalidArgument("BernsteinPoly3: negative degree");
}

BernsteinPoly3::BernsteinPoly3(const Degree& degree, std::vector<double> coeffs)
    : degree_(degree), coeffs_(std::move(coeffs)) {
  if (static_cast<int>(coeffs_.size()) != size_of(degree)) throw InvalidArgument("BernsteinPoly3: wrong coefficient count");
}

double BernsteinPoly3::evaluate(const Vec3& stu) const {
  const auto bs = basis(degree_[0], stu[0]), bt = basis(degree_[1], stu[1]), bu = basis(degree_[2], stu[2]);
  double f = 0.0;
  for (int i = 0; i <= degree_[0]; ++i) {
    double a = 0.0;
    for (int j = 0; j <= degree_[1]; ++j) {
      double q = 0.0;
      const double* c = &coeffs_[index(i, j, 0)];
      for (int k = 0; k <= degree_[2]; ++k) q += bu[k] * c[k];
      a += bt[j] * q;
    }
    f += bs[i] * a;
  }
  return f;
}

BernsteinPoly3 BernsteinPoly3::product(const BernsteinPoly3& a, const BernsteinPoly3& b) {
  // Scaled Bernstein form: c_ijk C(p,i)C(q,j)C(r,k) multiplies like monomial coefficients.
  const Degree& da = a.degree_;
  const Degree& db = b.degree_;
  const Degree dc{da[0] + db[0], da[1] + db[1], da[2] + db[2]};
  auto scale = [](const BernsteinPoly3& p) {
    std::vector<double> s(p.coeffs_.size());
    const Degree& d = p.degree_;
    for (int i = 0; i <= d[0]; ++i)
      for (int j = 0; j <= d[1]; ++j)
        for (int k = 0; k <= d[2]; ++k)
          s[p.index(i, j, k)] = p(i, j, k) * binomial(d[0], i) * binomial(d[1], j) * binomial(d[2], k);
    return s;
  };
  const std::vector<double> sa = scale(a), sb = scale(b);
  BernsteinPoly3 c(dc);
  const int nb1 = db[1] + 1, nb2 = db[2] + 1;
  for (int i1 = 0; i1 <= da[0]; ++i1)
    for (int j1 = 0; j1 <= da[1]; ++j1)
      for (int k1 = 0; k1 <= da[2]; ++k1) {
        const double va = sa[a.index(i1, j1, k1)];
        if (va == 0.0) continue;
        for (int i2 = 0; i2 <= db[0]; ++i2)
          for (int j2 = 0; j2 <= db[1]; ++j2) {
            double* out = &c.coeffs_[c.index(i1 + i2, j1 + j2, k1)];
            const double* in = &sb[(i2 * nb1 + j2) * nb2];
            for (int k2 = 0; k2 < nb2; ++k2) out[k2] += va * in[k2];
          }
      }
  for (int i = 0; i <= dc[0]; ++i)
    for (int j = 0; j <= dc[1]; ++j) {
      const double f = binomial(dc[0], i) * binomial(dc[1], j);
      for (int k = 0; k <= dc[2]; ++k) c(i, j, k) /= f * binomial(dc[2], k);
    }
  return c;
}

BernsteinPoly3 BernsteinPoly3::elevated(const Degree& target) const {
  // Elevation by one degree along one direction: c'_i = (i/(n+1)) c_{i-1} + (1 - i/(n+1)) c_i.
  BernsteinPoly3 cur = *this;
  for (int dir = 0; dir < 3; ++dir) {
    if (target[dir] < cur.degree_[dir]) throw InvalidArgument("BernsteinPoly3::elevated: target below degree");
    while (cur.degree_[dir] < target[dir]) {
      Degree nd = cur.degree_;
      nd[dir] += 1;
      BernsteinPoly3 next(nd);
      const int n1 = nd[dir];
      for (int i = 0; i <= nd[0]; ++i)
        for (int j = 0; j <= nd[1]; ++j)
          for (int k = 0; k <= nd[2]; ++k) {
            int idx[3] = {i, j, k};
            const int r = idx[dir];
            const double w = static_cast<double>(r) / n1;
            double v = 0.0;
            if (r > 0) {
              int p[3] = {i, j, k};
              p[dir] -= 1;
              v += w * cur(p[0], p[1], p[2]);
            }
            if (r < n1) v += (1.0 - w) * cur(i, j, k);
            next(i, j, k) = v;
          }
      cur = std::move(next);
    }
  }
  return cur;
}

BernsteinPoly3 BernsteinPoly3::sum(const BernsteinPoly3& a, const BernsteinPoly3& b) {
  const Degree d{std::max(a.degree_[0], b.degree_[0]), std::max(a.degree_[1], b.degree_[1]),
                 std::max(a.degree_[2], b.degree_[2])};
  BernsteinPoly3 ea = a.degree_ == d ? a : a.elevated(d);
  const BernsteinPoly3 eb = b.degree_ == d ? b : b.elevated(d);
  for (std::size_t i = 0; i < ea.coeffs_.size(); ++i) ea.coeffs_[i] += eb.coeffs_[i];
  return ea;
}

BernsteinPoly3 BernsteinPoly3::scaled(double factor) const {
  BernsteinPoly3 r = *this;
  for (double& c : r.coeffs_) c *= factor;
  return r;
}

namespace {

// De Casteljau along one direction for any coefficient type with + and scalar *.
template <class C>
void split_lines(const Degree& d, int dir, double tau, const std::vector<C>& in, std::vector<C>& left,
                 std::vector<C>& right) {
  left = in;
  right = in;
  const int n = d[dir];
  const int stride = dir == 2 ? 1 : (dir == 1 ? d[2] + 1 : (d[1] + 1) * (d[2] + 1));
  std::vector<C> work(n + 1);
  const double s = 1.0 - tau;
  for (int i = 0; i <= (dir == 0 ? 0 : d[0]); ++i)
    for (int j = 0; j <= (dir == 1 ? 0 : d[1]); ++j)
      for (int k = 0; k <= (dir == 2 ? 0 : d[2]); ++k) {
        const int base = (i * (d[1] + 1) + j) * (d[2] + 1) + k;
        for (int r = 0; r <= n; ++r) work[r] = in[base + r * stride];
        left[base] = work[0];
        right[base + n * stride] = work[n];
        for (int level = 1; level <= n; ++level) {
          for (int r = 0; r <= n - level; ++r) work[r] = s * work[r] + tau * work[r + 1];
          left[base + level * stride] = work[0];
          right[base + (n - level) * stride] = work[n - level];
        }
      }
}

}  // namespace

std::pair<BernsteinPoly3, BernsteinPoly3> BernsteinPoly3::split(int dir, double tau) const {
  std::pair<BernsteinPoly3, BernsteinPoly3> r{BernsteinPoly3(degree_), BernsteinPoly3(degree_)};
  split_lines(degree_, dir, tau, coeffs_, r.first.coeffs_, r.second.coeffs_);
  return r;
}

double BernsteinPoly3::min_coefficient() const { return *std::min_element(coeffs_.begin(), coeffs_.end()); }
double BernsteinPoly3::max_coefficient() const { return *std::max_element(coeffs_.begin(), coeffs_.end()); }
double BernsteinPoly3::max_abs_coefficient() const {
  double m = 0.0;
  for (double c : coeffs_) m = std::max(m, std::abs(c));
  return m;
}

Vec3 BernsteinVolume3::evaluate(const Vec3& stu) const {
  const auto bs = basis(degree[0], stu[0]), bt = basis(degree[1], stu[1]), bu = basis(degree[2], stu[2]);
  Vec3 f = Vec3::Zero();
  for (int i = 0; i <= degree[0]; ++i)
    for (int j = 0; j <= degree[1]; ++j)
      for (int k = 0; k <= degree[2]; ++k) f += bs[i] * bt[j] * bu[k] * points[index(i, j, k)];
  return f;
}

std::pair<BernsteinVolume3, BernsteinVolume3> BernsteinVolume3::split(int dir, double tau) const {
  std::pair<BernsteinVolume3, BernsteinVolume3> r{{degree, {}}, {degree, {}}};
  split_lines(degree, dir, tau, points, r.first.points, r.second.points);
  return r;
}

Box3 BernsteinVolume3::hull_bounds() const {
  Box3 b;
  for (const Vec3& p : points) b.extend(p);
  return b;
}

}  // namespace ffd::kernel
