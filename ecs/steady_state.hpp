// Steady state of an observed series and the stopping rule of run.target_mu_err: the transient is
// detected by MSER-5 and the standard error of the rest comes from batch means with a lag-1
// autocorrelation check. Pure functions over spans (tests feed them synthetic series).
#pragma once
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace densus {

// MSER-5 truncation point (White 1997, "An effective truncation heuristic for bias reduction in simulation
// output", Simulation 69:323; White, Cobb & Spratt 2000, Simulation 74:45, for the batch of 5): the series is
// cut into m batch means Z_j of 5 samples and d* minimises MSER(d) = sum_{j>d} (Z_j - Zbar_d)^2 / (m - d)^2 over
// d < m/2 (a minimum in the second half means the series is too short to tell the transient from the rest).
struct Truncation {
  std::size_t start = 0;  // first sample of the steady part (5 d*)
  bool detected = false;  // at least 10 batches and the minimum in the first half
};
Truncation mser5(std::span<const double> x);

// Batch means over x with a fixed number of contiguous batches that cover every sample: batch k holds
// x[k n / B, (k + 1) n / B), so their sizes differ by one at most. mean: the mean of all n samples; err: its
// standard error from the spread of the batch means, sqrt(B / (B - 1) sum_k (n_k / n)^2 (Z_k - mean)^2) (the
// usual sqrt(sum (Z_k - mean)^2 / (B (B - 1))) when B divides n); lag1: lag-1 autocorrelation of the batch means
// (near 0 when the batches are long against the correlation time).
struct BatchMeans {
  double mean = 0, err = 0, lag1 = 0;
  long batches = 0;
  std::size_t per_batch = 0;  // the smallest batch (n / B)
  std::size_t samples = 0;    // n: every sample is in a batch
};
BatchMeans batch_means(std::span<const double> x, long batches);

// The largest lag-1 autocorrelation of B batch means accepted as uncorrelated: the one-sided 5 % point of r1
// for independent means, -1/B + 1.645/sqrt(B) (Bartlett's large-sample variance 1/B; the von Neumann ratio test
// of Fishman 1978, Management Science 24:510, is the same test to this order). B = 10: 0.42.
double lag1_limit(long batches);

// The stopping rule: the window after the MSER-5 truncation holds at least 5 samples per batch, its batch
// means pass the lag-1 check, and their standard error is at most `target`.
struct SteadyState {
  Truncation truncation;
  BatchMeans window;  // batch means of x[truncation.start:]
  bool uncorrelated = false;
  bool converged = false;  // detected, uncorrelated, enough samples, err <= target
};
SteadyState steady_state(std::span<const double> x, long batches, double target);

// Batches of the stopping rule: at least 20. With 10 the error estimate scatters by 1/sqrt(18) = 24 % and a
// rule that stops at its first crossing of the target picks the low estimates: on AR(1) series the stopped
// mean's RMS error was 1.7x the target with 10 batches, 1.1-1.6x with 20 (tests/test_steady_state.cpp).
inline long stopping_batches(long blocks) { return blocks > 20 ? blocks : 20; }

// The upper p quantile of Student's t distribution with `dof` degrees of freedom (p in (0, 1)).
double student_t_quantile(double p, double dof);

// Whether an averaging window holds a steady state, on the window's samples x at strains `strain`:
//  - MSER-5 over the window finds its truncation point in the first half of the window (and the window has the
//    10 batches of 5 samples it needs): a series that still relaxes through the window has its MSER minimum at the
//    end;
//  - the linear trend of the `blocks` block means against their mean strain is not significant: |slope| below
//    t_{0.995, blocks - 2} times its standard error from the residuals of the fit (a two-sided 1 % test, so that
//    about one steady run in a hundred is called drifting; blocks long against the correlation strain, as
//    mu_err needs them too). Fewer than 3 blocks: no trend test.
// `name` names the series in the reason ("mu").
struct WindowCheck {
  std::size_t samples = 0;
  bool mser_detected = false;
  double mser_strain = 0;                        // strain where MSER-5 cuts the window
  double trend = 0, trend_err = 0, trend_t = 0;  // slope per unit strain, its standard error, their ratio
  double trend_limit = 0;                        // t_{0.995, blocks - 2}; 0 without a trend test
  double window_from = 0, window_to = 0;         // first and last strain of the window
  bool steady = false;
  std::string reason;  // why not steady (empty when steady)
};
WindowCheck check_window(std::span<const double> strain, std::span<const double> x, long blocks, const char* name);

}  // namespace densus
