#include "ecs/summary.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

namespace densus {

BlockMean block_average(const std::vector<double>& strain, const std::vector<double>& x, double from, long blocks) {
  std::vector<double> v;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (strain[k] >= from) v.push_back(x[k]);
  BlockMean b;
  b.samples = long(v.size());
  if (v.empty()) return b;
  const long nb = std::min<long>(blocks, long(v.size()));
  const std::size_t per = v.size() / nb;
  std::vector<double> means;
  for (long k = 0; k < nb; ++k) {
    double s = 0;
    for (std::size_t q = k * per; q < (k + 1) * per; ++q) s += v[q];
    means.push_back(s / double(per));
  }
  double m = 0;
  for (double x2 : means) m += x2;
  m /= double(nb);
  double var = 0;
  for (double x2 : means) var += (x2 - m) * (x2 - m);
  b.mean = m;
  b.err = nb > 1 ? std::sqrt(var / double(nb - 1) / double(nb)) : NAN;
  return b;
}

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string str(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      out += '\\', out += c;
    else if (c == '\n')
      out += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else
      out += c;
  }
  return out + "\"";
}

}  // namespace

void write_summary_json(const std::string& path, const SummaryInput& in) {
  const Settings& s = in.settings;
  const Observables& o = in.obs;
  std::vector<std::pair<std::string, std::string>> kv;
  auto put = [&](const std::string& k, const std::string& v) { kv.emplace_back(k, v); };
  put("scene", str(s.scene_name));
  put("status", str(in.status));
  if (!in.error.empty()) put("error", str(in.error));
  put("particles", std::to_string(in.particles));
  put("steps", std::to_string(in.steps));
  put("dt", num(s.dt));
  put("dt_limit", str(s.dt_limit));
  put("wall_seconds", num(in.shear_wall_seconds));
  put("particle_steps_per_second",
      num(in.shear_wall_seconds > 0 ? double(in.shear_steps_timed) * double(in.particles) / in.shear_wall_seconds
                                    : NAN));
  put("threads", std::to_string(in.threads));
  const bool have = o.values.count("strain") && !o.values.at("strain").empty();
  put("strain", num(have ? o["strain"].back() : 0.0));
  put("Iv", num(s.Iv));
  put("I", num(s.inertial_number));
  put("normal_stress", num(s.normal_stress));
  put("shear_rate", num(s.shear_rate));
  put("viscosity", num(s.viscosity));
  put("average_from_strain", num(s.average_from));
  auto avg = [&](const std::string& name) {
    if (!have) return BlockMean{NAN, NAN, 0};
    return block_average(o["strain"], o[name], s.average_from, s.blocks);
  };
  const BlockMean mu = avg("mu"), phi = avg("phi"), Ty = avg("T_y"), Tx = avg("T_x");
  put("average_samples", std::to_string(mu.samples));
  put("mu", num(mu.samples ? mu.mean : NAN));
  put("mu_err", num(mu.samples ? mu.err : NAN));
  put("phi", num(phi.samples ? phi.mean : NAN));
  put("phi_err", num(phi.samples ? phi.err : NAN));
  const BlockMean phib = avg("phi_bulk");
  put("phi_bulk", num(phib.samples ? phib.mean : NAN));
  put("phi_bulk_err", num(phib.samples ? phib.err : NAN));
  put("T_x", num(Tx.samples ? Tx.mean : NAN));
  put("T_y", num(Ty.samples ? Ty.mean : NAN));
  auto part = [&](const std::string& key, const std::string& series) {
    if (!have || !o.values.count(series)) return put(key, "null");
    const BlockMean b = avg(series);
    put(key, num(b.samples ? b.mean / s.normal_stress : NAN));
  };
  part("mu_contact", "sigma_xy_contact");
  if (s.lubrication) {
    part("mu_lub_normal", "sigma_xy_lub_normal");
    part("mu_lub_shear", "sigma_xy_lub_shear");
  } else {
    put("mu_lub_normal", "null");
    put("mu_lub_shear", "null");
  }
  part("mu_fluid", "sigma_xy_fluid");
  part("mu_inertial", "sigma_xy_inertial");
  if (have) {
    const BlockMean sxy = avg("sigma_xy");
    put("sigma_xy_over_Tx", num(sxy.samples && Tx.mean != 0 ? sxy.mean / Tx.mean : NAN));
  } else {
    put("sigma_xy_over_Tx", "null");
  }
  if (s.lubrication && have) {
    double m = 0;
    for (double x : o["max_dt_D"]) m = std::max(m, x);
    put("max_dt_D", num(m));
    put("mean_dt_D", num(avg("mean_dt_D").mean));
    put("lubrication_pairs", str(s.triangulation ? "triangulation" : "cutoff"));
  }
  put("prepare_steps", std::to_string(in.prepare_steps));
  put("neighbour_builds", std::to_string(in.neighbour_builds));
  if (s.triangulation) put("triangulation_builds", std::to_string(in.triangulation_builds));
  for (const auto& [name, sec] : in.timings) put("time_" + name, num(sec));
  std::ofstream out(path + ".tmp");
  out << "{\n";
  for (std::size_t k = 0; k < kv.size(); ++k)
    out << "  " << str(kv[k].first) << ": " << kv[k].second << (k + 1 < kv.size() ? ",\n" : "\n");
  out << "}\n";
  out.close();
  std::rename((path + ".tmp").c_str(), path.c_str());
}

}  // namespace densus
