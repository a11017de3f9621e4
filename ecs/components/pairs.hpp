// Pair entities and their components (the table of ecs/components/pair_fields.hpp), and the particle-to-pair
// CSR index.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/components/pair_fields.hpp"
#include "ecs/components/vec3.hpp"

namespace densus {

// Pair entities with their components, one vector per field of ecs/pair_fields.hpp (i, j besides).
struct PairFieldInfo {
  const char* name;
  int width;  // values per pair
  bool keep, exported, restart, lub_only;
  const char* doc;
};

struct Pairs {
  std::vector<uint32_t> i, j;
#define DENSUS_X(name, T, width, keep, exported, restart, lub_only, doc) std::vector<T> name;
  DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
  bool lubricated = false;  // the lub_only fields are sized
  std::size_t size() const { return i.size(); }
  void resize(std::size_t n);
  // f(info, vector) for every field of the table, in its order.
  template <class F>
  void for_each_field(F&& f) {
#define DENSUS_X(name, T, width, keep, exported, restart, lub_only, doc) \
  f(PairFieldInfo{#name, width, keep, exported, restart, lub_only, doc}, name);
    DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
  }
  // f(info, a.field, b.field) for every field: two tables side by side (the rebuild merge).
  template <class F>
  static void zip_fields(Pairs& a, const Pairs& b, F&& f) {
#define DENSUS_X(name, T, width, keep, exported, restart, lub_only, doc) \
  f(PairFieldInfo{#name, width, keep, exported, restart, lub_only, doc}, a.name, b.name);
    DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
  }
  template <class F>
  void for_each_field(F&& f) const {
    const_cast<Pairs*>(this)->for_each_field([&](const PairFieldInfo& info, const auto& v) { f(info, v); });
  }
};

// The table as data (names and flags), for the schedule and `densus check`.
const std::vector<PairFieldInfo>& pair_fields();

// Replace the pair set by the new sorted candidate list (i < j), carrying the state of every pair
// that persists (springs, normals, lubrication state) so a rebuild never makes a force jump.
void rebuild_pairs(Pairs& pairs, std::vector<uint32_t>&& ni, std::vector<uint32_t>&& nj);

// Sorted union of two sorted pair lists (i, j) in place in (ai, aj); flag[p] = 1 where the pair is in b.
void merge_pair_lists(std::vector<uint32_t>& ai, std::vector<uint32_t>& aj, std::span<const uint32_t> bi,
                      std::span<const uint32_t> bj, std::vector<uint8_t>& flag);

// CSR index from particle to its pairs: pairs of particle k are entries[offsets[k] .. offsets[k+1]),
// each a pair index; the sign (+1 when k is the pair's i) follows from comparing ids.
struct PairIndex {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> entries;
  void build(std::span<const uint32_t> pi, std::span<const uint32_t> pj, std::size_t n_particles);
};

}  // namespace densus
