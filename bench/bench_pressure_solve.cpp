// Cost of the DEM-PFV pressure solve on the network of a random packing (tests/flow_packing.hpp, solid
// fraction 0.6): nnz(K), nnz(L) and the factorisation and single right-hand-side solve times of CHOLMOD for
// each fill-reducing ordering (AMD, METIS, NESDIS - CHOLMOD's nested dissection, CAMD on
// its separators - and CHOLMOD's default choice) and factor kind
// (supernodal LL', simplicial LL', simplicial LDL'), solved through cholmod_solve (allocates per call, as
// Eigen's wrapper does), cholmod_solve2 with reused workspace, and the two triangular sweeps without the
// permutation; then warm-started preconditioned CG over a sequence of correlated right-hand sides, with its
// error against the direct solve. CPU time of this thread, medians. Usage: densus_bench_solve [--no-cg] [N ...]
// DENSUS_SOLVE_HEADER_ONLY=1: PoreFlow's own factorisation and the step's solve on 1 and 2 threads (wall) only;
// DENSUS_SOLVE_METIS=1: METIS's options, the ordering given to CHOLMOD (a build with METIS's header).
// --topology: how much of the triangulation survives a displacement of every sphere by d mean radii in a
// random direction (the question whether a rebuild could keep the symbolic factorisation, which needs the
// same pores and throats): the fraction of the real cells found again, and whether the set is identical.
#include <cholmod.h>
#ifdef DENSUS_HAVE_METIS
#include <metis.h>
#endif
#include <time.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <iterator>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "../tests/flow_packing.hpp"
#include "flow/pore_flow.hpp"

using namespace densus;

namespace {
double cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}
template <class F>
double time_median(int reps, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const double t0 = cpu();
    f();
    t.push_back(cpu() - t0);
  }
  return median(t);
}
template <class F>
double wall_median(int reps, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return median(t);
}
const char* ordering_name(int o) {
  switch (o) {
    case CHOLMOD_NATURAL:
      return "natural";
    case CHOLMOD_AMD:
      return "AMD";
    case CHOLMOD_METIS:
      return "METIS";
    case CHOLMOD_NESDIS:
      return "NESDIS";
    default:
      return "?";
  }
}

bool reps_only_header = false;  // DENSUS_SOLVE_HEADER_ONLY: PoreFlow's own choice and step time only

struct Case {
  int ordering;  // -1: CHOLMOD's default strategy (AMD, METIS if AMD fills badly)
  int kind;      // 0 supernodal LL', 1 simplicial LL', 2 simplicial LDL', 3 supernodal LL' changed to simplicial
};

// The lower triangle of the system as CHOLMOD's matrix (T: the triplets it came from, freed by the caller).
cholmod_sparse* cholmod_matrix(const PressureSystem& sys, cholmod_triplet*& T, cholmod_common& cm) {
  T = cholmod_allocate_triplet(sys.n, sys.n, sys.row.size(), -1, CHOLMOD_REAL, &cm);
  for (std::size_t k = 0; k < sys.row.size(); ++k) {
    static_cast<int*>(T->i)[k] = sys.row[k];
    static_cast<int*>(T->j)[k] = sys.col[k];
    static_cast<double*>(T->x)[k] = sys.value[k];
  }
  T->nnz = sys.row.size();
  return cholmod_triplet_to_sparse(T, 0, &cm);
}

