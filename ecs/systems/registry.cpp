// Every system, in pipeline order. Adding a system: its file in ecs/systems/ and one line here (the
// schedule keeps this order for the systems a scene enables, and checks their reads at start-up).
#include "ecs/schedule.hpp"

#define DENSUS_SYSTEMS(X) \
  X(pore_network)         \
  X(neighbours)           \
  X(contact)              \
  X(lubrication)          \
  X(lub_power)            \
  X(gather)               \
  X(pore_flow)            \
  X(pair_rows)            \
  X(plates)               \
  X(lees_edwards)         \
  X(energy_pre)           \
  X(integrate)            \
  X(energy)               \
  X(guards)               \
  X(observe)              \
  X(pair_export)          \
  X(snapshot)

namespace densus {
namespace systems {
#define DENSUS_X(name) extern const System name;
DENSUS_SYSTEMS(DENSUS_X)
#undef DENSUS_X
}  // namespace systems

std::span<const System* const> registered_systems() {
#define DENSUS_X(name) &systems::name,
  static const System* const all[] = {DENSUS_SYSTEMS(DENSUS_X)};
#undef DENSUS_X
  return all;
}

}  // namespace densus
