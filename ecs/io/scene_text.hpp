// Byte-level checks of a scene's text before the TOML parser sees it.
#pragma once
#include <string>

namespace densus {

// Throws SceneError "origin:line: ..." unless `text` is UTF-8 (no NUL byte, no UTF-16 byte-order mark, only
// well-formed sequences) with non-ASCII characters only inside strings and comments, the only places TOML 1.0
// allows them. The second rule also keeps toml++ 3.3 (Debian 12) away from undefined behaviour: it classifies
// a non-ASCII character in a whitespace position with a table that reaches __builtin_unreachable for most code
// points (marzer/tomlplusplus issues 190 and 295, fixed upstream by pull request 305).
void check_scene_text(const std::string& text, const std::string& origin);

}  // namespace densus