#ifdef DENSUS_HAVE_METIS
// METIS through CHOLMOD against METIS_NodeND called with fewer refinement iterations, the ordering given to
// CHOLMOD: ordering + symbolic analysis, numeric factorisation, one solve (CPU of this thread, medians of 3).
void metis_options(const PressureSystem& sys, const std::vector<double>& b) {
  cholmod_common cm;
  cholmod_start(&cm);
  cm.print = 0;
  cholmod_triplet* T = nullptr;
  cholmod_sparse* A = cholmod_matrix(sys, T, cm);
  cholmod_dense* B = cholmod_allocate_dense(sys.n, 1, sys.n, CHOLMOD_REAL, &cm);
  std::copy(b.begin(), b.end(), static_cast<double*>(B->x));
  // The graph (both triangles, no diagonal) for METIS.
  const idx_t n = idx_t(sys.n);
  std::vector<std::vector<idx_t>> adj(sys.n);
  for (std::size_t e = 0; e < sys.row.size(); ++e)
    if (sys.row[e] != sys.col[e]) adj[std::size_t(sys.row[e])].push_back(sys.col[e]), adj[std::size_t(sys.col[e])].push_back(sys.row[e]);
  std::vector<idx_t> xadj(1, 0), adjncy;
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    adjncy.insert(adjncy.end(), a.begin(), a.end());
    xadj.push_back(idx_t(adjncy.size()));
  }
  // 0: CHOLMOD's own METIS call; 1-10: METIS's refinement iterations; 101-103: one iteration with random
  // matching (RM) coarsening, one-sided separator refinement, both.
  for (int niter : {0, 10, 4, 2, 1, 101, 102, 103}) {
    cm.nmethods = 1;
    cm.method[0].ordering = niter ? CHOLMOD_GIVEN : CHOLMOD_METIS;
    cm.postorder = 1;
    cm.supernodal = CHOLMOD_SUPERNODAL;
    cholmod_factor* L = nullptr;
    std::vector<idx_t> perm(sys.n), iperm(sys.n);
    double t_order = 0;
    const double ta = time_median(3, [&] {
      if (L) cholmod_free_factor(&L, &cm);
      const double t0 = cpu();
      if (niter) {
        idx_t opt[METIS_NOPTIONS];
        METIS_SetDefaultOptions(opt);
        opt[METIS_OPTION_NITER] = niter > 100 ? 1 : niter;
        if (niter == 101 || niter == 103) opt[METIS_OPTION_CTYPE] = METIS_CTYPE_RM;
        if (niter == 102 || niter == 103) opt[METIS_OPTION_RTYPE] = METIS_RTYPE_SEP1SIDED;
        METIS_NodeND(const_cast<idx_t*>(&n), xadj.data(), adjncy.data(), nullptr, opt, perm.data(), iperm.data());
      }
      t_order = cpu() - t0;
      L = niter ? cholmod_analyze_p(A, reinterpret_cast<int*>(perm.data()), nullptr, 0, &cm) : cholmod_analyze(A, &cm);
    });
    const double tf = time_median(3, [&] { cholmod_factorize(A, L, &cm); });
    const double ts = time_median(21, [&] {
      cholmod_dense* x = cholmod_solve(CHOLMOD_A, L, B, &cm);
      cholmod_free_dense(&x, &cm);
    });
    std::printf("  niter %2d%s nnz(L) %9.0f  ordering %6.1f ms  ordering + analysis %6.1f ms  factor %6.1f ms  solve %6.3f ms\n",
                niter, niter ? "" : " (CHOLMOD's METIS call)", cm.lnz, 1e3 * t_order, 1e3 * ta, 1e3 * tf, 1e3 * ts);
    cholmod_free_factor(&L, &cm);
  }
  cholmod_free_dense(&B, &cm);
  cholmod_free_sparse(&A, &cm);
  cholmod_free_triplet(&T, &cm);
  cholmod_finish(&cm);
}
#endif

