// The pressure matrix's elimination order carried from one network to the next (flow/order_carry.hpp): on the
// same graph it is METIS's order exactly; on a graph with nodes removed and added (a rebuild's flips) it is a
// permutation whose fill stays near METIS's and whose factor solves the same system; the elimination tree
// matches the factor's structure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "flow/order_carry.hpp"
#include "flow/pressure_solver.hpp"

using namespace densus;

namespace {
// Lower-triangle entries of a symmetric matrix, as PressureSolver::factorize takes them.
struct Entries {
  std::vector<int32_t> row, col;
  std::vector<double> val;
};

// A graph Laplacian plus a diagonal (positive definite), as lower-triangle entries, with a key per node.
struct Graph {
  std::vector<PoreKey> key;
  std::set<std::pair<int32_t, int32_t>> edges;  // (a, b), a > b
  std::size_t size() const { return key.size(); }
  Entries entries() const {
    Entries e;
    auto& [row, col, val] = e;
    std::vector<double> diag(size(), 0.1);
    for (const auto& [a, b] : edges) {
      row.push_back(a), col.push_back(b), val.push_back(-1);
      diag[std::size_t(a)] += 1, diag[std::size_t(b)] += 1;
    }
    for (std::size_t u = 0; u < size(); ++u) row.push_back(int32_t(u)), col.push_back(int32_t(u)), val.push_back(diag[u]);
    return e;
  }
};

// An m^3 grid with its 6-neighbour edges and a few diagonals, node keys = (x, y, z, 0).
Graph grid(int m) {
  Graph g;
  auto id = [m](int x, int y, int z) { return int32_t((x * m + y) * m + z); };
  for (int x = 0; x < m; ++x)
    for (int y = 0; y < m; ++y)
      for (int z = 0; z < m; ++z) g.key.push_back({x, y, z, 0});
  for (int x = 0; x < m; ++x)
    for (int y = 0; y < m; ++y)
      for (int z = 0; z < m; ++z) {
        const int32_t a = id(x, y, z);
        if (x + 1 < m) g.edges.insert({id(x + 1, y, z), a});
        if (y + 1 < m) g.edges.insert({id(x, y + 1, z), a});
        if (z + 1 < m) g.edges.insert({id(x, y, z + 1), a});
        if (x + 1 < m && y + 1 < m) g.edges.insert({id(x + 1, y + 1, z), a});
      }
  return g;
}

PoreOrder order_of(const Graph& g, const PressureSolver& s) {
  const auto [row, col, val] = g.entries();
  PoreOrder o;
  o.key = g.key;
  o.order = s.order();
  o.parent = elimination_tree(o.order, row, col);
  return o;
}

std::vector<double> solve(const PressureSolver& s, std::size_t n) {
  std::vector<double> b(n), x(n);
  for (std::size_t k = 0; k < n; ++k) b[k] = std::sin(0.37 * double(k)) + 0.5;
  s.solve(b, x);
  return x;
}
}  // namespace

TEST(OrderCarry, SameGraphKeepsMetisOrderAndFill) {
  const Graph g = grid(12);
  const auto [row, col, val] = g.entries();
  PressureSolver metis;
  const SolverReport r = metis.factorize(g.size(), row, col, val);
  ASSERT_TRUE(r.ok);
  const PoreOrder o = order_of(g, metis);
  const std::vector<int32_t> carried = carried_order(o, g.key, row, col);
  EXPECT_EQ(carried, o.order);
  PressureSolver given;
  const SolverReport rg = given.factorize(g.size(), row, col, val, carried);
  ASSERT_TRUE(rg.ok);
  EXPECT_EQ(rg.ordering, CHOLMOD_GIVEN_ORDER);
  EXPECT_EQ(rg.factor_nonzeros, r.factor_nonzeros);
}

