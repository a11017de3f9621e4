#include "flow/pressure_solver.hpp"

#include <dlfcn.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <type_traits>
#include <vector>

#include "flow/factor_solve.hpp"

namespace densus {
namespace {
using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
// Exposes the unknown at which CHOLMOD stopped: its factor's `minor` is a column of the permuted matrix,
// mapped back through the fill-reducing permutation.
class Cholmod : public Eigen::CholmodDecomposition<SpMat, Eigen::Lower> {
 public:
  Cholmod() { cholmod().print = 0; }  // failures are reported by us, not printed by CHOLMOD
  int64_t minor() const {
    const cholmod_factor* L = m_cholmodFactor;
    if (!L || L->minor >= L->n) return -1;
    return L->Perm ? int64_t(static_cast<const int*>(L->Perm)[L->minor]) : int64_t(L->minor);
  }
  const cholmod_factor* factor() const { return m_cholmodFactor; }
  // analyzePattern and factorize with a given elimination order (CHOLMOD_GIVEN; postordered by CHOLMOD);
  // false, with nothing factorised, when the analysis finds more than max_nonzeros in L (0: no limit).
  bool compute_given(const SpMat& A, std::span<const int32_t> order, double max_nonzeros) {
    if (m_cholmodFactor) {
      cholmod_free_factor(&m_cholmodFactor, &cholmod());
      m_cholmodFactor = nullptr;
    }
    cholmod_sparse As = Eigen::viewAsCholmod(A.selfadjointView<Eigen::Lower>());
    static_assert(std::is_same_v<int32_t, int>, "CHOLMOD's int interface");
    m_cholmodFactor = cholmod_analyze_p(&As, const_cast<int*>(order.data()), nullptr, 0, &cholmod());  // read only
    m_isInitialized = true;
    m_info = Eigen::Success;
    m_analysisIsOk = true;
    m_factorizationIsOk = false;
    if (!m_cholmodFactor) {
      m_info = Eigen::NumericalIssue;
      return true;
    }
    if (max_nonzeros > 0 && cholmod().lnz > max_nonzeros) {
      m_info = Eigen::NumericalIssue;
      return false;
    }
    factorize(A);
    return true;
  }
  const char* kind() const {
    if (!m_cholmodFactor) return "none";
    return m_cholmodFactor->is_super ? "supernodal LLt"
                                     : (m_cholmodFactor->is_ll ? "simplicial LLt" : "simplicial LDLt");
  }
};
}  // namespace

// The supernodal factor and solve call BLAS; a threaded BLAS (Debian's OpenBLAS) spins its own threads next
// to TBB's and on a loaded machine made the back-substitution 6 times slower, and its reductions may split
// by thread count. One BLAS thread: the solve is small (about 1 ms at N = 1000) and the run's parallelism
// is TBB's. Found at run time, so any BLAS links (the reference one has no such call).
void single_threaded_blas() {
  static const bool done = [] {
    for (const char* name : {"openblas_set_num_threads", "goto_set_num_threads", "omp_set_num_threads"})
      if (void* f = dlsym(RTLD_DEFAULT, name)) reinterpret_cast<void (*)(int)>(f)(1);
    return true;
  }();
  (void)done;
}

// The blocks of a supernodal factor, one per supernode, for FactorSolve; none for a simplicial one, whose
// solve stays CHOLMOD's (at N = 1000, where CHOLMOD picks it, that solve is the fastest on one thread and
// the step's loops keep to one thread while a lagged build runs: bench/results/pore_flow.md, "Cost").
std::vector<FactorBlock> factor_blocks(const cholmod_factor& L) {
  std::vector<FactorBlock> blocks;
  if (!L.is_super || !L.is_ll || L.xtype != CHOLMOD_REAL || L.itype != CHOLMOD_INT) return blocks;
  const auto* x = static_cast<const double*>(L.x);
  const auto* super = static_cast<const int*>(L.super);
  const auto* pi = static_cast<const int*>(L.pi);
  const auto* px = static_cast<const int*>(L.px);
  const auto* s = static_cast<const int*>(L.s);
  for (std::size_t k = 0; k < L.nsuper; ++k)
    blocks.push_back({super[k], super[k + 1] - super[k], pi[k + 1] - pi[k], s + pi[k], x + px[k]});
  return blocks;
}

struct PressureSolver::Impl {
  Cholmod llt;
  bool ok = false;
  std::size_t n = 0;
  FactorSolve sweeps;  // the factor's own sweeps on the run's threads (supernodal factors)
  bool own_sweeps = false;
};

PressureSolver::PressureSolver() : impl_(std::make_unique<Impl>()) {}
PressureSolver::~PressureSolver() = default;
PressureSolver::PressureSolver(PressureSolver&&) noexcept = default;
PressureSolver& PressureSolver::operator=(PressureSolver&&) noexcept = default;

SolverReport PressureSolver::factorize(std::size_t n, std::span<const int32_t> row, std::span<const int32_t> col,
                                       std::span<const double> value, std::span<const int32_t> order,
                                       double max_nonzeros) {
  SolverReport rep;
  single_threaded_blas();
  impl_ = std::make_unique<Impl>();  // a fresh CHOLMOD state per triangulation
  impl_->n = n;
  if (n == 0) {
    rep.ok = impl_->ok = true;
    rep.method = "empty";
    return rep;
  }
  std::vector<Eigen::Triplet<double, int>> t;
  t.reserve(row.size());
  double dmax = 0;
  for (std::size_t k = 0; k < row.size(); ++k) {
    t.emplace_back(row[k], col[k], value[k]);
    if (row[k] == col[k]) dmax = std::max(dmax, std::abs(value[k]));
  }
  SpMat A{Eigen::Index(n), Eigen::Index(n)};
  A.setFromTriplets(t.begin(), t.end());
  auto& f = impl_->llt;
  // The first attempt: nested dissection (METIS) and LLt, so that a matrix that is not positive definite
  // fails and is reported; simplicial below 250 factorisation flops per nonzero of L, supernodal above
  // (CHOLMOD's supernodal_switch, default 40). Measured (bench/bench_pressure_solve.cpp; bench/results/
  // pore_flow.md, "Cost"): at N = 1000 (184 flops per nonzero) METIS has 0.69 times AMD's fill, and
  // CHOLMOD's simplicial solve of one right-hand side is faster than the supernodal one (0.26 against
  // 0.33 ms; no BLAS call per supernode, no padding) and its factorisation cheaper (41 against 59 ms in the
  // run); at N = 3000 (391) the supernodal factorisation is the cheaper (257 against 317 ms) and its solve
  // on two threads 1.5 times faster; at N = 8000 (753) the simplicial factorisation is 10-14 times slower.
  // A supernodal factor is solved by the sweeps of flow/factor_solve.hpp on the run's threads. A CHOLMOD
  // built without METIS gets its default orderings (AMD first).
  bool metis = true;
  auto attempt = [&](Eigen::CholmodMode mode, double relative_shift, const char* name,
                     std::span<const int32_t> given = {}) {
    const double shift = relative_shift * dmax;
    ++rep.attempts;
    f.setMode(mode);
    cholmod_common& c = f.cholmod();
    if (mode == Eigen::CholmodAuto) {
      c.final_asis = 0;
      c.final_super = 1;
    }
    c.final_ll = mode != Eigen::CholmodLDLt;  // a simplicial factor is computed in this form
    c.supernodal_switch = 250;
    c.nmethods = metis || !given.empty() ? 1 : 0;
    c.method[0].ordering = given.empty() ? CHOLMOD_METIS : CHOLMOD_GIVEN;
    c.postorder = 1;
    f.setShift(shift);
    if (given.empty()) {
      f.compute(A);
    } else if (!f.compute_given(A, given, max_nonzeros)) {
      rep.over_fill = true;
      rep.factor_nonzeros = f.cholmod().lnz;
      return false;
    }
    if (given.empty() && metis && c.status == CHOLMOD_NOT_INSTALLED) {
      metis = false;
      c.nmethods = 0;
      f.compute(A);
    }
    if (f.info() == Eigen::Success) {
      rep.ok = true;
      rep.method = name ? name : f.kind();
      rep.shift = shift;
      rep.relative_shift = relative_shift;
      const cholmod_common& cm = f.cholmod();
      rep.factor_nonzeros = cm.lnz;
      rep.factor_flops = cm.fl;
      rep.ordering = cm.selected >= 0 ? cm.method[cm.selected].ordering : -1;
      return true;
    }
    if (rep.failed_row < 0) rep.failed_row = f.minor();
    return false;
  };
  if (order.size() != n) order = {};
  if (!attempt(Eigen::CholmodAuto, 0, nullptr, order) && rep.over_fill) return rep;
  if (!rep.ok && !attempt(Eigen::CholmodLDLt, 0, "simplicial LDLt")) {
    // Regularised retries: shift the diagonal by a growing fraction of its largest entry.
    for (double s = 1e-12; s <= 1e-2 && !rep.ok; s *= 100)
      attempt(Eigen::CholmodSupernodalLLt, s, "shifted LLt");
  }
  impl_->ok = rep.ok;
  if (rep.ok) {
    const cholmod_factor& L = *f.factor();
    std::vector<FactorBlock> blocks = factor_blocks(L);
    const std::span<const int32_t> perm =
        L.Perm ? std::span<const int32_t>(static_cast<const int32_t*>(L.Perm), n) : std::span<const int32_t>();
    impl_->own_sweeps = !blocks.empty() && impl_->sweeps.setup(n, std::move(blocks), perm);
    if (impl_->own_sweeps) {
      rep.sweep_tasks = int(impl_->sweeps.tasks());
      rep.sweep_top_share = impl_->sweeps.top_share();
      rep.sweep_wide_blocks = int(impl_->sweeps.wide_blocks());
    }
  }
  return rep;
}

std::vector<int32_t> PressureSolver::order() const {
  const cholmod_factor* L = impl_->ok ? impl_->llt.factor() : nullptr;
  if (!L || !L->Perm) return {};
  const auto* p = static_cast<const int*>(L->Perm);
  return std::vector<int32_t>(p, p + L->n);
}

void PressureSolver::solve(std::span<const double> b, std::span<double> x) const {
  const auto n = Eigen::Index(impl_->n);
  if (!impl_->ok || n == 0) {
    std::fill(x.begin(), x.end(), 0.0);
    return;
  }
  if (impl_->own_sweeps) return impl_->sweeps.solve(b, x);
  const Eigen::Map<const Eigen::VectorXd> bm(b.data(), n);
  Eigen::Map<Eigen::VectorXd> xm(x.data(), n);
  xm = impl_->llt.solve(bm);
}

}  // namespace densus