void run(int n, bool cg_too) {
  const testing::Packing p = testing::random_packing(n, 0.6, 1, 0.2, 300, 1e-2);
  PoreFlow f;
  f.rebuild(p.box, p.pos, p.radius, p.y_bottom, p.y_top, FlowParams{});
  const PressureSystem& sys = f.system();
  std::vector<Vec3> v = testing::random_velocities(p.pos.size(), 7);
  const Vec3 plates[2] = {};
  const int reps = n <= 1000 ? 301 : 41;
  const double t_step = time_median(reps, [&] { f.solve(p.pos, v, p.y_bottom, p.y_top, plates); });
  std::vector<double> b(f.rhs().begin(), f.rhs().end());
#ifdef DENSUS_HAVE_METIS
  if (std::getenv("DENSUS_SOLVE_METIS")) {
    std::printf("N = %d: %zu unknowns\n", n, f.system().n);
    return metis_options(f.system(), b);
  }
#endif
  if (reps_only_header) {
    // Wall time of the step's solve on 1 and 2 threads (the factor's sweeps split over subtrees).
    double wall[2];
    for (int t = 1; t <= 2; ++t) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(t));
      wall[t - 1] = wall_median(reps, [&] { f.solve(p.pos, v, p.y_bottom, p.y_top, plates); });
    }
    const SolverReport& s = f.report().solver;
    std::printf("N = %d: PoreFlow: %s, nnz(L) %.0f, flops/nnz(L) %.0f, factorisation %.1f ms, solve %.3f ms CPU; "
                "wall 1 thread %.3f ms, 2 threads %.3f ms (%.2fx; %d tasks, top %.1f %% of L)\n",
                n, s.method.c_str(), s.factor_nonzeros, s.factor_flops / s.factor_nonzeros,
                1e3 * f.report().seconds_factorisation, 1e3 * t_step, 1e3 * wall[0], 1e3 * wall[1],
                wall[0] / wall[1], s.sweep_tasks, 100 * s.sweep_top_share);
    return;
  }

  cholmod_common cm;
  cholmod_start(&cm);
  cm.print = 0;
  cholmod_triplet* T = nullptr;
  cholmod_sparse* A = cholmod_matrix(sys, T, cm);
  const double nnzK = 2.0 * double(cholmod_nnz(A, &cm)) - double(sys.n);
  cholmod_dense* B = cholmod_allocate_dense(sys.n, 1, sys.n, CHOLMOD_REAL, &cm);
  std::copy(b.begin(), b.end(), static_cast<double*>(B->x));
  const SolverReport& rep = f.report().solver;
  std::printf(
      "N = %d: %zu unknowns, nnz(K) = %.0f (full), PoreFlow: %s, ordering %d, nnz(L) %.0f, flops/nnz(L) %.0f, "
      "factorisation %.1f ms, solve (rhs + back-substitution) %.3f ms\n",
      n, sys.n, nnzK, rep.method.c_str(), rep.ordering, rep.factor_nonzeros, rep.factor_flops / rep.factor_nonzeros,
      1e3 * f.report().seconds_factorisation, 1e3 * t_step);
  std::printf("%-8s %-16s %10s %10s %9s %9s %9s %9s %9s\n", "ordering", "factor", "nnz(L)", "stored", "analyse",
              "factor", "solve", "solve2", "L,Lt");
  std::vector<double> x_ref;
  const Case cases[] = {{-1, 0},          {CHOLMOD_AMD, 0},   {CHOLMOD_METIS, 0},  {CHOLMOD_NESDIS, 0},
                        {CHOLMOD_AMD, 3}, {CHOLMOD_METIS, 3}, {CHOLMOD_NESDIS, 3}, {-1, 1},
                        {CHOLMOD_AMD, 1}, {CHOLMOD_METIS, 1}, {CHOLMOD_NESDIS, 1}, {-1, 2},
                        {CHOLMOD_AMD, 2}, {CHOLMOD_METIS, 2}, {CHOLMOD_NESDIS, 2}};
  const char* kinds[] = {"supernodal LL'", "simplicial LL'", "simplicial LDL'", "super -> simpl."};
  for (const Case& c : cases) {
    if (c.ordering < 0) {
      cm.nmethods = 0;
    } else {
      cm.nmethods = 1;
      cm.method[0].ordering = c.ordering;
    }
    cm.postorder = 1;
    cm.supernodal = c.kind == 0 || c.kind == 3 ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
    cm.final_ll = c.kind == 1;
    cholmod_factor* L = nullptr;
    const double ta = time_median(3, [&] {
      if (L) cholmod_free_factor(&L, &cm);
      L = cholmod_analyze(A, &cm);
    });
    const int chosen = cm.method[cm.selected].ordering;
    cholmod_factor* L0 = cholmod_copy_factor(L, &cm);  // the symbolic factor, for the repetitions
    const double tf = time_median(3, [&] {
      if (c.kind == 3 && !L->is_super) {
        cholmod_free_factor(&L, &cm);
        L = cholmod_copy_factor(L0, &cm);
      }
      cholmod_factorize(A, L, &cm);
      // BLAS-3 supernodal factorisation, then the simplicial (packed, padding dropped) form for the solves.
      if (c.kind == 3) cholmod_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, L, &cm);
    });
    cholmod_free_factor(&L0, &cm);
    double lnz = cm.lnz;
    if (c.kind == 3) {
      lnz = 0;
      for (std::size_t k = 0; k < sys.n; ++k) lnz += static_cast<const int*>(L->nz)[k];
    }
    const double stored = L->is_super ? double(L->xsize) : lnz;
    cholmod_dense* X = nullptr;
    const double ts = time_median(reps, [&] {
      cholmod_dense* x = cholmod_solve(CHOLMOD_A, L, B, &cm);
      cholmod_free_dense(&x, &cm);
    });
    cholmod_dense *Y = nullptr, *E = nullptr;
    const double ts2 = time_median(reps, [&] { cholmod_solve2(CHOLMOD_A, L, B, nullptr, &X, nullptr, &Y, &E, &cm); });
    // The two sweeps on an already permuted right-hand side (what an assembly in the factor's order saves).
    cholmod_dense *X2 = nullptr, *Y2 = nullptr, *E2 = nullptr;
    const int fwd = L->is_ll ? CHOLMOD_L : CHOLMOD_LD, bwd = L->is_ll ? CHOLMOD_Lt : CHOLMOD_DLt;
    const double tlt = time_median(reps, [&] {
      cholmod_solve2(fwd, L, B, nullptr, &X2, nullptr, &Y2, &E2, &cm);
      cholmod_solve2(bwd, L, X2, nullptr, &X2, nullptr, &Y2, &E2, &cm);
    });
    const double* x = static_cast<const double*>(X->x);
    if (x_ref.empty()) x_ref.assign(x, x + sys.n);
    double err = 0, scale = 0;
    for (std::size_t k = 0; k < sys.n; ++k)
      err = std::max(err, std::abs(x[k] - x_ref[k])), scale = std::max(scale, std::abs(x_ref[k]));
    std::printf("%-8s %-16s %10.0f %10.0f %7.2fms %7.2fms %7.3fms %7.3fms %7.3fms  (max |x - x_0| / max |x_0| %.1e)\n",
                c.ordering < 0 ? (std::string("def:") + ordering_name(chosen)).c_str() : ordering_name(chosen),
                kinds[c.kind], lnz, stored, 1e3 * ta, 1e3 * tf, 1e3 * ts, 1e3 * ts2, 1e3 * tlt, err / scale);
    cholmod_free_dense(&X, &cm);
    cholmod_free_dense(&Y, &cm);
    cholmod_free_dense(&E, &cm);
    cholmod_free_dense(&X2, &cm);
    cholmod_free_dense(&Y2, &cm);
    cholmod_free_dense(&E2, &cm);
    cholmod_free_factor(&L, &cm);
  }

  // Warm-started preconditioned CG over correlated right-hand sides: velocities following an
  // Ornstein-Uhlenbeck sequence with correlation time tau steps, x_0 = the previous step's pressure.
  using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  std::vector<Eigen::Triplet<double, int>> tr;
  for (std::size_t k = 0; k < sys.row.size(); ++k) tr.emplace_back(sys.row[k], sys.col[k], sys.value[k]);
  SpMat K(Eigen::Index(sys.n), Eigen::Index(sys.n));
  K.setFromTriplets(tr.begin(), tr.end());
  SpMat Kf = K.selfadjointView<Eigen::Lower>();
  cm.nmethods = 0;
  cm.supernodal = CHOLMOD_SUPERNODAL;
  cholmod_factor* L = cholmod_analyze(A, &cm);
  cholmod_factorize(A, L, &cm);
  for (int tau : {20, 200}) {
    if (!cg_too) break;
    for (double tol : {1e-6, 1e-9}) {
      Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> cg;
      cg.setTolerance(tol);
      cg.compute(Kf);
      std::mt19937_64 rng(11);
      std::normal_distribution<double> g(0, 1);
      const double c = 1 - 1.0 / tau, s = std::sqrt(1 - c * c);
      std::vector<Vec3> vel = testing::random_velocities(p.pos.size(), 7);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(Eigen::Index(sys.n));
      std::vector<double> it, tcg, err;
      for (int step = 0; step < 60; ++step) {
        for (auto& u : vel) u = u * c + Vec3{g(rng), g(rng), g(rng)} * s;
        f.solve(p.pos, vel, p.y_bottom, p.y_top, plates);
        const Eigen::Map<const Eigen::VectorXd> bb(f.rhs().data(), Eigen::Index(sys.n));
        const double t0 = cpu();
        x = cg.solveWithGuess(bb, x);
        const double t1 = cpu() - t0;
        std::copy(f.rhs().begin(), f.rhs().end(), static_cast<double*>(B->x));
        cholmod_dense* xd = cholmod_solve(CHOLMOD_A, L, B, &cm);
        const Eigen::Map<const Eigen::VectorXd> xr(static_cast<const double*>(xd->x), Eigen::Index(sys.n));
        if (step >= 10) {  // after the start-up from zero
          it.push_back(double(cg.iterations()));
          tcg.push_back(t1);
          err.push_back((x - xr).lpNorm<Eigen::Infinity>() / xr.lpNorm<Eigen::Infinity>());
        }
        cholmod_free_dense(&xd, &cm);
      }
      std::printf(
          "PCG (incomplete Cholesky), warm start, tau = %d steps, tol %.0e: %.0f iterations, %.3f ms, "
          "max error / max |p| %.1e (medians of 50 steps; max error %.1e)\n",
          tau, tol, median(it), 1e3 * median(tcg), median(err), *std::max_element(err.begin(), err.end()));
    }
  }
  cholmod_free_factor(&L, &cm);
  cholmod_free_dense(&B, &cm);
  cholmod_free_sparse(&A, &cm);
  cholmod_free_triplet(&T, &cm);
  cholmod_finish(&cm);
}
// Real cells as sorted (particle, image shift) quadruples: the same pore whatever CGAL's cell order.
std::vector<std::array<int64_t, 4>> cell_keys(const TriMesh& m) {
  std::vector<std::array<int64_t, 4>> keys;
  for (int32_t c : m.real_cells) {
    std::array<int64_t, 4> k;
    for (std::size_t j = 0; j < 4; ++j) {
      const auto v = std::size_t(m.cell_vertex[std::size_t(c)][j]);
      k[j] = (int64_t(m.vertex_particle[v]) + 2) * 16 + (m.vertex_sx[v] + 2) * 4 + (m.vertex_sz[v] + 2);
    }
    std::sort(k.begin(), k.end());
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

void topology(int n) {
  const testing::Packing p = testing::random_packing(n, 0.6, 1, 0.2, 300, 1e-2);
  double rmean = 0;
  for (double r : p.radius) rmean += r / double(p.radius.size());
  PoreFlow f0;
  f0.rebuild(p.box, p.pos, p.radius, p.y_bottom, p.y_top, FlowParams{});
  const auto k0 = cell_keys(f0.mesh());
  for (double d : {0.001, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.4}) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g;
    std::vector<Vec3> q = p.pos;
    for (Vec3& x : q) {
      Vec3 u{g(rng), g(rng), g(rng)};
      x += u * (d * rmean / std::sqrt(norm2(u)));
    }
    const double change = f0.edge_change(q), t_change = time_median(101, [&] { f0.edge_change(q); });
    PoreFlow f;
    f.rebuild(p.box, q, p.radius, p.y_bottom, p.y_top, FlowParams{});
    const auto k1 = cell_keys(f.mesh());
    std::vector<std::array<int64_t, 4>> common;
    std::set_intersection(k0.begin(), k0.end(), k1.begin(), k1.end(), std::back_inserter(common));
    std::printf(
        "N = %d, displacement %.3f mean radii: %zu of %zu real cells kept (%.1f %%), %zu new cells, "
        "same triangulation: %s; largest edge change %.2f mean radii (PoreFlow::edge_change: %.3f ms)\n",
        n, d, common.size(), k0.size(), 100.0 * double(common.size()) / double(k0.size()), k1.size() - common.size(),
        common.size() == k0.size() && k1.size() == k0.size() ? "yes" : "no", change / rmean, 1e3 * t_change);
  }
}
}  // namespace

int main(int argc, char** argv) {
  single_threaded_blas();
  bool cg = true, topo = false;
  std::vector<int> sizes;
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) == "--no-cg")
      cg = false;
    else if (std::string(argv[a]) == "--topology")
      topo = true;
    else
      sizes.push_back(std::atoi(argv[a]));
  }
  if (sizes.empty()) sizes.push_back(1000);
  if (std::getenv("DENSUS_SOLVE_HEADER_ONLY")) reps_only_header = true;
  for (int n : sizes) topo ? topology(n) : run(n, cg);
}
