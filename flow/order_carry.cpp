#include "flow/order_carry.hpp"

#include <algorithm>
#include <numeric>

namespace densus {
namespace {
// Neighbours of each unknown in CSR form, from the lower-triangle entries (the diagonal left out).
struct Adjacency {
  std::vector<int32_t> start, next;
  Adjacency(std::size_t n, std::span<const int32_t> row, std::span<const int32_t> col) : start(n + 1, 0) {
    for (std::size_t e = 0; e < row.size(); ++e)
      if (row[e] != col[e]) ++start[std::size_t(row[e]) + 1], ++start[std::size_t(col[e]) + 1];
    for (std::size_t u = 0; u < n; ++u) start[u + 1] += start[u];
    next.resize(std::size_t(start[n]));
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t e = 0; e < row.size(); ++e)
      if (row[e] != col[e]) {
        next[std::size_t(fill[std::size_t(row[e])]++)] = col[e];
        next[std::size_t(fill[std::size_t(col[e])]++)] = row[e];
      }
  }
  std::span<const int32_t> of(std::size_t u) const {
    return {next.data() + start[u], std::size_t(start[u + 1] - start[u])};
  }
};
}  // namespace

std::vector<int32_t> elimination_tree(std::span<const int32_t> order, std::span<const int32_t> row,
                                      std::span<const int32_t> col) {
  // Liu's algorithm with path compression (Liu 1990, SIAM J. Matrix Anal. Appl. 11, "The role of elimination
  // trees in sparse factorization"), on positions in the order.
  const std::size_t n = order.size();
  const Adjacency adj(n, row, col);
  std::vector<int32_t> pos(n), parent(n, -1), ancestor(n, -1);
  for (std::size_t k = 0; k < n; ++k) pos[std::size_t(order[k])] = int32_t(k);
  for (std::size_t k = 0; k < n; ++k)
    for (int32_t u : adj.of(std::size_t(order[k]))) {
      int32_t r = pos[std::size_t(u)];
      if (r >= int32_t(k)) continue;
      while (ancestor[std::size_t(r)] != -1 && ancestor[std::size_t(r)] != int32_t(k)) {
        const int32_t t = ancestor[std::size_t(r)];
        ancestor[std::size_t(r)] = int32_t(k);
        r = t;
      }
      if (ancestor[std::size_t(r)] == -1) {
        ancestor[std::size_t(r)] = int32_t(k);
        parent[std::size_t(r)] = int32_t(k);
      }
    }
  return parent;
}

std::vector<int32_t> carried_order(const PoreOrder& prev, std::span<const PoreKey> key, std::span<const int32_t> row,
                                   std::span<const int32_t> col) {
  const std::size_t n = key.size();
  // The previous pores by key, each with its place in the previous order (the earliest place for a key that
  // two pores share, which periodic images can make).
  std::vector<std::pair<PoreKey, int32_t>> placed(prev.order.size());
  for (std::size_t k = 0; k < prev.order.size(); ++k) placed[k] = {prev.key[std::size_t(prev.order[k])], int32_t(k)};
  std::sort(placed.begin(), placed.end());
  // Each unknown's node of the previous elimination tree: a kept pore's own; a new pore's the lowest common
  // ancestor of its neighbours' nodes, layer by layer out from the kept pores, so that it is eliminated with
  // the separator that separates its neighbours (the tree's postorder puts an ancestor after its
  // descendants). A new pore next to none goes last.
  constexpr int32_t none = -1;
  std::vector<int32_t> node(n, none);
  for (std::size_t u = 0; u < n; ++u) {
    const auto it = std::lower_bound(placed.begin(), placed.end(), std::pair<PoreKey, int32_t>{key[u], INT32_MIN});
    if (it != placed.end() && it->first == key[u]) node[u] = it->second;
  }
  const std::span<const int32_t> parent = prev.parent;
  const int32_t roots = int32_t(prev.order.size());  // above every root: the forest's common "ancestor"
  auto lca = [&](int32_t a, int32_t b) {
    while (a != b) {
      if (a == roots || b == roots) return roots;
      if (a < b) {
        a = parent[std::size_t(a)] < 0 ? roots : parent[std::size_t(a)];
      } else {
        b = parent[std::size_t(b)] < 0 ? roots : parent[std::size_t(b)];
      }
    }
    return a;
  };
  std::vector<bool> kept(n);
  for (std::size_t u = 0; u < n; ++u) kept[u] = node[u] != none;
  const Adjacency adj(n, row, col);
  std::vector<int32_t> layer;
  for (std::size_t u = 0; u < n; ++u)
    if (node[u] == none) layer.push_back(int32_t(u));
  while (!layer.empty()) {
    std::vector<std::pair<int32_t, int32_t>> found;  // anchored this layer (from the nodes before it)
    std::vector<int32_t> rest;
    for (int32_t u : layer) {
      int32_t a = none;
      for (int32_t v : adj.of(std::size_t(u)))
        if (const int32_t b = node[std::size_t(v)]; b != none) a = a == none ? b : lca(a, b);
      if (a != none)
        found.emplace_back(u, a);
      else
        rest.push_back(u);
    }
    if (found.empty()) {
      for (int32_t u : rest) node[std::size_t(u)] = roots;
      break;
    }
    for (const auto& [u, a] : found) node[std::size_t(u)] = a;
    layer.swap(rest);
  }
  // A new pore just before its node (after every descendant), a kept one at its node.
  std::vector<double> place(n);
  for (std::size_t u = 0; u < n; ++u) place[u] = double(node[u]) - (kept[u] ? 0.0 : 0.5);
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int32_t a, int32_t b) { return place[std::size_t(a)] < place[std::size_t(b)]; });
  return order;
}

}  // namespace densus
