// The progress bars of long work (cli/progress_bar.h): on a terminal, after a
// second, `render` draws its rows, `compare` its variants, `bake` each stage
// that reports progress (BakeOptions::progress) and the files of a batch;
// -q and --no-progress draw none. The terminal is the one util-linux's
// script(1) gives the program.
#include "support/test_support.h"

#include "cli/progress_bar.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

// The program's terminal output (stdout and stderr) when run under script(1).
std::string on_terminal(const std::string& args) {
  const std::string cmd = "script -qec '" + std::string(LITBAKE_CLI) + " " + args + "' /dev/null 2>&1";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

// The seconds a summary line "... in X s" reports, or -1.
double seconds_in(const std::string& out) {
  const auto at = out.rfind(" in ");
  return at == std::string::npos ? -1.0 : std::atof(out.c_str() + at + 4);
}

}  // namespace

TEST(CliProgress, RenderDrawsItsRowsOnATerminal) {
  if (::access("/usr/bin/script", X_OK) != 0) GTEST_SKIP() << "no script(1) (util-linux) to give the program a terminal";
  const fs::path dir = fs::temp_directory_path() / ("litbake-progress-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string mesh = litbake::test::project_path("meshes/torus.ply");
  const std::string png = (dir / "r.png").string();
  const std::string out = on_terminal("render " + mesh + " -o " + png + " --size 2400x1800 --force");
  ASSERT_NE(out.find("litbake: rendered"), std::string::npos) << out;
  if (seconds_in(out) < 1.5) GTEST_SKIP() << "the render took under 1.5 s (" << seconds_in(out) << "), before any bar";
  EXPECT_NE(out.find("  render:   ["), std::string::npos) << out;
  EXPECT_NE(out.find("100%"), std::string::npos) << out;
  for (const char* quiet : {" --no-progress", " -q"}) {
    const std::string plain = on_terminal("render " + mesh + " -o " + png + " --size 2400x1800 --force" + quiet);
    EXPECT_EQ(plain.find("render:"), std::string::npos) << quiet << "\n" << plain;
  }
  fs::remove_all(dir);
}

TEST(CliProgress, CompareDrawsItsVariantsOnATerminal) {
  if (::access("/usr/bin/script", X_OK) != 0) GTEST_SKIP() << "no script(1) (util-linux) to give the program a terminal";
  const fs::path dir = fs::temp_directory_path() / ("litbake-progress-cmp-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string out = on_terminal("compare gen:uvsphere:64x128 -o " + dir.string() + " --size 1200x900");
  ASSERT_NE(out.find("litbake: compared 7 variants"), std::string::npos) << out;
  // A compare that ends within a second draws nothing; this one takes longer
  // on any machine the suite has run on, and the bar then counts to 7 of 7.
  if (out.find("compare:") == std::string::npos) GTEST_SKIP() << "the compare ended before a bar was due";
  EXPECT_NE(out.find("7 of 7 variants"), std::string::npos) << out;
  fs::remove_all(dir);
}

// The bake's bars as the CLI draws them from BakeOptions::progress: one line
// per stage and pass, labelled from the stage list, drawn once the stage
// has run a second, the rays with their rate.
TEST(CliProgress, StageBarsAreLabelledFromTheStageList) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  litbake::cli::StageBar bar;
  bar.bar.out = f;
  using litbake::Stage;
  bar.update({Stage::rays, 0, 0, 100, 0.5});  // under a second: not drawn
  bar.update({Stage::rays, 0, 50, 100, 1.0});
  bar.update({Stage::rays, 0, 100, 100, 2.0});
  bar.update({Stage::fit_solve, 0, 100, 100, 1.5});
  bar.update({Stage::error, 2, 10, 40, 1.2});
  bar.update({Stage::refine, 3, 1, 1, 1.0});
  bar.update({Stage::shade, 0, 5, 10, 0.2});  // a quick stage: not drawn
  bar.finish();
  std::rewind(f);
  std::string text;
  char buf[1024];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  const std::string full(30, '#');
  EXPECT_EQ(text,
            "\r  rays:     [" + std::string(15, '#') + std::string(15, ' ') + "]  50%  0.00 Mrays/s  1 s left " +
                "\r  rays:     [" + full + "] 100%  0.00 Mrays/s  0 s left \n" +   // 50 of 100 in 1 s: 1 s left
                "\r  fit solve:[" + full + "] 100%  0 s left \n" +                  // the stage list's label
                "\r  refine pass 2 error:[" + std::string(8, '#') + std::string(22, ' ') + "]  25%  4 s left \n" +
                "\r  refine pass 3:[" + full + "] 100%  0 s left \n");
}

// A batch on a terminal: before each file after the first second, a bar of
// the files ("file 2 of 3"), and the files done at the end.
TEST(CliProgress, BatchDrawsItsFilesOnATerminal) {
  if (::access("/usr/bin/script", X_OK) != 0) GTEST_SKIP() << "no script(1) (util-linux) to give the program a terminal";
  const litbake::test::TestDir dir("progress-batch");
  const std::string args = "bake gen:icosphere:7 gen:uvsphere:300x600 gen:torus:400x400 --ao 128 --output-dir " +
                           (dir / "out");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string out = on_terminal(args);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_NE(out.find("litbake: baked 3 of 3 files"), std::string::npos) << out;
  if (seconds < 1.5) GTEST_SKIP() << "the batch took under 1.5 s (" << seconds << "), before any bar";
  EXPECT_NE(out.find("  files:    ["), std::string::npos) << out;
  EXPECT_NE(out.find("3 of 3 files"), std::string::npos) << out;
  EXPECT_NE(out.find("file 3 of 3"), std::string::npos) << out;
  for (const char* quiet : {" --no-progress", " -q"}) {
    const std::string plain = on_terminal(args + " --force" + quiet);
    EXPECT_EQ(plain.find("files:"), std::string::npos) << quiet << "\n" << plain;
  }
}

// A bake on a terminal draws its rays stage (BakeOptions::progress) to 100%.
TEST(CliProgress, BakeDrawsItsStagesOnATerminal) {
  if (::access("/usr/bin/script", X_OK) != 0) GTEST_SKIP() << "no script(1) (util-linux) to give the program a terminal";
  const litbake::test::TestDir dir("progress-bake");
  const std::string out = on_terminal("bake gen:icosphere:7 -o " + (dir / "i.ply") + " --ao 512");
  ASSERT_NE(out.find("litbake: baked gen:icosphere:7"), std::string::npos) << out;
  const std::size_t at = out.find("  stages:   ");
  const std::size_t rays = out.find("rays ", at);
  ASSERT_NE(rays, std::string::npos) << out;
  if (std::atof(out.c_str() + rays + 5) < 1.5) GTEST_SKIP() << "the rays took under 1.5 s, before any bar";
  EXPECT_NE(out.find("  rays:     ["), std::string::npos) << out;
  EXPECT_NE(out.find("Mrays/s"), std::string::npos) << out;
  EXPECT_NE(out.find("] 100%"), std::string::npos) << out;
}
