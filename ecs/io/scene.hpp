// Scene files: TOML (toml++) validated against one schema (scene_schema.cpp), resolved to a flat
// map "section.key" -> value. Every error names the file, the line and the key. The schema also says which
// Settings member each key fills (KeySpec::fill).
#pragma once
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace densus {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class KeyType { boolean, integer, real, string, rows };

using Rows = std::vector<std::vector<double>>;
using Value = std::variant<bool, int64_t, double, std::string, Rows>;

struct Settings;  // ecs/settings.hpp
// How a key reaches the Settings: the setter of the one member it fills with its value (derive_settings applies
// every setter), or `derived`: explicit code reads the key (a conversion, a string choice, a key that depends on
// others; in derive_settings, or in derive_from_particles for the particle-dependent ones).
using Fill = void (*)(Settings&, const Value&);
inline constexpr Fill derived = nullptr;

struct KeySpec {
  const char* key;  // "section.key"
  Fill fill;        // the Settings member it fills, or `derived`
  KeyType type;
  const char* def;  // default as TOML text ("" for none: the key is optional with no value)
  double min, max;  // range for integer and real keys (inclusive)
  const char* unit;
  const char* doc;
  const char* alternative = nullptr;  // a key that replaces this one (setting one drops the other)
};

const std::vector<KeySpec>& scene_schema();
const KeySpec* find_key(const std::string& key);

struct Scene {
  std::string file;                          // where it came from (for messages)
  std::string name;                          // scene.name or the file stem
  std::map<std::string, Value> values;       // explicitly set keys only
  std::map<std::string, std::string> where;  // key -> "file:line" of its setting

  bool has(const std::string& key) const { return values.count(key) > 0; }
  bool flag(const std::string& key) const;
  int64_t integer(const std::string& key) const;
  double real(const std::string& key) const;
  std::string text(const std::string& key) const;
  const Rows& rows(const std::string& key) const;
  Value value(const std::string& key) const;  // of any type (the default when unset)
  // "file:line: key 'k': " prefix for errors about a key's value
  std::string at(const std::string& key) const;

  // Apply "section.key=value" (value in TOML syntax; bare words are taken as strings).
  void set(const std::string& assignment);
  // The resolved scene (defaults filled in) as TOML text: stored in run.h5 for restarts.
  std::string to_toml(bool with_defaults = true) const;
};

Scene load_scene_file(const std::string& path);
Scene load_scene_text(const std::string& text, const std::string& origin);
// The schema as a Markdown table (scenes/README.md embeds it).
std::string schema_markdown();

}  // namespace densus