// 5 % of the nodes go, as many new ones come, each joined to a few nearby nodes (a flip's new cells): the
// carried order is a permutation, its fill within 1.25 times METIS's on the new graph (1.06 here; 1.15-1.45 on a
// rebuild of the N = 1000 coupled scene, whose flips are everywhere), its solution METIS's to
// round-off.
TEST(OrderCarry, ChangedGraphGetsAGoodOrder) {
  const int m = 14;
  const Graph g = grid(m);
  const auto [row, col, val] = g.entries();
  PressureSolver first;
  ASSERT_TRUE(first.factorize(g.size(), row, col, val).ok);
  const PoreOrder o = order_of(g, first);
  // the next graph: drop every 20th node, add one new node per dropped one, joined to the dropped node's
  // neighbours that remain (renumbered) and to the previous new node when adjacent
  std::vector<int32_t> next_id(g.size(), -1);
  Graph h;
  for (std::size_t u = 0; u < g.size(); ++u)
    if (u % 20 != 7) next_id[u] = int32_t(h.key.size()), h.key.push_back(g.key[u]);
  for (const auto& [a, b] : g.edges)
    if (next_id[std::size_t(a)] >= 0 && next_id[std::size_t(b)] >= 0)
      h.edges.insert({next_id[std::size_t(a)], next_id[std::size_t(b)]});
  for (std::size_t u = 7; u < g.size(); u += 20) {
    const int32_t v = int32_t(h.key.size());
    h.key.push_back({-5, int32_t(u), 0, 0});  // a key no old node has
    for (const auto& [a, b] : g.edges) {
      const int32_t other = a == int32_t(u) ? b : b == int32_t(u) ? a : -1;
      if (other >= 0 && next_id[std::size_t(other)] >= 0) h.edges.insert({v, next_id[std::size_t(other)]});
    }
  }
  const Entries he = h.entries();
  PressureSolver metis, carried;
  const SolverReport rm = metis.factorize(h.size(), he.row, he.col, he.val);
  const std::vector<int32_t> order = carried_order(o, h.key, he.row, he.col);
  std::vector<int32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int32_t> all(h.size());
  std::iota(all.begin(), all.end(), 0);
  ASSERT_EQ(sorted, all);
  const SolverReport rc = carried.factorize(h.size(), he.row, he.col, he.val, order);
  ASSERT_TRUE(rm.ok && rc.ok);
  EXPECT_EQ(rc.ordering, CHOLMOD_GIVEN_ORDER);
  EXPECT_LT(rc.factor_nonzeros, 1.25 * rm.factor_nonzeros) << rc.factor_nonzeros << " against " << rm.factor_nonzeros;
  const std::vector<double> xm = solve(metis, h.size()), xc = solve(carried, h.size());
  double err = 0, norm = 0;
  for (std::size_t k = 0; k < xm.size(); ++k) err = std::max(err, std::abs(xm[k] - xc[k])), norm = std::max(norm, std::abs(xm[k]));
  EXPECT_LT(err, 1e-10 * norm);
}

// Liu's tree against the definition: the parent of column j of L is its first nonzero below the diagonal, from a
// dense symbolic elimination of a small graph in a shuffled order.
TEST(OrderCarry, EliminationTreeIsTheFactorsTree) {
  const Graph g = grid(5);
  const auto [row, col, val] = g.entries();
  const std::size_t n = g.size();
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(3));
  std::vector<int32_t> pos(n);
  for (std::size_t k = 0; k < n; ++k) pos[std::size_t(order[k])] = int32_t(k);
  std::vector<std::set<int32_t>> below(n);  // structure of L by columns, in positions
  for (std::size_t e = 0; e < row.size(); ++e)
    if (row[e] != col[e]) {
      const int32_t a = pos[std::size_t(row[e])], b = pos[std::size_t(col[e])];
      below[std::size_t(std::min(a, b))].insert(std::max(a, b));
    }
  std::vector<int32_t> parent(n, -1);
  for (std::size_t j = 0; j < n; ++j) {
    if (below[j].empty()) continue;
    parent[j] = *below[j].begin();
    for (int32_t r : below[j])
      if (r != parent[j]) below[std::size_t(parent[j])].insert(r);
  }
  EXPECT_EQ(elimination_tree(order, row, col), parent);
}

// A given order whose symbolic fill exceeds the caller's limit is refused before its numeric factorisation
// (the build then orders with METIS): the natural order of a grid fills far more than METIS's.
TEST(OrderCarry, OverFilledGivenOrderIsRefusedBeforeFactorising) {
  const Graph g = grid(12);
  const auto [row, col, val] = g.entries();
  PressureSolver metis;
  const SolverReport rm = metis.factorize(g.size(), row, col, val);
  ASSERT_TRUE(rm.ok);
  std::vector<int32_t> natural(g.size());
  std::iota(natural.begin(), natural.end(), 0);
  PressureSolver unlimited;
  const SolverReport ru = unlimited.factorize(g.size(), row, col, val, natural);
  ASSERT_TRUE(ru.ok);
  EXPECT_GT(ru.factor_nonzeros, 1.5 * rm.factor_nonzeros);
  PressureSolver limited;
  const SolverReport rl = limited.factorize(g.size(), row, col, val, natural, 1.5 * rm.factor_nonzeros);
  EXPECT_FALSE(rl.ok);
  EXPECT_TRUE(rl.over_fill);
  EXPECT_EQ(rl.factor_nonzeros, ru.factor_nonzeros);  // the symbolic count is the factor's
  EXPECT_EQ(rl.attempts, 1);                          // no fallback was tried
  PressureSolver roomy;
  const SolverReport rr = roomy.factorize(g.size(), row, col, val, natural, 1.01 * ru.factor_nonzeros);
  EXPECT_TRUE(rr.ok);
  EXPECT_FALSE(rr.over_fill);
  const std::vector<double> xm = solve(metis, g.size()), xr = solve(roomy, g.size());
  for (std::size_t k = 0; k < xm.size(); ++k) EXPECT_NEAR(xr[k], xm[k], 1e-9 * (1 + std::abs(xm[k])));
}
