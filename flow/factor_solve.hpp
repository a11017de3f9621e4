// The two triangular sweeps of a Cholesky factor, P K P^T = L L^T, on the run's threads: x = K^-1 b for one
// right-hand side. CHOLMOD's own solve is serial; at N = 8000 it streams 74 MB of factor per step from
// memory and is a third of the coupled step, while the memory bandwidth of this machine doubles with the
// second core (docs/pore_flow.md section 3.3). Parallelism of the elimination tree (the subtree-to-thread
// mapping of sparse triangular solves: Gupta & Kumar 1995, "Parallel algorithms for forward and back
// substitution in direct solution of sparse linear systems", Supercomputing '95): disjoint subtrees are
// independent in both sweeps except where they update their common ancestors (the "top" of the tree), so
//  - forward (L y = P b): each task sweeps its subtrees, keeping the updates of top rows in a buffer of its
//    own; the buffers are subtracted in task order, then the top is swept alone;
//  - backward (L^T z = y): the top alone, then each task (it reads top values, writes its own columns).
// The tasks are a function of the factor's structure only, so the bits are the same on any thread count.
// The factor is read in place (CHOLMOD's arrays) as column blocks: a supernode (a dense trapezoid of columns
// with one row pattern) or, in a simplicial factor, one column.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace densus {

// A column block of L: columns [col, col + ncol), rows row[0..nrow) (the first ncol of them are its own
// columns, ascending), values column-major nrow x ncol.
struct FactorBlock {
  int32_t col = 0, ncol = 0, nrow = 0;
  const int32_t* row = nullptr;
  const double* val = nullptr;
};

class FactorSolve {
 public:
  // The schedule over the blocks (in column order) of an n x n factor with fill-reducing permutation perm
  // (perm[k]: the unknown at position k; empty: identity). False when the blocks do not have the expected
  // shape (the caller then keeps CHOLMOD's solve).
  bool setup(std::size_t n, std::vector<FactorBlock> blocks, std::span<const int32_t> perm);
  void solve(std::span<const double> b, std::span<double> x);
  std::size_t tasks() const { return task_begin_.empty() ? 0 : task_begin_.size() - 1; }
  // The share of the factor's entries in the top of the tree (swept on one thread).
  double top_share() const { return top_share_; }
  // The top's blocks wide enough to be swept by all threads (panels, pieces of rows and columns).
  std::size_t wide_blocks() const { return wide_blocks_; }

  // The largest share of the factor's entries one task may hold (smaller: more, smaller tasks and a larger
  // top). A variable so that a test can split a small factor into many tasks.
  static inline double max_task_share = 1.0 / 8;

 private:
  std::size_t n_ = 0;
  std::vector<FactorBlock> blocks_;
  std::vector<int32_t> perm_;
  std::vector<int32_t> task_blocks_;                // the blocks of task t, ascending: task_blocks_[task_begin_[t] ..)
  std::vector<std::size_t> task_begin_;
  std::vector<int32_t> top_blocks_;                 // ascending
  std::vector<int32_t> top_index_;                  // per column: its index among the top's columns, or -1
  std::vector<int32_t> top_cols_;                   // the top's columns, by that index
  std::vector<double> y_, buf_;                     // the permuted vector; per task, its updates of the top
  std::vector<std::vector<double>> scratch_;        // per task: a block's off-diagonal products
  std::size_t max_off_ = 0;
  double top_share_ = 0;
  std::size_t wide_blocks_ = 0;
};

}  // namespace densus
