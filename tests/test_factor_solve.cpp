// The pressure solve's own triangular sweeps (flow/factor_solve.hpp) against the system they solve: the
// residual of K x = b, the same bits on 1 and 2 threads, and the shapes of factor they accept.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "flow/factor_solve.hpp"
#include "flow/pressure_solver.hpp"

using namespace densus;

namespace {
// A network like the pores': a grid graph (n^3 in 3D, n^2 in 2D) with conductances log-uniform over four
// decades, and one face held at an imposed pressure (a conductance to it on the diagonal). Lower triangle.
struct Laplacian {
  std::size_t n = 0;
  std::vector<int32_t> row, col;
  std::vector<double> val;
};
Laplacian grid(int side, int dim, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> decade(-2, 2);
  const int nz = dim == 3 ? side : 1;
  auto id = [&](int i, int j, int k) { return int32_t((k * side + j) * side + i); };
  Laplacian L;
  L.n = std::size_t(side) * side * nz;
  std::vector<double> diag(L.n, 0.0);
  auto link = [&](int32_t a, int32_t b) {
    const double g = std::pow(10.0, decade(rng));
    diag[std::size_t(a)] += g;
    diag[std::size_t(b)] += g;
    L.row.push_back(std::max(a, b));
    L.col.push_back(std::min(a, b));
    L.val.push_back(-g);
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        if (i + 1 < side) link(id(i, j, k), id(i + 1, j, k));
        if (j + 1 < side) link(id(i, j, k), id(i, j + 1, k));
        if (k + 1 < nz) link(id(i, j, k), id(i, j, k + 1));
        if (j == 0) diag[std::size_t(id(i, j, k))] += std::pow(10.0, decade(rng));  // the imposed face
      }
  for (std::size_t a = 0; a < L.n; ++a) {
    L.row.push_back(int32_t(a));
    L.col.push_back(int32_t(a));
    L.val.push_back(diag[a]);
  }
  return L;
}
// Norm-wise backward error of x: |K x - b|_inf / (|K|_inf |x|_inf + |b|_inf).
double backward_error(const Laplacian& L, const std::vector<double>& x, const std::vector<double>& b) {
  std::vector<double> r(b), rowsum(L.n, 0.0);
  for (std::size_t e = 0; e < L.row.size(); ++e) {
    const auto i = std::size_t(L.row[e]), j = std::size_t(L.col[e]);
    r[i] -= L.val[e] * x[j];
    rowsum[i] += std::abs(L.val[e]);
    if (i != j) {
      r[j] -= L.val[e] * x[i];
      rowsum[j] += std::abs(L.val[e]);
    }
  }
  auto inf = [](const std::vector<double>& v) {
    double m = 0;
    for (double a : v) m = std::max(m, std::abs(a));
    return m;
  };
  return inf(r) / (inf(rowsum) * inf(x) + inf(b));
}
std::vector<double> random_rhs(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<double> b(n);
  for (double& v : b) v = g(rng);
  return b;
}
SolverReport factor_supernodal(PressureSolver& s, const Laplacian& L) {
  const SolverReport rep = s.factorize(L.n, L.row, L.col, L.val);
  EXPECT_TRUE(rep.ok);
  EXPECT_EQ(rep.method, "supernodal LLt");
  return rep;
}
// K x = b solved on 1 and on 2 threads: each to round-off, both the same bits; the solution.
std::vector<double> solve_on_1_and_2_threads(const PressureSolver& s, const Laplacian& L, const std::vector<double>& b) {
  std::vector<double> x[2];
  for (int t = 1; t <= 2; ++t) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(t));
    x[t - 1].assign(L.n, 0.0);
    s.solve(b, x[t - 1]);
    EXPECT_LT(backward_error(L, x[t - 1], b), 1e-14) << t << " threads";
  }
  EXPECT_EQ(std::memcmp(x[0].data(), x[1].data(), L.n * sizeof(double)), 0);
  return x[0];
}
}  // namespace

