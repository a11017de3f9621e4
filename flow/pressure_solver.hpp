// The pressure system K p = b of the pore network (paper eq. 4), factorised once per triangulation with
// CHOLMOD (LLt through Eigen's CholmodSupport, METIS ordering, supernodal or simplicial as CHOLMOD chooses)
// and back-substituted every step (the factor's sweeps on the run's threads: flow/factor_solve.hpp). A matrix that is
// not positive definite is reported with the failing unknown and retried (simplicial LDLt, then with a
// growing diagonal shift); the solver never aborts or hangs. Eigen and CHOLMOD stay inside the .cpp.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace densus {

struct SolverReport {
  bool ok = false;
  std::string method;       // "supernodal LLt" / "simplicial LLt" (first attempt), "simplicial LDLt", "shifted LLt"
  int64_t failed_row = -1;  // unknown at which the first attempt failed (-1: none)
  int attempts = 0;
  double shift = 0;            // diagonal shift of the accepted factorisation
  double relative_shift = 0;   // that shift over the matrix's largest diagonal entry
  double factor_nonzeros = 0;  // nnz(L) of the accepted factorisation (fill-in of the ordering)
  double factor_flops = 0;     // floating-point operations of the factorisation (CHOLMOD's estimate)
  int ordering = -1;           // CHOLMOD ordering used (CHOLMOD_GIVEN = 1: a carried order, CHOLMOD_METIS = 3, ...)
  int sweep_tasks = 0;         // independent subtrees the solve's sweeps run in parallel (flow/factor_solve.hpp; 0: CHOLMOD's serial solve)
  double sweep_top_share = 1;  // the share of the factor in the tree's top (after the tasks)
  int sweep_wide_blocks = 0;   // blocks of the top swept by all threads
  bool over_fill = false;      // the given order's symbolic nnz(L) exceeded the limit: not factorised (ok false)
};

inline constexpr int CHOLMOD_GIVEN_ORDER = 1;  // SolverReport::ordering of a given order (CHOLMOD_GIVEN)

// Sets the BLAS (found at run time: OpenBLAS or the reference one) to one thread; called before a factorisation.
void single_threaded_blas();

class PressureSolver {
 public:
  PressureSolver();
  ~PressureSolver();
  PressureSolver(PressureSolver&&) noexcept;
  PressureSolver& operator=(PressureSolver&&) noexcept;
  // The lower triangle (row >= col, duplicates summed) of the symmetric matrix on n unknowns. `order`: an
  // elimination order to use (CHOLMOD_GIVEN; flow/order_carry.hpp) instead of METIS's, for the first attempt;
  // `max_nonzeros` > 0: if that order's symbolic analysis gives a factor with more nonzeros, nothing is
  // factorised (over_fill; the caller orders again) and the numeric factorisation is not paid for.
  SolverReport factorize(std::size_t n, std::span<const int32_t> row, std::span<const int32_t> col,
                         std::span<const double> value, std::span<const int32_t> order = {},
                         double max_nonzeros = 0);
  // The factor's elimination order (its final permutation, after CHOLMOD's postordering); empty without one.
  std::vector<int32_t> order() const;
  // x = K^-1 b; zeros when no factorisation succeeded.
  void solve(std::span<const double> b, std::span<double> x) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace densus
