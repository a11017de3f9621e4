#include "ecs/io/scene.hpp"
#include "ecs/io/scene_text.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

namespace densus {
namespace {

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::boolean:
      return "a boolean";
    case KeyType::integer:
      return "an integer";
    case KeyType::real:
      return "a number";
    case KeyType::string:
      return "a string";
    case KeyType::rows:
      return "an array of number rows";
  }
  return "?";
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(const std::string& key) {
  // The right name in the wrong section (shear.strain for run.strain): every key of that name.
  const std::string leaf = key.substr(key.find('.') + 1);
  std::vector<std::string> moved;
  for (const auto& k : scene_schema()) {
    const std::string full = k.key;
    if (full != key && full.substr(full.find('.') + 1) == leaf) moved.push_back(full);
  }
  if (!moved.empty()) {
    std::string s = " (did you mean '" + moved[0] + "'";
    for (std::size_t i = 1; i < moved.size(); ++i) s += (i + 1 == moved.size() ? " or '" : ", '") + moved[i] + "'";
    return s + "? [" + key.substr(0, key.find('.')) + "] has no '" + leaf + "')";
  }
  std::string best;
  std::size_t best_d = 4;
  for (const auto& k : scene_schema()) {
    // The distance is at least the length difference: a long key costs nothing (found by fuzzing).
    const std::size_t len = std::strlen(k.key);
    if ((key.size() > len ? key.size() - len : len - key.size()) >= best_d) continue;
    const std::size_t d = edit_distance(key, k.key);
    if (d < best_d) {
      best_d = d;
      best = k.key;
    }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

std::string location(const std::string& origin, const toml::source_region& src) {
  return origin + ":" + std::to_string(src.begin.line);
}

// Convert one TOML node to a checked Value for the key spec; throws with "where: key 'k': ...".
Value convert(const KeySpec& spec, const toml::node& node, const std::string& where) {
  const std::string pre = where + ": key '" + spec.key + "': ";
  auto range_check = [&](double v) {
    if (!std::isfinite(v) || v < spec.min || v > spec.max) {
      std::ostringstream s;
      s << pre << "value " << v << " is out of range [" << spec.min << ", " << spec.max << "]";
      if (spec.unit[0]) s << " " << spec.unit;
      throw SceneError(s.str());
    }
  };
  switch (spec.type) {
    case KeyType::boolean:
      if (auto v = node.value_exact<bool>()) return *v;
      break;
    case KeyType::integer:
      if (auto v = node.value_exact<int64_t>()) {
        range_check(double(*v));
        return *v;
      }
      break;
    case KeyType::real:
      if (node.is_integer() || node.is_floating_point()) {
        const double v = *node.value<double>();
        range_check(v);
        return v;
      }
      break;
    case KeyType::string:
      if (auto v = node.value_exact<std::string>()) return *v;
      break;
    case KeyType::rows:
      if (auto arr = node.as_array()) {
        Rows rows;
        for (std::size_t r = 0; r < arr->size(); ++r) {
          const auto* row = (*arr)[r].as_array();
          if (!row) throw SceneError(pre + "row " + std::to_string(r) + " is not an array");
          std::vector<double> vals;
          for (const auto& x : *row) {
            if (!(x.is_integer() || x.is_floating_point()))
              throw SceneError(pre + "row " + std::to_string(r) + " holds a non-number");
            vals.push_back(*x.value<double>());
          }
          rows.push_back(std::move(vals));
        }
        return rows;
      }
      break;
  }
  throw SceneError(pre + "expected " + type_name(spec.type) + ", got " +
                   std::string(toml::impl::node_type_friendly_names[static_cast<int>(node.type())]));
}

void check_alternatives(const Scene& s) {
  for (const auto& k : scene_schema())
    if (k.alternative && s.has(k.key) && s.has(k.alternative) && std::string(k.key) < k.alternative)
      throw SceneError(s.at(k.alternative) + "'" + k.alternative + "' and '" + k.key + "' (" + s.where.at(k.key) +
                       ") are alternatives: set only one");
}

void walk(const toml::table& table, const std::string& prefix, const std::string& origin, Scene& s) {
  for (const auto& [key, node] : table) {
    const std::string full = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    const std::string where = location(origin, key.source());
    if (const auto* sub = node.as_table()) {
      if (!prefix.empty()) throw SceneError(where + ": key '" + full + "': unknown section" + suggestion(full));
      bool known = false;
      for (const auto& k : scene_schema())
        if (std::string(k.key).rfind(full + ".", 0) == 0) known = true;
      if (!known) throw SceneError(where + ": section '" + full + "': unknown section" + suggestion(full));
      walk(*sub, full, origin, s);
      continue;
    }
    const KeySpec* spec = find_key(full);
    if (!spec && node.is_array_of_tables())
      throw SceneError(where + ": [[" + full + "]] is an array of tables: a scene section is written [" + full + "]");
    if (!spec) throw SceneError(where + ": key '" + full + "': unknown key" + suggestion(full));
    s.values[full] = convert(*spec, node, where);
    s.where[full] = where;
  }
}

Value default_value(const KeySpec& spec) {
  auto t = toml::parse(std::string_view(std::string("v = ") + spec.def));
  return convert(spec, *t.get("v"), "<default>");
}

std::string toml_text(const Value& v) {
  std::ostringstream s;
  s.precision(17);
  if (auto b = std::get_if<bool>(&v))
    s << (*b ? "true" : "false");
  else if (auto i = std::get_if<int64_t>(&v))
    s << *i;
  else if (auto d = std::get_if<double>(&v)) {
    if (std::isinf(*d))
      s << (*d > 0 ? "inf" : "-inf");
    else {
      s << *d;
      if (s.str().find_first_of(".eEn") == std::string::npos) s << ".0";
    }
  } else if (auto t = std::get_if<std::string>(&v)) {
    s << '"';
    for (char c : *t) {
      if (c == '"' || c == '\\') s << '\\';
      s << c;
    }
    s << '"';
  } else if (auto r = std::get_if<Rows>(&v)) {
    s << "[";
    for (std::size_t k = 0; k < r->size(); ++k) {
      s << (k ? ", [" : "[");
      for (std::size_t m = 0; m < (*r)[k].size(); ++m) s << (m ? ", " : "") << toml_text((*r)[k][m]);
      s << "]";
    }
    s << "]";
  }
  return s.str();
}

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& origin) {
  Scene s;
  s.file = origin;
  check_scene_text(text, origin);
  toml::table table;
  try {
    table = toml::parse(std::string_view(text), std::string_view(origin));
  } catch (const toml::parse_error& e) {
    throw SceneError(origin + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  walk(table, "", origin, s);
  // An empty file would run with every default: almost surely the wrong file or a failed write.
  if (s.values.empty())
    throw SceneError(origin +
                     ": sets no key (the file is empty or holds only whitespace, comments or empty "
                     "sections); write at least one setting, e.g. [scene] name = \"...\"");
  check_alternatives(s);
  s.name = s.has("scene.name") ? s.text("scene.name") : std::filesystem::path(origin).stem().string();
  return s;
}

Scene load_scene_file(const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw SceneError(path + ": no such scene file");
  if (std::filesystem::is_directory(st)) throw SceneError(path + ": is a directory, not a scene file");
  if (!std::filesystem::is_regular_file(st)) throw SceneError(path + ": not a regular file (a scene is a TOML file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot read the scene file (" + std::strerror(errno) + ")");
  std::stringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw SceneError(path + ": read error in the scene file (" + std::strerror(errno) + ")");
  return load_scene_text(buf.str(), path);
}

void Scene::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw SceneError("--set " + assignment + ": expected section.key=value");
  const std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  const KeySpec* spec = find_key(key);
  if (!spec) throw SceneError("--set " + assignment + ": key '" + key + "': unknown key" + suggestion(key));
  check_scene_text(value, "--set " + key);
  // A bare word for a string key is taken literally (quotes and backslashes escaped).
  if (spec->type == KeyType::string && (value.empty() || value.front() != '"')) value = toml_text(Value(value));
  toml::table t;
  try {
    t = toml::parse("v = " + value, std::string_view("--set"));
  } catch (const toml::parse_error& e) {
    // toml++ reads an unquoted word as a failed boolean ("Error while parsing boolean"): say what the key takes.
    std::string takes = std::string(type_name(spec->type));
    if (spec->type == KeyType::integer || spec->type == KeyType::real) {
      std::ostringstream r;
      r << " in [" << spec->min << ", " << spec->max << "]" << (spec->unit[0] ? std::string(" ") + spec->unit : "");
      takes += r.str();
    } else if (spec->type == KeyType::boolean) {
      takes += " (true or false)";
    }
    throw SceneError("--set " + assignment + ": key '" + key + "' takes " + takes + ", and '" + value +
                     "' is not one (TOML: " + std::string(e.description()) + ")");
  }
  if (t.size() != 1 || !t.contains("v"))
    throw SceneError("--set " + assignment + ": key '" + key + "': expected one value, got more TOML after it");
  values[key] = convert(*spec, *t.get("v"), "--set");
  where[key] = "--set";
  if (spec->alternative) {
    values.erase(spec->alternative);
    where.erase(spec->alternative);
  }
  if (key == "scene.name") name = std::get<std::string>(values[key]);
}

namespace {
const Value& lookup(const Scene& s, const std::string& key, Value& scratch) {
  if (auto it = s.values.find(key); it != s.values.end()) return it->second;
  const KeySpec* spec = find_key(key);
  if (!spec) throw std::logic_error("scene key not in schema: " + key);
  if (!spec->def[0]) throw std::logic_error("scene key has no value and no default: " + key);
  scratch = default_value(*spec);
  return scratch;
}
}  // namespace

bool Scene::flag(const std::string& key) const {
  Value v;
  return std::get<bool>(lookup(*this, key, v));
}
int64_t Scene::integer(const std::string& key) const {
  Value v;
  return std::get<int64_t>(lookup(*this, key, v));
}
double Scene::real(const std::string& key) const {
  Value v;
  return std::get<double>(lookup(*this, key, v));
}
std::string Scene::text(const std::string& key) const {
  Value v;
  return std::get<std::string>(lookup(*this, key, v));
}
const Rows& Scene::rows(const std::string& key) const { return std::get<Rows>(values.at(key)); }
Value Scene::value(const std::string& key) const {
  Value v;
  return lookup(*this, key, v);
}

std::string Scene::at(const std::string& key) const {
  auto it = where.find(key);
  return (it != where.end() ? it->second : file + " (default)") + ": key '" + key + "': ";
}

std::string Scene::to_toml(bool with_defaults) const {
  std::ostringstream out;
  std::string section;
  for (const auto& spec : scene_schema()) {
    const std::string key = spec.key;
    const bool set = has(key);
    if (!set && !(with_defaults && spec.def[0])) continue;
    if (!set && spec.alternative && has(spec.alternative)) continue;
    const std::string sec = key.substr(0, key.find('.'));
    if (sec != section) {
      out << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    Value scratch;
    out << key.substr(key.find('.') + 1) << " = " << toml_text(lookup(*this, key, scratch)) << "\n";
  }
  return out.str();
}

std::string schema_markdown() {
  std::ostringstream out;
  out << "| key | type | default | unit | range | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& k : scene_schema()) {
    std::string range;
    if (k.type == KeyType::integer || k.type == KeyType::real) {
      std::ostringstream r;
      r << "[" << k.min << ", " << k.max << "]";
      range = r.str();
    }
    std::string doc = k.doc;
    if (k.alternative) doc += "; alternative to `" + std::string(k.alternative) + "`";
    std::string def = k.def[0] ? std::string("`") + k.def + "`" : "(none)";
    out << "| `" << k.key << "` | "
        << std::string(type_name(k.type)).substr(std::string(type_name(k.type)).find(' ') + 1) << " | " << def << " | "
        << k.unit << " | " << range << " | " << doc << " |\n";
  }
  return out.str();
}

}  // namespace densus