// A 3D network large enough for CHOLMOD's supernodal factor, tasks on the tree and wide top blocks: the
// solution satisfies K x = b to round-off, and 1 and 2 threads give the same bits.
TEST(FactorSolve, SupernodalSweepsSolveTheSystemWithTheSameBitsOnAnyThreadCount) {
  const Laplacian L = grid(26, 3, 1);
  PressureSolver s;
  const SolverReport rep = factor_supernodal(s, L);
  EXPECT_GE(rep.sweep_tasks, 2);
  EXPECT_GE(rep.sweep_wide_blocks, 1);  // the root separator (about 26^2 columns)
  const std::vector<double> b = random_rhs(L.n, 2);
  const std::vector<double> x = solve_on_1_and_2_threads(s, L, b);
  // Repeated solves reuse the buffers: the same result again.
  std::vector<double> again(L.n);
  s.solve(b, again);
  EXPECT_EQ(std::memcmp(x.data(), again.data(), L.n * sizeof(double)), 0);
}

// The same network split into many small tasks (and so a larger top): still the system's solution, the same
// bits on 1 and 2 threads.
TEST(FactorSolve, ManySmallTasksSolveTheSystem) {
  const double share = FactorSolve::max_task_share;
  FactorSolve::max_task_share = 1.0 / 64;
  const Laplacian L = grid(26, 3, 3);
  PressureSolver s;
  const SolverReport rep = factor_supernodal(s, L);
  FactorSolve::max_task_share = share;
  EXPECT_GE(rep.sweep_tasks, 16);
  solve_on_1_and_2_threads(s, L, random_rhs(L.n, 4));
}

// A 2D network: CHOLMOD's simplicial factor, solved by CHOLMOD itself.
TEST(FactorSolve, SimplicialFactorKeepsCholmodsSolve) {
  const Laplacian L = grid(40, 2, 5);
  PressureSolver s;
  const SolverReport rep = s.factorize(L.n, L.row, L.col, L.val);
  ASSERT_TRUE(rep.ok);
  EXPECT_EQ(rep.method, "simplicial LLt");
  EXPECT_EQ(rep.sweep_tasks, 0);
  const std::vector<double> b = random_rhs(L.n, 6);
  std::vector<double> x(L.n);
  s.solve(b, x);
  EXPECT_LT(backward_error(L, x, b), 1e-14);
}

// A hand-made factor: L = [[2, 0, 0], [1, 3, 0], [0, 2, 4]] in blocks {column 0} and {columns 1-2}, with the
// permutation (2, 0, 1): x = K^-1 b with K = P^T L L^T P, checked against the sweeps by hand.
TEST(FactorSolve, HandMadeFactorAndRejectedShapes) {
  const int32_t rows0[] = {0, 1}, rows1[] = {1, 2};
  const double vals0[] = {2, 1}, vals1[] = {3, 2, 0, 4};  // column-major 2 x 2: (3, 2; 0, 4), lower part used
  std::vector<FactorBlock> blocks = {{0, 1, 2, rows0, vals0}, {1, 2, 2, rows1, vals1}};
  const int32_t perm[] = {2, 0, 1};
  FactorSolve f;
  ASSERT_TRUE(f.setup(3, blocks, perm));
  // y = L^-1 (b[2], b[0], b[1]); z = L^-T y; x[perm[k]] = z[k]. With b = (1, 2, 3): P b = (3, 1, 2).
  // L y = (3, 1, 2): y0 = 1.5, y1 = (1 - 1.5) / 3 = -1/6, y2 = (2 + 2/6) / 4 = 7/12.
  // L^T z = y: z2 = 7/48, z1 = (-1/6 - 2 z2) / 3 = -11/72, z0 = (1.5 - z1) / 2 = 119/144.
  const double b[] = {1, 2, 3};
  double x[3];
  f.solve(b, x);
  EXPECT_NEAR(x[2], 119.0 / 144, 1e-15);
  EXPECT_NEAR(x[0], -11.0 / 72, 1e-15);
  EXPECT_NEAR(x[1], 7.0 / 48, 1e-15);
  // Shapes the sweeps cannot take: a block not starting at the next column, rows not ascending.
  std::vector<FactorBlock> gap = {{0, 1, 2, rows0, vals0}, {2, 1, 1, rows1 + 1, vals1}};
  EXPECT_FALSE(f.setup(3, gap, perm));
  const int32_t unsorted[] = {0, 2, 1};
  std::vector<FactorBlock> bad = {{0, 1, 3, unsorted, vals1}, {1, 2, 2, rows1, vals1}};
  EXPECT_FALSE(f.setup(3, bad, perm));
}
