// Particles kept in space-filling-curve order (neighbours.reorder): at a neighbour rebuild, every
// per-particle component is permuted along a Morton curve (kernels/reorder.hpp) and the old pair table
// is remapped onto the new indices, so that the pair loops read their two particles from nearby memory
// (at N = 64000 the particle arrays no longer fit in L2). The order is a function of the positions
// alone (stable sort on cell keys), taken at the rebuilds every thread count and every restart makes at
// the same steps: thread counts and restarts stay bit-identical. Outputs do not change meaning: /pairs
// rows carry ids, and the /particles frames are written in id order (ecs/io/snapshot.cpp).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/access.hpp"
#include "ecs/world.hpp"

namespace densus {

// Reorder the world's particles by `order` (order[new] = old): particle components, plate contacts,
// per-particle lubrication and fluid state, and the pair table (indices remapped, i < j restored by
// swapping a pair's ends with its vector fields turned to the other end, sorted again by (i, j)).
// The CSR index and ref_pos are the caller's to rebuild (the neighbour rebuild does). The pore network's own
// particle indices are renumbered by ecs/pore_flow_build.hpp renumber_pore_flow.
using ReorderView =
    View<Reads<>, Writes<key::particle_table, key::wall_table, key::particles::lub_rate, key::particles::f_fluid,
                         key::neighbour_reference, key::fluid::network, key::fluid::next_network, key::pair_table>>;
void reorder_world(ReorderView v, std::span<const uint32_t> order);

// The Morton order of the positions on cells of `cell`; empty when it is already the order.
std::vector<uint32_t> space_order(const Box& box, std::span<const Vec3> pos, double cell);

// Positions of the particles in id order: perm[k] = index of the particle with the k-th smallest id;
// empty when the particles are already in id order (the usual case without reordering).
std::vector<uint32_t> id_order(std::span<const int64_t> id);

}  // namespace densus
