// Typed access to the world's components. A component is a key type (namespace densus::key): its name
// ("particles.pos", "fluid.network", ...) and where it lives in World. The particle and pair keys are made from
// the fields' own tables (ecs/components/particle_fields.hpp, pair_fields.hpp); the others are listed below, and
// key::all lists every key: the component names the schedule accepts are these (component_names()).
//
// A system sees the world only through a View<Reads<...>, Writes<...>> (ecs/schedule.hpp make_system): its
// declaration is that type, the schedule reads the component names off it, and `v.get<K>()` does not compile
// for a K the view does not list (const for a read, mutable for a write). A helper a system calls takes its own
// View type; a view converts to one that lists no more than it does, checked at compile time, so what a helper
// touches is part of what the calling system declares. In the spirit of HOOMD-blue's ArrayHandle access modes
// and exaNBody's operator slots, with the check moved to the compiler.
#pragma once
#include <memory>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// T, const when the world it is reached through is.
template <class Wd, class T>
using like = std::conditional_t<std::is_const_v<Wd>, const T, T>;

// Components that are several World members: views of references to them.
template <class Wd>
struct ClockRef {  // "clock": the phase, the steps, the time, the strain, dt and the plates' x speed
  like<Wd, Phase>& phase;
  like<Wd, int64_t>& step;
  like<Wd, int64_t>& prepare_steps;
  like<Wd, double>& time;
  like<Wd, double>& strain;
  like<Wd, double>& dt;
  like<Wd, double>& plate_speed;
};
template <class Wd>
struct NeighbourRef {  // "neighbours.reference": the state at the last pair-list build
  like<Wd, std::vector<Vec3>>& pos;
  like<Wd, Box>& box;
  like<Wd, int64_t>& step;
  like<Wd, double>& strain;
  like<Wd, int64_t>& builds;
};
template <class Wd>
struct NetworkRef {  // "fluid.network": the current pore network and its build's inputs
  // a read reaches the network through a pointer to const (a solve writes its pressures: a write)
  std::conditional_t<std::is_const_v<Wd>, const PoreFlow*, std::shared_ptr<PoreFlow>&> flow;
  like<Wd, std::vector<Vec3>>& build_pos;
  like<Wd, double[2]>& build_y;
  like<Wd, std::vector<int32_t>>& pore_vertices;
  like<Wd, double>& max_dt_D;
  like<Wd, std::vector<int32_t>>& build_order;
};
// The network as a read reaches it (a pointer to const) or as a write (the owning pointer).
inline const PoreFlow* flow_ref(const std::shared_ptr<PoreFlow>& p) { return p.get(); }
inline std::shared_ptr<PoreFlow>& flow_ref(std::shared_ptr<PoreFlow>& p) { return p; }
template <class Wd>
struct NextNetworkRef {  // "fluid.next_network": a lagged build under way
  like<Wd, std::vector<Vec3>>& pos;
  like<Wd, double[2]>& y;
  like<Wd, int64_t>& step;
};
template <class Wd>
struct PairListRef {  // "pairs.list": the pair entities (i < j, sorted)
  like<Wd, std::vector<uint32_t>>& i;
  like<Wd, std::vector<uint32_t>>& j;
  std::size_t size() const { return i.size(); }
};

// A key that is several components at once (a whole table a function takes as one struct): reaching it needs
// every member declared (all as writes for mutable access).
template <class... M>
struct Group {
  using members = std::tuple<M...>;
};
template <class G>
struct drop_first;
template <class F, class... M>
struct drop_first<Group<F, M...>> {
  using type = Group<M...>;
};

