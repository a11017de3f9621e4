#include "ecs/steady_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace densus {

Truncation mser5(std::span<const double> x) {
  constexpr std::size_t b = 5;
  const std::size_t m = x.size() / b;
  Truncation t;
  if (m < 2) return t;
  // batch means of 5 consecutive samples, the partial batch at the end dropped (White, Cobb & Spratt 2000)
  std::vector<double> z(m);
  for (std::size_t j = 0; j < m; ++j) {
    double s = 0;
    for (std::size_t q = 0; q < b; ++q) s += x[j * b + q];
    z[j] = s / double(b);
  }
  // suffix sums: MSER(d) = (S2_d - S1_d^2 / k) / k^2 with k = m - d; O(m) for every d
  double s1 = 0, s2 = 0, best = std::numeric_limits<double>::infinity();
  std::size_t dbest = 0;
  std::vector<double> mser(m);
  for (std::size_t d = m; d-- > 0;) {
    s1 += z[d];
    s2 += z[d] * z[d];
    const double k = double(m - d);
    mser[d] = std::max(0.0, s2 - s1 * s1 / k) / (k * k);
  }
  // the minimum over the whole series; the last two batches are left out (a single batch has MSER 0)
  for (std::size_t d = 0; d + 2 < m; ++d)
    if (mser[d] < best) {
      best = mser[d];
      dbest = d;
    }
  t.start = dbest * b;
  t.detected = m >= 10 && 2 * dbest < m;
  return t;
}

BatchMeans batch_means(std::span<const double> x, long batches) {
  BatchMeans r;
  if (batches < 1 || x.size() < std::size_t(batches)) return r;
  const std::size_t n = x.size(), B = std::size_t(batches);
  std::vector<double> z(B, 0.0), size(B, 0.0);
  double total = 0;
  for (std::size_t k = 0; k < B; ++k) {
    const std::size_t lo = k * n / B, hi = (k + 1) * n / B;
    double s = 0;
    for (std::size_t q = lo; q < hi; ++q) s += x[q];
    total += s;
    size[k] = double(hi - lo);
    z[k] = s / size[k];
  }
  const double m = total / double(n);
  double var = 0, wvar = 0, cov = 0;
  for (std::size_t k = 0; k < B; ++k) {
    const double d = z[k] - m, w = size[k] / double(n);
    var += d * d;
    wvar += w * w * d * d;
    if (k + 1 < B) cov += d * (z[k + 1] - m);
  }
  r.mean = m;
  r.err = batches > 1 ? std::sqrt(double(B) / double(B - 1) * wvar) : NAN;
  r.lag1 = var > 0 ? cov / var : 0.0;
  r.batches = batches;
  r.per_batch = n / B;
  r.samples = n;
  return r;
}

double lag1_limit(long batches) { return -1.0 / double(batches) + 1.645 / std::sqrt(double(batches)); }

SteadyState steady_state(std::span<const double> x, long batches, double target) {
  SteadyState s;
  s.truncation = mser5(x);
  s.window = batch_means(x.subspan(s.truncation.start), batches);
  s.uncorrelated = s.window.batches > 1 && s.window.lag1 <= lag1_limit(batches);
  s.converged = s.truncation.detected && s.uncorrelated && s.window.per_batch >= 5 && s.window.err <= target;
  return s;
}

namespace {
// Regularised incomplete beta I_x(a, b) by its continued fraction (modified Lentz; Press et al., Numerical
// Recipes, section 6.4), on the side of x where it converges fast.
double incomplete_beta(double x, double a, double b) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x > (a + 1) / (a + b + 2)) return 1 - incomplete_beta(1 - x, b, a);
  constexpr double tiny = 1e-300;
  double f = 1, c = 1, d = 0;
  for (int i = 0; i <= 400; ++i) {
    const int m = i / 2;
    double num;
    if (i == 0)
      num = 1;
    else if (i % 2 == 0)
      num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
    else
      num = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
    d = 1 + num * d;
    d = std::abs(d) < tiny ? tiny : d;
    d = 1 / d;
    c = 1 + num / c;
    c = std::abs(c) < tiny ? tiny : c;
    const double cd = c * d;
    f *= cd;
    if (std::abs(1 - cd) < 1e-15) break;
  }
  return front * (f - 1) / a;
}

