#include "flow/factor_solve.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <numeric>

#include "kernels/grain.hpp"

namespace densus {
namespace {
using Block = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using Vec = Eigen::Map<Eigen::VectorXd>;

// Forward sweep of one block: its columns of y solved on the diagonal block, then its off-diagonal rows
// updated, y[r] -= (L_off y_cols)[r], through `update` (into y, or into a task's buffer for top rows).
template <class Update>
void forward_block(const FactorBlock& B, double* y, double* off, const Update& update) {
  if (B.ncol == 1) {
    const double x = y[B.col] / B.val[0];
    y[B.col] = x;
    for (int32_t i = 1; i < B.nrow; ++i) update(B.row[i], B.val[i] * x);
    return;
  }
  const int32_t m = B.nrow - B.ncol;
  Vec xs(y + B.col, B.ncol);
  Block(B.val, B.ncol, B.ncol, Eigen::OuterStride<>(B.nrow)).triangularView<Eigen::Lower>().solveInPlace(xs);
  if (m == 0) return;
  Vec u(off, m);
  u.noalias() = Block(B.val + B.ncol, m, B.ncol, Eigen::OuterStride<>(B.nrow)) * xs;
  for (int32_t i = 0; i < m; ++i) update(B.row[B.ncol + i], off[i]);
}

// Backward sweep of one block: its columns less L_off^T over the rows below (already final), then the
// transposed diagonal block.
void backward_block(const FactorBlock& B, double* y, double* off) {
  if (B.ncol == 1) {
    double s = y[B.col];
    for (int32_t i = 1; i < B.nrow; ++i) s -= B.val[i] * y[B.row[i]];
    y[B.col] = s / B.val[0];
    return;
  }
  const int32_t m = B.nrow - B.ncol;
  Vec xs(y + B.col, B.ncol);
  if (m > 0) {
    for (int32_t i = 0; i < m; ++i) off[i] = y[B.row[B.ncol + i]];
    xs.noalias() -= Block(B.val + B.ncol, m, B.ncol, Eigen::OuterStride<>(B.nrow)).transpose() * Vec(off, m);
  }
  Block(B.val, B.ncol, B.ncol, Eigen::OuterStride<>(B.nrow))
      .transpose()
      .triangularView<Eigen::Upper>()
      .solveInPlace(xs);
}
// A top block this large is swept by all threads: its columns in panels of kPanel, each panel's triangle on one
// thread, the products with the rest of the block cut into fixed pieces of rows (forward) or columns
// (backward), so that every entry of the result is the same sum whichever thread computes it.
constexpr int32_t kPanel = 128;
constexpr int32_t kRowPiece = 512;
constexpr int32_t kColPiece = 16;
constexpr double kWideEntries = 65536;
bool wide(const FactorBlock& B) { return B.ncol >= 2 * kPanel && double(B.nrow) * B.ncol >= kWideEntries; }

void forward_wide(const FactorBlock& B, double* y) {
  const Eigen::OuterStride<> ld(B.nrow);
  for (int32_t c = 0; c < B.ncol; c += kPanel) {
    const int32_t w = std::min(kPanel, B.ncol - c);
    Vec xs(y + B.col + c, w);
    Block(B.val + std::size_t(c) * B.nrow + c, w, w, ld).triangularView<Eigen::Lower>().solveInPlace(xs);
    const int32_t below = B.nrow - (c + w);  // the block's rows after the panel: its own columns, then the rest
    const std::size_t pieces = std::size_t((below + kRowPiece - 1) / kRowPiece);
    parallel_for_each(pieces, 1, [&](std::size_t q) {
      const int32_t r0 = c + w + int32_t(q) * kRowPiece, m = std::min(kRowPiece, B.nrow - r0);
      double u[kRowPiece];
      Vec um(u, m);
      um.noalias() = Block(B.val + std::size_t(c) * B.nrow + r0, m, w, ld) * xs;
      for (int32_t i = 0; i < m; ++i) y[B.row[r0 + i]] -= u[i];
    });
  }
}

void backward_wide(const FactorBlock& B, double* y, double* off) {
  const Eigen::OuterStride<> ld(B.nrow);
  const int32_t m = B.nrow - B.ncol;
  double* const xs = y + B.col;
  if (m > 0) {  // the off-diagonal rows, for every column
    for (int32_t i = 0; i < m; ++i) off[i] = y[B.row[B.ncol + i]];
    const std::size_t pieces = std::size_t((B.ncol + kColPiece - 1) / kColPiece);
    parallel_for_each(pieces, 1, [&](std::size_t q) {
      const int32_t c0 = int32_t(q) * kColPiece, w = std::min(kColPiece, B.ncol - c0);
      Vec(xs + c0, w).noalias() -=
          Block(B.val + std::size_t(c0) * B.nrow + B.ncol, m, w, ld).transpose() * Vec(off, m);
    });
  }
  for (int32_t c = (B.ncol - 1) / kPanel * kPanel; c >= 0; c -= kPanel) {  // the triangle, panels from the last
    const int32_t w = std::min(kPanel, B.ncol - c), rest = B.ncol - (c + w);
    if (rest > 0) {
      const std::size_t pieces = std::size_t((w + kColPiece - 1) / kColPiece);
      parallel_for_each(pieces, 1, [&](std::size_t q) {
        const int32_t c0 = c + int32_t(q) * kColPiece, v = std::min(kColPiece, c + w - c0);
        Vec(xs + c0, v).noalias() -=
            Block(B.val + std::size_t(c0) * B.nrow + c + w, rest, v, ld).transpose() * Vec(xs + c + w, rest);
      });
    }
    Block(B.val + std::size_t(c) * B.nrow + c, w, w, ld)
        .transpose()
        .triangularView<Eigen::Upper>()
        .solveInPlace(Vec(xs + c, w));
  }
}
}  // namespace

bool FactorSolve::setup(std::size_t n, std::vector<FactorBlock> blocks, std::span<const int32_t> perm) {
  n_ = n;
  blocks_ = std::move(blocks);
  perm_.assign(perm.begin(), perm.end());
  task_blocks_.clear();
  task_begin_.clear();
  top_blocks_.clear();
  const std::size_t nb = blocks_.size();
  // The shape the sweeps rely on: blocks cover the columns in order, each lists its own columns first and
  // its rows ascending below them.
  std::vector<int32_t> block_of(n, -1);
  int64_t next = 0;
  max_off_ = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const FactorBlock& B = blocks_[b];
    if (B.col != next || B.ncol < 1 || B.nrow < B.ncol) return false;
    for (int32_t k = 0; k < B.ncol; ++k)
      if (B.row[k] != B.col + k) return false;
    for (int32_t i = 1; i < B.nrow; ++i)
      if (B.row[i] <= B.row[i - 1] || B.row[i] >= int64_t(n)) return false;
    for (int32_t k = 0; k < B.ncol; ++k) block_of[std::size_t(B.col + k)] = int32_t(b);
    next += B.ncol;
    max_off_ = std::max(max_off_, std::size_t(B.nrow - B.ncol));
  }
  if (next != int64_t(n) || (!perm_.empty() && perm_.size() != n)) return false;

