// Degenerate and malformed scene files are refused by the `densus` binary with a message naming the file
// and, where there is one, the line and key (tests/scenes_bad/EXPECTED lists each file and its message).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "ecs/io/scene.hpp"
#include "tests/cli.hpp"

using namespace densus;
using densus::test::quoted;
using densus::test::Result;
using densus::test::shell;
namespace fs = std::filesystem;

namespace {

const std::string corpus = std::string(DENSUS_SOURCE_DIR) + "/tests/scenes_bad";

Result check(const std::string& path) { return shell(quoted(DENSUS_BINARY) + " check " + quoted(path)); }

std::map<std::string, std::string> expected() {
  std::map<std::string, std::string> m;
  std::ifstream in(corpus + "/EXPECTED");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    if (tab != std::string::npos) m[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return m;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("densus_scene_bad_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  fs::permissions(d, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                         fs::perms::others_exec);
  return d;
}

}  // namespace

TEST(SceneBad, CorpusIsRejectedWithFileLineAndKey) {
  const auto want = expected();
  ASSERT_GE(want.size(), 30u) << "EXPECTED not found or short in " << corpus;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(corpus)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".toml") continue;
    ++files;
    auto it = want.find(name);
    ASSERT_NE(it, want.end()) << name << " has no line in tests/scenes_bad/EXPECTED";
    const Result r = check(e.path().string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find(e.path().string()), std::string::npos) << name << ": message does not name the file\n"
                                                                   << r.output;
    EXPECT_NE(r.output.find(it->second), std::string::npos) << name << ": expected '" << it->second << "'\n"
                                                            << r.output;
    EXPECT_EQ(r.output.find("scene is valid"), std::string::npos) << name;
  }
  EXPECT_EQ(files, want.size()) << "EXPECTED names a file that is not in " << corpus;
}

TEST(SceneBad, DirectoryMissingFifoAndEmptyRun) {
  const fs::path d = scratch("paths");
  Result r = check(d.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find(d.string() + ": is a directory"), std::string::npos) << r.output;
  r = check((d / "nope.toml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("nope.toml: no such scene file"), std::string::npos) << r.output;
  const fs::path fifo = d / "fifo.toml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  r = check(fifo.string());  // must not block waiting for a writer
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("fifo.toml: not a regular file"), std::string::npos) << r.output;
  // `run` refuses an empty scene before it writes anything.
  std::ofstream(d / "empty.toml").close();
  r = shell(quoted(DENSUS_BINARY) + " run " + quoted((d / "empty.toml").string()) + " --quiet --out " +
            quoted((d / "out").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("empty.toml: sets no key"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out" / "run.h5"));
  fs::remove_all(d);
}

TEST(SceneBad, UnreadableFile) {
  const fs::path d = scratch("perm");
  const fs::path f = d / "locked.toml";
  std::ofstream(f) << "[particles]\ncount = 10\n";
  fs::permissions(f, fs::perms::none);
  std::string cmd = quoted(DENSUS_BINARY) + " check " + quoted(f.string());
  if (geteuid() == 0) {
    // root reads any file: drop to nobody for this one command.
    if (shell("command -v setpriv").status != 0) GTEST_SKIP() << "running as root without setpriv";
    cmd = "setpriv --reuid=65534 --regid=65534 --clear-groups " + cmd;
  }
  const Result r = shell(cmd);
  if (r.output.find("Permission denied") == std::string::npos && r.output.find("valid") != std::string::npos)
    GTEST_SKIP() << "could not make the file unreadable here: " << r.output;
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("locked.toml: cannot read the scene file (Permission denied)"), std::string::npos)
      << r.output;
  fs::remove_all(d);
}

TEST(SceneBad, HarmlessEncodingsAreAccepted) {
  // A UTF-8 byte-order mark, CRLF line ends and non-ASCII UTF-8 text are valid TOML.
  Scene s =
      load_scene_text("\xEF\xBB\xBF[scene]\r\nname = \"caf\xC3\xA9 \xE2\x88\x86 \xF0\x9F\x8C\x8A\"\r\n", "ok.toml");
  EXPECT_EQ(s.name, "caf\xC3\xA9 \xE2\x88\x86 \xF0\x9F\x8C\x8A");
  s = load_scene_text("# comment\n[particles] # trailing\ncount = 12\n", "ok.toml");
  EXPECT_EQ(s.integer("particles.count"), 12);
  // Non-ASCII inside every kind of string is fine, quotes next to the closing delimiter included.
  s = load_scene_text(R"(# comment é
[scene]
name = """é\"
é \
  xé""""")",
                      "ok.toml");
  EXPECT_EQ(s.name, "é\"\né xé\"\"");
  s = load_scene_text(R"([scene]
name = '''é '' é''''
[particles]
file = 'é.csv'
)",
                      "ok.toml");
  EXPECT_EQ(s.name, "é '' é'");
  EXPECT_EQ(s.text("particles.file"), "é.csv");
}

TEST(SceneBad, SetOverridesAreChecked) {
  Scene s = load_scene_text("[particles]\ncount = 10\n", "base.toml");
  auto error_of = [&](const std::string& a) -> std::string {
    try {
      s.set(a);
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("=3").find("expected section.key=value"), std::string::npos);
  EXPECT_NE(error_of("particles.count").find("expected section.key=value"), std::string::npos);
  EXPECT_NE(error_of("particles.cont=3").find("did you mean 'particles.count'"), std::string::npos);
  EXPECT_NE(error_of("particles.count=").find("key 'particles.count'"), std::string::npos);
  EXPECT_NE(error_of("particles.count=1\nseed = 2").find("expected one value"), std::string::npos);
  EXPECT_NE(error_of("particles.count=\xFF").find("byte 0xFF is not UTF-8"), std::string::npos);
  EXPECT_NE(error_of("particles.count=1e400").find("key 'particles.count'"), std::string::npos);
  EXPECT_NE(error_of("shear.normal_stress=nan").find("out of range"), std::string::npos);
  EXPECT_EQ(s.integer("particles.count"), 10) << "a refused --set must not change the scene";
  // A bare word for a string key is taken literally, quotes and backslashes included.
  EXPECT_EQ(error_of("scene.name=a\\b\"c"), "");
  EXPECT_EQ(s.name, "a\\b\"c");
  EXPECT_EQ(error_of("particles.count=10 # a comment"), "");
  // The right name in the wrong section: the key where it is.
  EXPECT_NE(error_of("shear.strain=2").find("did you mean 'run.strain'? [shear] has no 'strain'"), std::string::npos)
      << error_of("shear.strain=2");
  EXPECT_NE(error_of("run.viscous_number=0.2").find("did you mean 'fluid.viscous_number'"), std::string::npos);
  // A word where a number goes: what the key takes, not toml++'s "Error while parsing boolean".
  const std::string two = error_of("run.strain=two");
  EXPECT_NE(two.find("--set run.strain=two: key 'run.strain' takes a number in [0, inf], and 'two' is not one"),
            std::string::npos)
      << two;
  EXPECT_NE(error_of("run.steps=many").find("takes an integer in ["), std::string::npos);
  EXPECT_NE(error_of("fluid.coupling=yes").find("takes a boolean (true or false), and 'yes' is not one"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(s.real("run.strain"), load_scene_text("[particles]\ncount = 10\n", "x").real("run.strain"))
      << "refused: unchanged";
}
