#include "kernels/guards.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include "kernels/grain.hpp"

namespace densus {
namespace {

constexpr double none = -std::numeric_limits<double>::infinity();

// The entity with the largest key; ties go to the lowest index, so any split of the range (any thread
// count) gives the same answer. key(k) == none: not a candidate.
struct Worst {
  double key = none;
  long k = -1;
};
Worst better(const Worst& a, const Worst& b) {
  if (b.k < 0) return a;
  if (a.k < 0) return b;
  return (b.key > a.key || (b.key == a.key && b.k < a.k)) ? b : a;
}
template <class Key>
Worst worst_of(std::size_t n, std::size_t grain, const Key& key) {
  return fixed_reduce(
      n, grain, Worst{},
      [&](std::size_t b, std::size_t e, Worst w) {
        for (std::size_t k = b; k < e; ++k) {
          const double v = key(k);
          if (v != none) w = better(w, Worst{v, long(k)});
        }
        return w;
      },
      better);
}

// The first index (lowest) whose value is not finite, as a Worst key.
template <class T>
Worst first_non_finite(std::span<const T> values) {
  return worst_of(values.size(), particle_grain, [&](std::size_t k) {
    if constexpr (std::is_same_v<T, Vec3>)
      return finite(values[k]) ? none : -double(k);
    else
      return std::isfinite(values[k]) ? none : -double(k);
  });
}

template <class T>
GuardReport finite_pairs(const char* field, std::span<const uint32_t> i, std::span<const uint32_t> j,
                         std::span<const int64_t> id, std::span<const T> values) {
  GuardReport r;
  const Worst w = first_non_finite(values);
  if (w.k < 0) return r;
  r.kind = GuardKind::non_finite;
  r.particle = id[i[w.k]];
  r.other = id[j[w.k]];
  r.field = field;
  if constexpr (std::is_same_v<T, Vec3>) {
    r.value = values[w.k];
    r.vector = true;
  } else {
    r.value = {values[w.k], 0, 0};
  }
  return r;
}

}  // namespace

const char* guard_name(GuardKind k) {
  switch (k) {
    case GuardKind::ok:
      return "ok";
    case GuardKind::non_finite:
      return "non-finite state";
    case GuardKind::runaway_kinetic:
      return "runaway kinetic energy";
    case GuardKind::overlap:
      return "overlap beyond bound";
    case GuardKind::lub_positive_power:
      return "lubrication film doing positive work";
    case GuardKind::low_stiffness:
      return "low stiffness number";
    case GuardKind::film_compression:
      return "lubrication film compression";
  }
  return "?";
}

std::string GuardReport::message() const {
  if (!tripped()) return "";
  std::ostringstream s;
  s.precision(6);
  auto who = [&] {
    if (other == -2 || other == -3)
      return "particle " + std::to_string(particle) + " on the " + (other == -2 ? "bottom" : "top") + " plate";
    if (other >= 0) return "pair (" + std::to_string(particle) + ", " + std::to_string(other) + ")";
    return "particle " + std::to_string(particle);
  };
  switch (kind) {
    case GuardKind::non_finite:
      s << who() << " has a non-finite " << field << " (" << value.x;
      if (vector) s << ", " << value.y << ", " << value.z;
      s << ")";
      break;
    case GuardKind::runaway_kinetic:
      s << "kinetic energy " << value.x << " J exceeds " << bound << " J (" << bound / scale
        << " times the reference scale " << scale << " J of the shear, stress and elastic energy); particle "
        << particle << " carries " << value.y << " J";
      break;
    case GuardKind::overlap:
      s << who() << " overlaps by delta/a = " << value.x << " > " << bound << " (gap " << value.y << " m)";
      break;
    case GuardKind::lub_positive_power:
      s << who() << " lubrication film does positive work: power " << value.x << " W > " << bound
        << " W (relative tolerance " << value.y << " of its power scale " << scale << " W)";
      break;
    case GuardKind::low_stiffness:
      s << "stiffness number k_n/(a T_y) = " << value.x << " is below " << bound << ": overlaps reach about "
        << 4 / value.x << " of a radius; raise contact.stiffness_over_radius to at least " << bound * value.y << " Pa";
      break;
    case GuardKind::film_compression:
      s << "the lubrication films' viscous stress eta gammadot = " << value.y
        << " Pa sets the contact load (the stiffness number sees only T_y): the largest compression is about "
        << "delta/a = " << kFilmLoad << " eta gammadot / (k_n/a) = " << value.x << " > " << bound
        << "; expect the overlap guard (run.guard_overlap); lower the viscosity or the rate, or raise "
        << "contact.stiffness_over_radius to at least " << value.z << " Pa";
      break;
    case GuardKind::ok:
      break;
  }
  return s.str();
}

GuardReport guard_finite_particles(const ParticleStateSpans& s) {
  const std::pair<const char*, std::span<const Vec3>> fields[] = {
      {"pos", s.pos}, {"vel", s.vel}, {"omega", s.omega}, {"force", s.force}, {"torque", s.torque}};
  GuardReport r;
  long first = -1;
  for (const auto& [name, values] : fields) {
    const Worst w = first_non_finite(values);
    if (w.k >= 0 && (first < 0 || w.k < first)) {
      first = w.k;
      r.kind = GuardKind::non_finite;
      r.particle = s.id[w.k];
      r.field = name;
      r.value = values[w.k];
      r.vector = true;
    }
  }
  return r;
}

GuardReport guard_finite_pairs(const char* field, std::span<const uint32_t> i, std::span<const uint32_t> j,
                               std::span<const int64_t> id, std::span<const double> values) {
  return finite_pairs(field, i, j, id, values);
}
GuardReport guard_finite_pairs(const char* field, std::span<const uint32_t> i, std::span<const uint32_t> j,
                               std::span<const int64_t> id, std::span<const Vec3> values) {
  return finite_pairs(field, i, j, id, values);
}

double kinetic_reference(const KineticScale& s) {
  const double flow = 0.5 * s.free_mass * s.speed * s.speed;
  const double stress = s.density > 0 ? 0.5 * s.free_mass * s.normal_stress / s.density : 0;
  const double f = s.normal_stress * 4 * s.mean_radius * s.mean_radius;
  const double elastic = s.kn > 0 ? s.count * 3 * f * f / (2 * s.kn) : 0;
  return flow + stress + elastic;
}

namespace {
double particle_kinetic(std::size_t k, std::span<const Vec3> vel, std::span<const Vec3> omega,
                        std::span<const double> mass, std::span<const double> inertia) {
  return 0.5 * mass[k] * norm2(vel[k]) + 0.5 * inertia[k] * norm2(omega[k]);
}
}  // namespace

double kinetic_energy(std::span<const Vec3> vel, std::span<const Vec3> omega, std::span<const double> mass,
                      std::span<const double> inertia, std::span<const uint8_t> body) {
  // fixed_reduce splits into the same chunks and joins them in the same order on any thread count: the same
  // bits.
  return fixed_reduce(
      vel.size(), particle_grain, 0.0,
      [&](std::size_t b, std::size_t e, double sum) {
        for (std::size_t k = b; k < e; ++k)
          if (body[k] == 0) sum += particle_kinetic(k, vel, omega, mass, inertia);
        return sum;
      },
      [](double a, double b) { return a + b; });
}

GuardReport guard_kinetic_energy(std::span<const int64_t> id, std::span<const Vec3> vel, std::span<const Vec3> omega,
                                 std::span<const double> mass, std::span<const double> inertia,
                                 std::span<const uint8_t> body, double reference, double factor) {
  GuardReport r;
  if (!(reference > 0)) return r;
  const double e = kinetic_energy(vel, omega, mass, inertia, body);
  if (e <= factor * reference) return r;  // a NaN energy passes here: guard_finite_particles reports it
  const Worst w = worst_of(vel.size(), particle_grain, [&](std::size_t k) {
    return body[k] == 0 ? particle_kinetic(k, vel, omega, mass, inertia) : none;
  });
  r.kind = GuardKind::runaway_kinetic;
  r.field = "kinetic energy";
  r.particle = w.k >= 0 ? id[w.k] : -1;
  r.value = {e, w.k >= 0 ? w.key : 0, 0};
  r.bound = factor * reference;
  r.scale = reference;
  return r;
}

GuardReport guard_overlap(std::span<const uint32_t> i, std::span<const uint32_t> j, std::span<const double> gap,
                          std::span<const double> radius, std::span<const int64_t> id, double roughness, double bound) {
  GuardReport r;
  const Worst w = worst_of(i.size(), pair_grain, [&](std::size_t p) {
    const double a = 0.5 * (radius[i[p]] + radius[j[p]]);
    const double rel = roughness - gap[p] / a;  // (eps - h) / a
    return rel > bound ? rel : none;
  });
  if (w.k < 0) return r;
  r.kind = GuardKind::overlap;
  r.field = "overlap";
  r.particle = id[i[w.k]];
  r.other = id[j[w.k]];
  r.value = {w.key, gap[w.k], 0};
  r.bound = bound;
  return r;
}

GuardReport guard_plate_overlap(int plate, std::span<const double> gap, std::span<const double> radius,
                                std::span<const uint8_t> body, std::span<const int64_t> id, double roughness,
                                double bound) {
  GuardReport r;
  const Worst w = worst_of(gap.size(), particle_grain, [&](std::size_t k) {
    if (body[k] != 0) return none;
    const double rel = roughness - gap[k] / radius[k];
    return rel > bound ? rel : none;
  });
  if (w.k < 0) return r;
  r.kind = GuardKind::overlap;
  r.field = "plate overlap";
  r.particle = id[w.k];
  r.other = plate == 0 ? -2 : -3;
  r.value = {w.key, gap[w.k], 0};
  r.bound = bound;
  return r;
}

GuardReport guard_stiffness_number(double stiffness_over_radius, double normal_stress, double bound) {
  GuardReport r;
  if (!(normal_stress > 0)) return r;
  const double kappa = stiffness_over_radius / normal_stress;
  if (kappa >= bound) return r;
  r.kind = GuardKind::low_stiffness;
  r.field = "stiffness number";
  r.value = {kappa, normal_stress, 0};
  r.bound = bound;
  return r;
}

GuardReport guard_film_compression(double viscous_stress, double stiffness_over_radius, double bound) {
  GuardReport r;
  if (!(stiffness_over_radius > 0)) return r;
  const double rel = kFilmLoad * viscous_stress / stiffness_over_radius;
  if (!(rel > bound)) return r;
  r.kind = GuardKind::film_compression;
  r.field = "lubrication";
  r.value = {rel, viscous_stress, stiffness_over_radius * rel / bound};
  r.bound = bound;
  return r;
}

GuardReport guard_lubrication_power(const LubPowerSpans& p, std::span<const Vec3> vel, std::span<const Vec3> omega,
                                    std::span<const int64_t> id, double rel_tol) {
  GuardReport r;
  auto scale = [&](std::size_t q) {
    const uint32_t a = p.i[q], b = p.j[q];
    return norm(p.f_normal[q] + p.f_shear[q]) * (norm(vel[a]) + norm(vel[b])) + norm(p.torque_i[q]) * norm(omega[a]) +
           norm(p.torque_j[q]) * norm(omega[b]);
  };
  const Worst w = worst_of(p.i.size(), pair_grain, [&](std::size_t q) {
    if (!p.edge.empty() && !p.edge[q]) return none;
    const double P = p.power[q];
    if (!std::isfinite(P)) return std::numeric_limits<double>::infinity();
    if (P <= 0) return none;
    const double s = scale(q);
    if (P <= rel_tol * s) return none;
    return s > 0 ? P / s : std::numeric_limits<double>::infinity();
  });
  if (w.k < 0) return r;
  r.kind = std::isfinite(p.power[w.k]) ? GuardKind::lub_positive_power : GuardKind::non_finite;
  r.field = "lub_power";
  r.particle = id[p.i[w.k]];
  r.other = id[p.j[w.k]];
  r.scale = scale(w.k);
  r.value = {p.power[w.k], rel_tol, 0};
  r.bound = rel_tol * r.scale;
  return r;
}

}  // namespace densus