// P(T <= t) for Student's t with dof degrees of freedom, t >= 0.
double student_t_cdf(double t, double dof) { return 1 - 0.5 * incomplete_beta(dof / (dof + t * t), dof / 2, 0.5); }

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

double student_t_quantile(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0)) return NAN;
  if (p < 0.5) return -student_t_quantile(1 - p, dof);
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, dof) < p) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

WindowCheck check_window(std::span<const double> strain, std::span<const double> x, long blocks, const char* name) {
  WindowCheck c;
  c.samples = x.size();
  if (x.empty() || strain.size() != x.size()) {
    c.reason = std::string("no ") + name + " samples in the averaging window";
    return c;
  }
  c.window_from = strain.front();
  c.window_to = strain.back();
  std::vector<std::string> why;
  const Truncation t = mser5(x);
  c.mser_detected = t.detected;
  c.mser_strain = strain[std::min(t.start, x.size() - 1)];
  if (x.size() < 50)
    why.push_back("the window holds " + std::to_string(x.size()) + " samples of " + name +
                  ", fewer than the 50 (10 batches of 5) MSER-5 needs to tell a steady state from a transient");
  else if (!t.detected)
    why.push_back(std::string("MSER-5 finds no steady state in the window: ") + name +
                  " still relaxes to its end (the truncation point, strain " + fmt(c.mser_strain) +
                  ", falls in the second half of the window " + fmt(c.window_from) + "-" + fmt(c.window_to) + ")");
  // The trend: least squares of the block means against the blocks' mean strains (the blocks of batch_means).
  const std::size_t n = x.size(), B = std::size_t(std::min<long>(blocks, long(n)));
  if (B >= 3) {
    std::vector<double> zs(B), zx(B);
    for (std::size_t k = 0; k < B; ++k) {
      const std::size_t lo = k * n / B, hi = (k + 1) * n / B;
      double ss = 0, sx = 0;
      for (std::size_t q = lo; q < hi; ++q) {
        ss += strain[q];
        sx += x[q];
      }
      zs[k] = ss / double(hi - lo);
      zx[k] = sx / double(hi - lo);
    }
    double ms = 0, mx = 0;
    for (std::size_t k = 0; k < B; ++k) {
      ms += zs[k] / double(B);
      mx += zx[k] / double(B);
    }
    double sss = 0, ssx = 0;
    for (std::size_t k = 0; k < B; ++k) {
      sss += (zs[k] - ms) * (zs[k] - ms);
      ssx += (zs[k] - ms) * (zx[k] - mx);
    }
    if (sss > 0) {
      c.trend = ssx / sss;
      double res = 0;
      for (std::size_t k = 0; k < B; ++k) {
        const double r = zx[k] - mx - c.trend * (zs[k] - ms);
        res += r * r;
      }
      c.trend_err = std::sqrt(res / double(B - 2) / sss);
      c.trend_t = c.trend_err > 0 ? std::abs(c.trend) / c.trend_err : (c.trend != 0 ? INFINITY : 0.0);
      c.trend_limit = student_t_quantile(0.995, double(B - 2));
      if (c.trend_t > c.trend_limit)
        why.push_back(std::string(name) + " drifts over the window: its trend " + fmt(c.trend) + " per unit strain (" +
                      fmt(c.trend * (c.window_to - c.window_from)) + " from strain " + fmt(c.window_from) + " to " +
                      fmt(c.window_to) + ") is " + fmt(c.trend_t) + " times its standard error " + fmt(c.trend_err) +
                      ", above the 1 % limit " + fmt(c.trend_limit) + " of " + std::to_string(B) + " blocks");
    }
  }
  c.steady = why.empty();
  for (std::size_t k = 0; k < why.size(); ++k) c.reason += (k ? "; " : "") + why[k];
  return c;
}

}  // namespace densus