  // The elimination tree of the blocks: a block's parent holds its first off-diagonal row.
  std::vector<int32_t> parent(nb, -1);
  std::vector<double> work(nb), subtree(nb);
  std::vector<std::vector<int32_t>> children(nb);
  std::vector<int32_t> roots;
  double total = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const FactorBlock& B = blocks_[b];
    work[b] = double(B.nrow) * B.ncol;
    total += work[b];
    if (B.nrow > B.ncol) {
      parent[b] = block_of[std::size_t(B.row[B.ncol])];
      children[std::size_t(parent[b])].push_back(int32_t(b));
    } else {
      roots.push_back(int32_t(b));
    }
  }
  subtree = work;
  for (std::size_t b = 0; b < nb; ++b)  // children come before their parent
    if (parent[b] >= 0) subtree[std::size_t(parent[b])] += subtree[b];

  // Split the largest subtree (its root joins the top) until none holds more than max_task_share of the
  // entries; ties go to the lower block, so the split is a function of the structure alone.
  std::vector<int32_t> cand = roots;
  std::vector<uint8_t> is_top(nb, 0);
  const double limit = max_task_share * total;
  for (;;) {
    auto big = std::max_element(cand.begin(), cand.end(), [&](int32_t a, int32_t c) {
      return subtree[std::size_t(a)] < subtree[std::size_t(c)] ||
             (subtree[std::size_t(a)] == subtree[std::size_t(c)] && a > c);
    });
    if (big == cand.end() || subtree[std::size_t(*big)] <= limit || children[std::size_t(*big)].empty()) break;
    const int32_t r = *big;
    cand.erase(big);
    is_top[std::size_t(r)] = 1;
    cand.insert(cand.end(), children[std::size_t(r)].begin(), children[std::size_t(r)].end());
  }
  // Pack the subtrees, in column order, into tasks of about max_task_share each.
  std::sort(cand.begin(), cand.end());
  std::vector<int32_t> task_of(nb, -1);
  int32_t tasks = 0;
  double load = 0;
  for (int32_t r : cand) {
    if (tasks == 0 || load + subtree[std::size_t(r)] > limit) {
      ++tasks;
      load = 0;
    }
    load += subtree[std::size_t(r)];
    task_of[std::size_t(r)] = tasks - 1;
  }
  // Every block below a subtree's root belongs to its task (descendants have lower indices: sweep down).
  for (std::size_t b = nb; b-- > 0;)
    if (!is_top[b] && task_of[b] < 0 && parent[b] >= 0) task_of[b] = task_of[std::size_t(parent[b])];
  std::vector<std::vector<int32_t>> members(static_cast<std::size_t>(tasks));
  double top_work = 0;
  top_index_.assign(n, -1);
  top_cols_.clear();
  for (std::size_t b = 0; b < nb; ++b) {
    if (is_top[b]) {
      top_blocks_.push_back(int32_t(b));
      top_work += work[b];
      for (int32_t k = 0; k < blocks_[b].ncol; ++k) {
        top_index_[std::size_t(blocks_[b].col + k)] = int32_t(top_cols_.size());
        top_cols_.push_back(blocks_[b].col + k);
      }
    } else {
      members[std::size_t(task_of[b])].push_back(int32_t(b));
    }
  }
  task_begin_.push_back(0);
  for (const auto& m : members) {
    task_blocks_.insert(task_blocks_.end(), m.begin(), m.end());
    task_begin_.push_back(task_blocks_.size());
  }
  top_share_ = total > 0 ? top_work / total : 0;
  wide_blocks_ = std::size_t(std::count_if(top_blocks_.begin(), top_blocks_.end(),
                                           [&](int32_t b) { return wide(blocks_[std::size_t(b)]); }));
  y_.assign(n, 0.0);
  buf_.assign(std::size_t(tasks) * top_cols_.size(), 0.0);
  scratch_.assign(std::size_t(std::max(tasks, 1)), std::vector<double>(max_off_));
  return true;
}