namespace key {
#define DENSUS_KEY(ns_name, component_name, expr)            \
  struct ns_name {                                           \
    static constexpr std::string_view name = component_name; \
    template <class Wd>                                      \
    static decltype(auto) of(Wd& w) {                        \
      return (expr);                                         \
    }                                                        \
  };

namespace particles {
#define DENSUS_X(field, T, public_name, doc) DENSUS_KEY(field, "particles." #field, w.p.field)
DENSUS_PARTICLE_FIELDS(DENSUS_X)
#undef DENSUS_X
DENSUS_KEY(lub_rate, "particles.lub_rate", w.lub_rate)   // each particle's largest viscous rate (lubrication)
DENSUS_KEY(f_fluid, "particles.f_fluid", w.fluid.force)  // the DEM-PFV force on each particle
}  // namespace particles

namespace pairs {
// lub_only: sized only in a lubricated scene (a declaration of it applies there only, unless it says when)
#define DENSUS_X(field, T, width, keep, exported, restart, lub_only_, doc) \
  struct field {                                                           \
    static constexpr std::string_view name = "pairs." #field;              \
    static constexpr bool lub_only = lub_only_;                            \
    template <class Wd>                                                    \
    static auto& of(Wd& w) {                                               \
      return w.pairs.field;                                                \
    }                                                                      \
  };
DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
struct list {
  static constexpr std::string_view name = "pairs.list";
  template <class Wd>
  static auto of(Wd& w) {
    return PairListRef<Wd>{w.pairs.i, w.pairs.j};
  }
};
DENSUS_KEY(index, "pairs.index", w.index)    // the particle-to-pair CSR index
DENSUS_KEY(rows, "pairs.rows", w.pair_rows)  // the next /pairs frame's rows
}  // namespace pairs

namespace walls {
DENSUS_KEY(spring, "walls.spring", w.walls.spring)
DENSUS_KEY(force, "walls.force", w.walls.force)
DENSUS_KEY(torque, "walls.torque", w.walls.torque)
DENSUS_KEY(gap, "walls.gap", w.walls.gap)
DENSUS_KEY(slip, "walls.slip", w.walls.slip)
}  // namespace walls

namespace fluid {
DENSUS_KEY(plate_force, "fluid.plate_force", w.fluid.plate_force)
DENSUS_KEY(pressure, "fluid.pressure", w.fluid.pressure)
DENSUS_KEY(volume, "fluid.volume", w.fluid.volume)
DENSUS_KEY(mesh_action, "fluid.mesh_action", w.fluid.action)
struct network {
  static constexpr std::string_view name = "fluid.network";
  template <class Wd>
  static auto of(Wd& w) {
    return NetworkRef<Wd>{flow_ref(w.fluid.flow), w.fluid.build_pos, w.fluid.build_y,
                          w.fluid.pore_vertices,  w.fluid.max_dt_D,  w.fluid.build_order};
  }
};
struct next_network {
  static constexpr std::string_view name = "fluid.next_network";
  template <class Wd>
  static auto of(Wd& w) {
    return NextNetworkRef<Wd>{w.fluid.next_pos, w.fluid.next_y, w.fluid.next_step};
  }
};
}  // namespace fluid

DENSUS_KEY(box, "box", w.box)                        // the cell (Lx, Lz; and Ly, the offset with Lees-Edwards)
DENSUS_KEY(lees_edwards, "box.lees_edwards", w.box)  // the same Box: its Ly, le_offset and le_speed
DENSUS_KEY(plates, "plates", w.plates)
struct clock {
  static constexpr std::string_view name = "clock";
  template <class Wd>
  static auto of(Wd& w) {
    return ClockRef<Wd>{w.phase, w.step, w.prepare_steps, w.time, w.strain, w.dt, w.plate_speed};
  }
};
struct neighbour_reference {
  static constexpr std::string_view name = "neighbours.reference";
  template <class Wd>
  static auto of(Wd& w) {
    return NeighbourRef<Wd>{w.ref_pos, w.ref_box, w.ref_step, w.ref_strain, w.neighbour_builds};
  }
};
DENSUS_KEY(mesh, "neighbours.mesh", w.mesh)  // the kept triangulation of an uncoupled lubricated run
DENSUS_KEY(energy, "energy", w.energy)
DENSUS_KEY(observables, "observables", w.obs)
DENSUS_KEY(health, "health", w.health)
#undef DENSUS_KEY

// The run file's groups, written by the output systems through their RunFile (names only: no World member).
struct run_particles {
  static constexpr std::string_view name = "run.h5:/particles";
};
struct run_restart {
  static constexpr std::string_view name = "run.h5:/restart";
};
struct run_pairs {
  static constexpr std::string_view name = "run.h5:/pairs";
};

// Whole tables, for the functions that take the struct.
#define DENSUS_X(field, T, public_name, doc) , particles::field
struct particle_table : drop_first<Group<void DENSUS_PARTICLE_FIELDS(DENSUS_X)>>::type {
  template <class Wd>
  static auto& of(Wd& w) {
    return w.p;
  }
};
#undef DENSUS_X
#define DENSUS_X(field, T, width, keep, exported, restart, lub_only, doc) , pairs::field
struct pair_table : Group<pairs::list DENSUS_PAIR_FIELDS(DENSUS_X)> {
  template <class Wd>
  static auto& of(Wd& w) {
    return w.pairs;
  }
};
#undef DENSUS_X
struct wall_table : Group<walls::spring, walls::force, walls::torque, walls::gap, walls::slip> {
  template <class Wd>
  static auto& of(Wd& w) {
    return w.walls;
  }
};
// Every key: the names the schedule accepts (ecs/schedule.cpp known_component) and the world's fingerprints
// cover (tests/test_declared_writes.cpp).
template <class... K>
struct KeyList {};
#define DENSUS_PX(field, T, public_name, doc) particles::field,
#define DENSUS_QX(field, T, width, keep, exported, restart, lub_only, doc) pairs::field,
using all = KeyList<DENSUS_PARTICLE_FIELDS(DENSUS_PX) DENSUS_PAIR_FIELDS(DENSUS_QX) particles::lub_rate,
                    particles::f_fluid, pairs::list, pairs::index, pairs::rows, walls::spring, walls::force,
                    walls::torque, walls::gap, walls::slip, fluid::plate_force, fluid::pressure, fluid::volume,
                    fluid::mesh_action, fluid::network, fluid::next_network, box, lees_edwards, plates, clock,
                    neighbour_reference, mesh, energy, observables, health, run_particles, run_restart, run_pairs>;
#undef DENSUS_PX
#undef DENSUS_QX
}  // namespace key

