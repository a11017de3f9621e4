// The stopping rule of run.target_mu_err (ecs/steady_state.hpp) on synthetic series with a known transient and a
// known standard error, and one short real run that stops itself on its target.
#include "tests/scratch.hpp"
#include "ecs/steady_state.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"

using namespace densus;

namespace {

// AR(1) noise x_k = a x_{k-1} + e_k, e ~ N(0, s^2): stationary variance s^2/(1 - a^2), long-run variance
// (the variance of the mean times n) s^2/(1 - a)^2.
std::vector<double> ar1(std::size_t n, double a, double s, std::mt19937_64& rng) {
  std::normal_distribution<double> e(0, s);
  std::vector<double> x(n);
  double v = e(rng) / std::sqrt(1 - a * a);  // start in the stationary distribution
  for (auto& xk : x) xk = v = a * v + e(rng);
  return x;
}

}  // namespace

// A step transient: 300 samples 5 noise standard deviations off, then steady (2000 samples). MSER-5 never
// cuts before the step and cuts within 100 samples (5 % of the series) after it in at least 90 % of the series
// (it over-trims a little: dropping a few more noisy samples can lower the variance of the rest).
TEST(SteadyState, Mser5FindsAStepTransient) {
  std::mt19937_64 rng(7);
  int near = 0;
  const int trials = 100;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<double> x = ar1(2000, 0.5, 1.0, rng);
    const double sd = 1 / std::sqrt(1 - 0.25);
    for (int k = 0; k < 300; ++k) x[k] += 5 * sd;
    const Truncation t = mser5(x);
    EXPECT_GE(t.start, 300u) << "trial " << trial;
    near += t.detected && t.start <= 400;
  }
  EXPECT_GE(near, 90);
}

// An exponential transient A exp(-k/tau): MSER-5 cuts where the remaining bias of the mean is below twice the
// window's own standard error (it minimises a mean squared error, so it leaves a bias of the order of the
// standard error, measured up to 1.5x), between 2 and 6 tau.
TEST(SteadyState, Mser5CutsAnExponentialTransientWhereItsBiasIsBelowTheError) {
  std::mt19937_64 rng(11);
  const double a = 0.5, s = 0.05, tau = 100, A = 1.0;  // transient 10x the noise sd at the start
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> x = ar1(3000, a, s, rng);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] += A * std::exp(-double(k) / tau);
    const Truncation t = mser5(x);
    ASSERT_TRUE(t.detected);
    const double n = double(x.size() - t.start);
    const double bias = A * tau * std::exp(-double(t.start) / tau) / n;  // mean of the rest of the exponential
    const double err = s / (1 - a) / std::sqrt(n);
    EXPECT_LT(bias, 2 * err) << "trial " << trial << " start " << t.start;
    EXPECT_LT(double(t.start), 6 * tau) << "trial " << trial;
    EXPECT_GT(double(t.start), 2 * tau) << "trial " << trial;  // the transient is 20x the noise sd at k = 0
  }
}

// A series too short to show a steady part (monotone drift) is not called detected.
TEST(SteadyState, Mser5DoesNotCallADriftSteady) {
  std::mt19937_64 rng(3);
  std::vector<double> x = ar1(500, 0.5, 0.01, rng);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] += 1.0 - double(k) / 500.0;
  EXPECT_FALSE(mser5(x).detected);
  EXPECT_FALSE(steady_state(x, 10, 1.0).converged);
}

// Batches cover every sample, their sizes differing by one at most: x = 1..7 in 3 batches {1, 2}, {3, 4},
// {5, 6, 7} has the mean of all seven (4, not the mean of the batch means 11/3), the error
// sqrt(3/2 ((2/7)^2 2.5^2 + (2/7)^2 0.5^2 + (3/7)^2 2^2)) = sqrt(93/49) and the lag-1 autocorrelation
// ((-2.5)(-0.5) + (-0.5)(2)) / (2.5^2 + 0.5^2 + 2^2) = 0.25 / 10.5, all by hand.
TEST(SteadyState, BatchMeansCoverEverySample) {
  const std::vector<double> x{1, 2, 3, 4, 5, 6, 7};
  const BatchMeans b = batch_means(x, 3);
  EXPECT_EQ(b.samples, 7u);
  EXPECT_EQ(b.per_batch, 2u);
  EXPECT_DOUBLE_EQ(b.mean, 4.0);
  EXPECT_NEAR(b.err, std::sqrt(93.0 / 49.0), 1e-14);
  EXPECT_NEAR(b.lag1, 0.25 / 10.5, 1e-14);
  // B dividing n: the textbook batch means, sqrt(sum (Z_k - mean)^2 / (B (B - 1))): Z = 1.5, 3.5, 5.5, 7.5
  const BatchMeans e = batch_means(std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8}, 4);
  EXPECT_DOUBLE_EQ(e.mean, 4.5);
  EXPECT_NEAR(e.err, std::sqrt((9.0 + 1.0 + 1.0 + 9.0) / 12.0), 1e-14);
}

