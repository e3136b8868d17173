// The command line on compressed glTF (docs/robustness.md, "Compressed
// glTF"): every subcommand on every hostile compressed file of
// tests/io/compressed/hostile/ (made from the files beside it; each name
// says what is wrong) exits 1 with one error line naming the file and the
// reason and writes nothing; on the valid compressed files each subcommand
// succeeds. The same promises as tests/cli/test_hostile_cli.cpp, for these
// inputs.
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using litbake::test::run_cli;
using litbake::test::TestDir;

namespace {

std::string compressed(const std::string& rel) { return litbake::test::project_path("tests/io/compressed/" + rel); }

// Each subcommand with its outputs in `out`.
std::vector<std::vector<std::string>> commands(const std::string& in, const std::string& out) {
  const std::vector<std::string> small = {"--size", "32x24", "--samples", "1", "--threads", "1"};
  std::vector<std::vector<std::string>> c = {
      {"info", in},
      {"info", "--json", in},
      {"bake", in, "-o", out + "/baked.ply", "--threads", "1"},
      {"bake", in, "-o", out + "/baked.glb", "-q", "--stats", out + "/stats.json", "--threads", "1"},
      {"render", in, "-o", out + "/picture.png"},
      {"compare", in, "-o", out + "/report", "-q"}};
  for (auto& cmd : c)
    if (cmd[0] == "render" || cmd[0] == "compare") cmd.insert(cmd.end(), small.begin(), small.end());
  return c;
}

std::string joined(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

TEST(HostileCompressedCli, EverySubcommandRefusesEveryHostileFile) {
  // The reason each file gives (docs/robustness.md, "Compressed glTF").
  const std::map<std::string, std::string> reasons{
      {"draco-bitstream-cut-short.glb", "(KHR_draco_mesh_compression, bufferViews[1]): Draco cannot decode it ("},
      {"draco-face-count-beyond-limit.glb", "(KHR_draco_mesh_compression, bufferViews[1]): too many faces (2147483649)"},
      {"draco-indices-count-lies.glb", "bufferViews[1]): 12 triangles, the indices (accessors[0]) count 900"},
      {"meshopt-count-beyond-compressed-bytes.glb",
       "bufferViews[2].extensions.EXT_meshopt_compression: 8796093022208 bytes from 120 compressed bytes"},
      {"meshopt-fallback-buffer-2-50-bytes.glb", "buffers[1]: a EXT_meshopt_compression fallback buffer of "
                                                 "1125899906842624 bytes"},
      {"meshopt-index-stream-cut-short.glb", "bufferViews[4] (EXT_meshopt_compression): the compressed data is "
                                             "malformed, cut short or too long"},
      {"meshopt-stream-header-byte.glb", "bufferViews[2] (EXT_meshopt_compression): the compressed data is not this "
                                         "mode's stream (wrong header byte)"},
  };
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(compressed("hostile"))) {
    const std::string name = e.path().filename().string();
    ASSERT_TRUE(reasons.count(name)) << name << " has no expected reason here";
    ++files;
    for (const auto& args : commands(e.path().string(), "OUT")) {
      TestDir d("hostile-compressed");
      fs::create_directory(d.path / "out");
      std::vector<std::string> a = args;
      for (std::string& x : a)
        if (x.rfind("OUT", 0) == 0) x = (d.path / "out").string() + x.substr(3);
      SCOPED_TRACE(joined(a));
      const auto r = run_cli(d, a);
      EXPECT_EQ(r.exit_code, 1);
      const std::string prefix = "litbake: error: " + e.path().string() + ": ";
      EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << r.err;
      EXPECT_NE(r.err.find(reasons.at(name)), std::string::npos) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_TRUE(fs::is_empty(d.path / "out"));
    }
  }
  EXPECT_EQ(files, reasons.size());
}

TEST(HostileCompressedCli, EverySubcommandReadsTheValidFiles) {
  for (const char* name : {"box-c.glb", "box-draco-edgebreaker.glb", "skin-cc.glb"})
    for (const auto& args : commands(compressed(name), "OUT")) {
      TestDir d("compressed");
      fs::create_directory(d.path / "out");
      std::vector<std::string> a = args;
      for (std::string& x : a)
        if (x.rfind("OUT", 0) == 0) x = (d.path / "out").string() + x.substr(3);
      SCOPED_TRACE(joined(a));
      const auto r = run_cli(d, a);
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
}

}  // namespace