// The names of every key, in the order of key::all.
inline const std::vector<std::string_view>& component_names() {
  static const std::vector<std::string_view> names = []<class... K>(key::KeyList<K...>*) {
    return std::vector<std::string_view>{K::name...};
  }(static_cast<key::all*>(nullptr));
  return names;
}

// A declaration: a key, or If<when, key> for an access only when the scene enables a term (the schedule's
// ordering check skips it otherwise; the code may reach the key either way).
template <bool (*When)(const Settings&), class K>
struct If {
  using type = K;
  static constexpr bool (*when)(const Settings&) = When;
};

namespace access_detail {
template <class D>
struct unwrap {
  using type = D;
  static constexpr bool (*when)(const Settings&) = nullptr;
};
template <bool (*W)(const Settings&), class K>
struct unwrap<If<W, K>> {
  using type = K;
  static constexpr bool (*when)(const Settings&) = W;
};
template <class K>
concept group = requires {
  typename K::members;
};

// K is declaration L, or a member of the group L declares.
template <class K, class L>
constexpr bool in_declaration() {
  using D = typename unwrap<L>::type;
  if constexpr (std::is_same_v<K, D>)
    return true;
  else if constexpr (group<D>)
    return []<class... M>(std::tuple<M...>*) {
      return (std::is_same_v<K, M> || ...);
    }(static_cast<typename D::members*>(nullptr));
  else
    return false;
}
// K is declared in L..., or K is a group whose every member is.
template <class K, class... L>
constexpr bool covered() {
  if constexpr ((in_declaration<K, L>() || ...))
    return true;
  else if constexpr (group<K>)
    return []<class... M>(std::tuple<M...>*) {
      return (covered<M, L...>() && ...);
    }(static_cast<typename K::members*>(nullptr));
  else
    return false;
}
// A declared group stands for its members (under the group's condition).
template <class D, class Out>
void names(std::vector<Out>& out, bool (*when)(const Settings&) = unwrap<D>::when) {
  using K = typename unwrap<D>::type;
  if constexpr (group<K>)
    [&]<class... M>(std::tuple<M...>*) { (names<M>(out, when), ...); }(static_cast<typename K::members*>(nullptr));
  else if constexpr (requires { K::lub_only; })
    out.emplace_back(K::name, when ? when : K::lub_only ? lubricated : nullptr);
  else
    out.emplace_back(K::name, when);
}
}  // namespace access_detail

template <class... K>
struct Reads {};
template <class... K>
struct Writes {};

template <class R, class W>
class View;

template <class... R, class... W>
class View<Reads<R...>, Writes<W...>> {
 public:
  explicit View(World& w) : w_(&w) {}
  // A view of no more than this one lists (what a helper declares).
  template <class... R2, class... W2>
  View(const View<Reads<R2...>, Writes<W2...>>& o) : w_(o.w_) {
    using From = View<Reads<R2...>, Writes<W2...>>;
    static_assert((From::template can_read<typename access_detail::unwrap<R>::type>() && ...),
                  "the helper's view reads a component the caller's view does not declare");
    static_assert((From::template can_write<typename access_detail::unwrap<W>::type>() && ...),
                  "the helper's view writes a component the caller's view does not declare as a write");
  }

  template <class K>
  static constexpr bool can_write() {
    return access_detail::covered<K, W...>();
  }
  template <class K>
  static constexpr bool can_read() {
    return access_detail::covered<K, R..., W...>();
  }

  // The component K: mutable when declared as a write, const when declared as a read; an error otherwise.
  template <class K>
  decltype(auto) get() const {
    static_assert(can_read<K>(), "this view does not declare the component: add it to the system's Reads or Writes");
    if constexpr (can_write<K>())
      return K::of(*w_);
    else
      return K::of(std::as_const(*w_));
  }
  // Declared reads and writes, as the schedule checks and `densus check` prints them.
  template <class Out>
  static std::vector<Out> reads() {
    std::vector<Out> out;
    (access_detail::names<R>(out), ...);
    return out;
  }
  template <class Out>
  static std::vector<Out> writes() {
    std::vector<Out> out;
    (access_detail::names<W>(out), ...);
    return out;
  }

 private:
  template <class R2, class W2>
  friend class View;
  World* w_;
};

}  // namespace densus