// Student's t quantiles against the tables (Abramowitz & Stegun, table 26.10).
TEST(SteadyState, StudentTQuantiles) {
  EXPECT_NEAR(student_t_quantile(0.995, 8), 3.355387, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228139, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.995, 1), 63.65674, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.95, 3), 2.353363, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.995, 1000), 2.580755, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.025, 10), -2.228139, 1e-5);
}

// check_window on stationary AR(1) windows (2000 samples, correlation time 2 samples, 10 blocks): called steady in
// at least 95 % of 400 series (measured 394: the trend test alone errs in 1 %, 2 here); on windows that still relax
// (the exponential decay of a start-up, mu = 2.1 + 5 exp(-strain / 0.4) over strain 0.5 to 1.5, as a sweep point at
// strain 1.5 averaged from 0.5 showed it): never, with the trend in the reason and a negative slope.
TEST(SteadyState, CheckWindowTellsASteadyWindowFromARelaxingOne) {
  std::mt19937_64 rng(17);
  const std::size_t n = 2000;
  std::vector<double> strain(n);
  for (std::size_t k = 0; k < n; ++k) strain[k] = 0.5 + double(k) / double(n);
  int steady = 0, trend_alarm = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x = ar1(n, 0.5, 0.05, rng);
    for (auto& v : x) v += 2.1;
    const WindowCheck c = check_window(strain, x, 10, "mu");
    steady += c.steady;
    trend_alarm += c.trend_t > c.trend_limit;
    EXPECT_NEAR(c.trend_limit, 3.355387, 1e-5);
  }
  EXPECT_GE(steady, int(0.95 * trials));
  EXPECT_LE(trend_alarm, int(0.03 * trials));
  for (int t = 0; t < 50; ++t) {
    std::vector<double> x = ar1(n, 0.5, 0.05, rng);
    for (std::size_t k = 0; k < n; ++k) x[k] += 2.1 + 5 * std::exp(-strain[k] / 0.4);
    const WindowCheck c = check_window(strain, x, 10, "mu");
    EXPECT_FALSE(c.steady) << "trial " << t;
    EXPECT_LT(c.trend, 0.0);
    EXPECT_GT(c.trend_t, c.trend_limit);
    EXPECT_NE(c.reason.find("mu drifts over the window"), std::string::npos) << c.reason;
  }
  // Too short for MSER-5: not called steady, and the reason says why.
  std::vector<double> x = ar1(40, 0.5, 0.05, rng);
  const WindowCheck c = check_window(std::span<const double>(strain).first(40), x, 10, "mu");
  EXPECT_FALSE(c.steady);
  EXPECT_NE(c.reason.find("holds 40 samples of mu, fewer than the 50"), std::string::npos) << c.reason;
}

// Batch means on stationary AR(1): the mean square of the estimated error over many series equals the
// known variance of the mean s^2/((1-a)^2 n) within 10 %, and the lag-1 check passes about 95 % of the time
// when the batches are long against the correlation time (1/(1-a) = 2 samples here, batches of 2000).
TEST(SteadyState, BatchMeansErrorMatchesTheKnownStandardError) {
  std::mt19937_64 rng(5);
  const double a = 0.5, s = 1.0;
  const std::size_t n = 20000;
  const double known = s / (1 - a) / std::sqrt(double(n));
  double sum2 = 0;
  int pass = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const BatchMeans b = batch_means(ar1(n, a, s, rng), 10);
    sum2 += b.err * b.err;
    pass += b.lag1 <= lag1_limit(10);
  }
  EXPECT_NEAR(std::sqrt(sum2 / trials) / known, 1.0, 0.05);
  EXPECT_NEAR(double(pass) / trials, 0.95, 0.04);
}