void FactorSolve::solve(std::span<const double> b, std::span<double> x) {
  double* y = y_.data();
  for (std::size_t k = 0; k < n_; ++k) y[k] = b[perm_.empty() ? k : std::size_t(perm_[k])];
  const std::size_t T = tasks(), ntop = top_cols_.size();
  // Forward: the tasks, each into its own columns and its buffer of top rows.
  parallel_for_each(T, 1, [&](std::size_t t) {
    double* buf = buf_.data() + t * ntop;
    std::fill(buf, buf + ntop, 0.0);
    double* off = scratch_[t].data();
    for (std::size_t k = task_begin_[t]; k < task_begin_[t + 1]; ++k)
      forward_block(blocks_[std::size_t(task_blocks_[k])], y, off, [&](int32_t r, double u) {
        const int32_t q = top_index_[std::size_t(r)];
        if (q < 0)
          y[r] -= u;
        else
          buf[q] += u;
      });
  });
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t q = 0; q < ntop; ++q) y[top_cols_[q]] -= buf_[t * ntop + q];
  double* off = scratch_[0].data();
  for (int32_t b : top_blocks_) {
    const FactorBlock& B = blocks_[std::size_t(b)];
    if (wide(B))
      forward_wide(B, y);
    else
      forward_block(B, y, off, [&](int32_t r, double u) { y[r] -= u; });
  }
  // Backward: the top, then the tasks (each reads the top and writes its own columns).
  for (std::size_t k = top_blocks_.size(); k-- > 0;) {
    const FactorBlock& B = blocks_[std::size_t(top_blocks_[k])];
    if (wide(B))
      backward_wide(B, y, off);
    else
      backward_block(B, y, off);
  }
  parallel_for_each(T, 1, [&](std::size_t t) {
    double* o = scratch_[t].data();
    for (std::size_t k = task_begin_[t + 1]; k-- > task_begin_[t];)
      backward_block(blocks_[std::size_t(task_blocks_[k])], y, o);
  });
  for (std::size_t k = 0; k < n_; ++k) x[perm_.empty() ? k : std::size_t(perm_[k])] = y[k];
}

}  // namespace densus
