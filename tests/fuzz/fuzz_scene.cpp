// libFuzzer target for the scene parser and the --set overrides. Input: scene text,
// then NUL-separated --set assignments. Any exception other than SceneError, any sanitizer report, or a
// resolved scene that does not read back identically is a crash. Build: cmake -DDENSUS_FUZZ=ON with clang
// (see README, "Development").
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ecs/io/scene.hpp"

using namespace densus;

namespace {
[[noreturn]] void fail(const char* what, const std::string& a, const std::string& b) {
  std::fprintf(stderr, "fuzz_scene: %s\n--- first ---\n%s\n--- second ---\n%s\n", what, a.c_str(), b.c_str());
  std::abort();
}

// Every accessor on every key: a stored value of the wrong alternative would throw bad_variant_access.
void read_all(const Scene& s) {
  for (const auto& k : scene_schema()) {
    if (!s.has(k.key) && !k.def[0]) continue;
    switch (k.type) {
      case KeyType::boolean:
        (void)s.flag(k.key);
        break;
      case KeyType::integer:
        (void)s.integer(k.key);
        break;
      case KeyType::real:
        (void)s.real(k.key);
        break;
      case KeyType::string:
        (void)s.text(k.key);
        break;
      case KeyType::rows:
        (void)s.rows(k.key);
        break;
    }
    (void)s.at(k.key);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  for (std::size_t a = 0;;) {
    const std::size_t b = in.find('\0', a);
    parts.push_back(in.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  Scene s;
  try {
    s = load_scene_text(parts[0], "fuzz.toml");
  } catch (const SceneError&) {
    return 0;
  }
  for (std::size_t k = 1; k < parts.size(); ++k) {
    try {
      s.set(parts[k]);
    } catch (const SceneError&) {
    }
  }
  read_all(s);
  // The resolved scene is what run.h5 stores for a restart: it must load and resolve to the same text.
  const std::string text = s.to_toml();
  Scene back;
  try {
    back = load_scene_text(text, "stored");
  } catch (const SceneError& e) {
    fail(e.what(), in, text);
  }
  if (back.to_toml() != text) fail("to_toml does not round-trip", text, back.to_toml());
  return 0;
}