// Batches as short as the correlation time (a = 0.995: 200 samples, batches of 200) fail the lag-1 check far
// more often than the 5 % of independent batch means.
TEST(SteadyState, Lag1CheckRejectsShortBatches) {
  std::mt19937_64 rng(9);
  int fail = 0;
  for (int t = 0; t < 200; ++t) fail += batch_means(ar1(4000, 0.995, 1.0, rng), 20).lag1 > lag1_limit(20);
  EXPECT_GT(fail, 60);  // > 30 %
}

// The stopping rule applied every observation to a growing series with a transient (AR(1), correlation time
// 9 samples): at the stop the error reached is <= the target and the known standard error of the window mean,
// s/((1 - a) sqrt(n_window)), is the target within 20 % on average over 100 series. The actual error of the
// stopped mean against the true mean is larger (a rule that stops at the first crossing keeps low error
// estimates): its RMS stays below twice the target (measured 1.1-1.6x; RESULTS.md).
TEST(SteadyState, StoppedMeanHasTheRequestedError) {
  std::mt19937_64 rng(13);
  const double a = 0.8, s = 0.05, mu = 0.75, target = 0.005;
  double sum2 = 0, known = 0;
  int stopped = 0;
  const long B = stopping_batches(10);
  for (int t = 0; t < 100; ++t) {
    std::vector<double> x = ar1(40000, a, s, rng);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] += mu + 0.3 * std::exp(-double(k) / 200.0);
    for (std::size_t n = 50; n <= x.size(); n += 20) {  // the run checks once per observation row
      const SteadyState st = steady_state(std::span<const double>(x.data(), n), B, target);
      if (!st.converged) continue;
      EXPECT_LE(st.window.err, target);
      sum2 += (st.window.mean - mu) * (st.window.mean - mu);
      known += s / (1 - a) / std::sqrt(double(n - st.truncation.start));
      ++stopped;
      break;
    }
  }
  ASSERT_EQ(stopped, 100);
  EXPECT_NEAR(known / stopped / target, 1.0, 0.2);
  EXPECT_LT(std::sqrt(sum2 / stopped) / target, 2.0);
}

// A short real run (dry, N = 300) stops itself on its target before the strain cap; summary.json records the
// detected transient, the window and the error reached, and its mu_err is that error.
TEST(SteadyState, RealRunStopsOnTarget) {
  const std::string dir = scratch_dir("stop");
  std::filesystem::remove_all(dir);
  const char* text =
      "[particles]\ncount = 300\nseed = 4\n[shear]\ninertial_number = 0.1\n"
      "[run]\nstrain = 30\ntarget_mu_err = 0.01\nobserve_interval = 50\n[output]\nprogress = false\n";
  RunOptions opt;
  opt.out_dir = dir;
  opt.threads = 1;
  opt.quiet = true;
  Simulation sim(load_scene_text(text, "stop.toml"), opt);
  sim.run();
  std::ifstream in(dir + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["stop_reason"], "target_mu_err");
  EXPECT_LT(j["strain"].get<double>(), 30.0);
  EXPECT_TRUE(j["transient_detected"].get<bool>());
  const double from = j["window_strain"][0], to = j["window_strain"][1];
  EXPECT_DOUBLE_EQ(from, j["transient_strain"].get<double>());
  EXPECT_DOUBLE_EQ(from, j["average_from_strain"].get<double>());
  EXPECT_LT(from, 0.5 * to);
  EXPECT_LE(j["mu_err_reached"].get<double>(), 0.01);
  EXPECT_LT(j["mu_err"].get<double>(), 2 * 0.01);  // run.blocks = 10 batches of the same window
  EXPECT_LE(j["mu_batch_lag1"].get<double>(), j["mu_batch_lag1_limit"].get<double>());
  // The window after the detected transient is a steady one: MSER-5 finds it, and mu has no significant trend.
  EXPECT_EQ(j["steady"], true) << j["steady_reason"];
  EXPECT_TRUE(j["steady_reason"].is_null());
  EXPECT_EQ(j["mu_window_mser5"], true);
  EXPECT_LT(std::abs(j["mu_trend"].get<double>()), j["mu_trend_limit"].get<double>() * j["mu_trend_err"].get<double>());
  // Every sample of the window is in the average and in its count.
  EXPECT_EQ(j["window_samples"], j["average_samples"]);
  std::filesystem::remove_all(dir);
}
