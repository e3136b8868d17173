// Every file the program writes is guarded (src/cli/outputs.h): no output may
// replace an input (by name, symlink or hard link) without --force, no two
// outputs may share a file, and bad option values are usage errors (exit 2)
// that name the option. A run killed while it writes leaves nothing.
#include "support/test_support.h"

#include <litbake/export.h>
#include <litbake/generate.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <csignal>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using litbake::test::ChildResult;
using litbake::test::slurp;

namespace {

struct Dir : litbake::test::TestDir {
  Dir() : TestDir("outputs") {}
};

ChildResult cli(const Dir& d, std::vector<std::string> args) { return litbake::test::run_cli(d, std::move(args)); }

// One line on stderr, "litbake: error: ...", mentioning `needle`.
void expect_one_error_line(const ChildResult& r, const std::string& needle) {
  EXPECT_EQ(r.err.rfind("litbake: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

std::string torus_copy(const Dir& d) {
  const std::string p = d / "torus.ply";
  fs::copy_file(litbake::test::project_path("meshes/torus.ply"), p);
  return p;
}

}  // namespace

TEST(CliOutputs, RenderRefusesToReplaceItsInputByNameSymlinkOrHardLink) {
  Dir d;
  const std::string mesh = torus_copy(d);
  const std::string before = slurp(mesh);
  // The same file under a .png name: a symlink and a hard link.
  fs::create_symlink(mesh, d / "sym.png");
  fs::create_hard_link(mesh, d / "hard.png");
  for (const std::string& out : {d / "sym.png", d / "hard.png"}) {
    ChildResult r = cli(d, {"render", mesh, "-o", out, "-q"});
    EXPECT_EQ(r.exit_code, 1) << out;
    expect_one_error_line(r, "refusing to overwrite the input file");
    EXPECT_EQ(slurp(mesh), before);
  }
  // The scene is an input too.
  std::ofstream(d / "scene.png") << "{}";
  ChildResult r = cli(d, {"render", mesh, "-o", d / "scene.png", "--scene", d / "scene.png", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  expect_one_error_line(r, "refusing to overwrite the input file");
  EXPECT_EQ(slurp(d / "scene.png"), "{}");
  // --force allows it (the picture then replaces the link's target).
  r = cli(d, {"render", mesh, "-o", d / "hard.png", "--force", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(d / "hard.png").substr(1, 3), "PNG");
}

TEST(CliOutputs, RenderWritesOnlyPng) {
  Dir d;
  const std::string mesh = torus_copy(d);
  for (const char* name : {"x.jpg", "x.ply", "x", "torus.ply"}) {
    ChildResult r = cli(d, {"render", mesh, "-o", d / name, "-q"});
    EXPECT_EQ(r.exit_code, 2) << name;
    expect_one_error_line(r, "must end in .png");
  }
  EXPECT_EQ(d.entries(), (std::vector<std::string>{"stderr.txt", "stdout.txt", "torus.ply"}));
}

TEST(CliOutputs, PictureOptionValuesAreUsageErrors) {
  Dir d;
  const std::string mesh = torus_copy(d);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--size", "4294967297x1"}, "--size"},
      {{"--size", "0x0"}, "--size"},
      {{"--size", "16385x10"}, "--size"},
      {{"--size", "-5x10"}, "--size"},
      {{"--size", "10x10x"}, "--size"},
      {{"--size", "10"}, "--size"},
      {{"--camera", "nan,0,0,0,0,-1,0,1,0"}, "--camera"},
      {{"--camera", "0,0,inf,0,0,-1,0,1,0"}, "--camera"},
      {{"--camera", "0,0,1,0,0,-1,0,1"}, "--camera"},           // 8 numbers
      {{"--camera", "0,0,1,0,0,-1,0,1,0,4"}, "--camera"},       // 10 numbers
      {{"--camera", "0,0,1e39,0,0,-1,0,1,0"}, "--camera"},      // beyond float
      {{"--camera", "0,0,1,0,0,1,0,1,0"}, "--camera"},          // eye == target
      {{"--camera", "0,0,1,0,0,-1,0,0,1"}, "--camera"},         // up parallel to the view
      {{"--camera", "0,0,1,,0,-1,0,1,0"}, "--camera"},          // empty item
      {{"--background", "2,0,0"}, "--background"},
      {{"--background", "0,0,nan"}, "--background"},
      {{"--background", "0,0"}, "--background"},
  };
  for (const auto& [opts, option] : cases) {
    std::vector<std::string> args = {"render", mesh, "-o", d / "x.png", "-q"};
    args.insert(args.end(), opts.begin(), opts.end());
    ChildResult r = cli(d, args);
    EXPECT_EQ(r.exit_code, 2) << opts[0] << " " << opts[1];
    expect_one_error_line(r, option);
    EXPECT_FALSE(fs::exists(d / "x.png"));
  }
}

TEST(CliOutputs, CompareRefusesAReportFileThatIsAnInput) {
  Dir d;
  fs::create_directories(d.path / "report");
  // A PLY mesh named like a report file (litbake sniffs the content).
  const std::string mesh = d / "report/report.json";
  fs::copy_file(litbake::test::project_path("meshes/torus.ply"), mesh);
  fs::copy_file(litbake::test::project_path("meshes/torus.ply"), d / "torus.ply");
  const std::string before = slurp(mesh);
  ChildResult r = cli(d, {"compare", mesh, "-o", (d.path / "report").string(), "-q", "--size", "64x48"});
  EXPECT_EQ(r.exit_code, 1);
  expect_one_error_line(r, "refusing to overwrite the input file");
  EXPECT_EQ(slurp(mesh), before);
  EXPECT_EQ(fs::directory_iterator(d.path / "report") == fs::directory_iterator(), false);
  std::size_t files = 0;
  for (auto it = fs::directory_iterator(d.path / "report"); it != fs::directory_iterator(); ++it) ++files;
  EXPECT_EQ(files, 1u);  // nothing but the input
  // A report folder that does not exist yet is made by compare.
  r = cli(d, {"compare", d / "torus.ply", "-o", (d.path / "new/report").string(), "-q", "--size", "64x48"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d.path / "new/report/report.md"));
}

// A run killed by a signal while it writes leaves no temporary and no
// partial output (remove_partial_outputs_on_signals in the CLI).
TEST(CliOutputs, KilledWhileWritingLeavesNothing) {
  Dir d;
  const std::string mesh = d / "big.ply";
  {
    litbake::BakedMesh big;
    const litbake::Mesh torus = litbake::make_torus(1000, 500);
    big.positions = torus.positions;
    big.triangles = torus.triangles;
    big.colors.assign(4 * torus.vertex_count(), 1.0f);
    ASSERT_TRUE(litbake::write_ply(mesh, big, {}).ok);
  }
  fs::create_directories(d.path / "out");
  for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGXFSZ}) {
    SCOPED_TRACE("signal " + std::to_string(sig));
    const pid_t pid = ::fork();
    if (pid == 0) {
      for (int s : {SIGTERM, SIGINT, SIGHUP, SIGXFSZ}) ::signal(s, SIG_DFL);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      // ASCII with float colours: a slow write, so the signal lands in it.
      ::execl(LITBAKE_CLI, LITBAKE_CLI, "bake", mesh.c_str(), "-o", (d.path / "out/lit.ply").c_str(), "-q",
              "--ascii", "--colors", "float", "--write-normals", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Wait until the temporary exists, then kill.
    bool seen = false;
    for (int i = 0; i < 3000 && !seen; ++i) {
      for (const auto& e : fs::directory_iterator(d.path / "out"))
        if (e.path().filename().string().find(".litbake-") != std::string::npos) seen = true;
      if (!seen) ::usleep(2000);
    }
    ASSERT_TRUE(seen) << "the bake never started writing";
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
    EXPECT_EQ(WTERMSIG(status), sig);
    for (const auto& e : fs::directory_iterator(d.path / "out")) ADD_FAILURE() << "left behind: " << e.path();
  }
}

TEST(CliOutputs, BakeStatsIsGuardedLikeTheOutput) {
  Dir d;
  const std::string mesh = torus_copy(d);
  const std::string before = slurp(mesh);
  // --stats naming the input (by name and through links), or the output.
  fs::create_symlink(mesh, d / "link.json");
  fs::create_hard_link(mesh, d / "hard.json");
  for (const std::string& stats : {mesh, d / "link.json", d / "hard.json"}) {
    ChildResult r = cli(d, {"bake", mesh, "-o", d / "out.ply", "--stats", stats, "-q"});
    EXPECT_EQ(r.exit_code, 1) << stats;
    expect_one_error_line(r, "--stats: refusing to overwrite the input file");
    EXPECT_EQ(slurp(mesh), before);
    EXPECT_FALSE(fs::exists(d / "out.ply"));
  }
  ChildResult r = cli(d, {"bake", mesh, "-o", d / "out.ply", "--stats", d / "out.ply", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  expect_one_error_line(r, "two outputs cannot share a file");
  EXPECT_FALSE(fs::exists(d / "out.ply"));
  // Even with --force two outputs never share a file; the scene is an input.
  std::ofstream(d / "scene.json") << "{}";
  r = cli(d, {"bake", mesh, "-o", d / "o.ply", "--stats", d / "o.ply", "--force", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  r = cli(d, {"bake", mesh, "-o", d / "scene.json", "--scene", d / "scene.json", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(slurp(d / "scene.json"), "{}");
  r = cli(d, {"bake", mesh, "-o", d / "o.ply", "--stats", d / "scene.json", "--scene", d / "scene.json", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  expect_one_error_line(r, "--stats: refusing to overwrite the input file");
  EXPECT_EQ(slurp(d / "scene.json"), "{}");
  // A good run writes complete JSON.
  r = cli(d, {"bake", mesh, "-o", d / "o.ply", "--stats", d / "s.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(slurp(d / "s.json").find("\"output_faces\": 2304"), std::string::npos);
}

TEST(CliOutputs, FailedStatsLeavesTheOutputAsItWas) {
  Dir d;
  const std::string mesh = torus_copy(d);
  // /dev/full accepts the open and fails the write: the run fails after the
  // mesh was written, so the mesh output must be put back.
  ChildResult r = cli(d, {"bake", mesh, "-o", d / "new.ply", "--stats", "/dev/full", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  expect_one_error_line(r, "/dev/full");
  EXPECT_FALSE(fs::exists(d / "new.ply")) << "a failed run kept its new output";
  std::ofstream(d / "old.ply") << "old content";
  r = cli(d, {"bake", mesh, "-o", d / "old.ply", "--stats", "/dev/full", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(slurp(d / "old.ply"), "old content");
  // A stats folder that does not exist is found before any work.
  r = cli(d, {"bake", mesh, "-o", d / "old.ply", "--stats", d / "missing/s.json", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(slurp(d / "old.ply"), "old content");
  EXPECT_EQ(d.entries(), (std::vector<std::string>{"old.ply", "stderr.txt", "stdout.txt", "torus.ply"}));
}

TEST(CliOutputs, BakeOptionValuesAreUsageErrors) {
  Dir d;
  const std::string mesh = torus_copy(d);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--shading", "crease", "--crease-angle", "nan"}, "--crease-angle"},
      {{"--shading", "crease", "--crease-angle", "-1"}, "--crease-angle"},
      {{"--shading", "crease", "--crease-angle", "181"}, "--crease-angle"},
      {{"--ao", "4", "--ao-distance", "1e-300"}, "--ao-distance"},
      {{"--ao", "4", "--ao-distance", "nan"}, "--ao-distance"},
      {{"--ao", "4", "--ao-distance", "0"}, "--ao-distance"},
      {{"--hdr"}, "--hdr"},
      {{"--write-ao"}, "--write-ao"},
      {{"--threads", "-1"}, "--threads"},
  };
  for (const auto& [opts, option] : cases) {
    std::vector<std::string> args = {"bake", mesh, "-o", d / "x.ply", "-q"};
    args.insert(args.end(), opts.begin(), opts.end());
    ChildResult r = cli(d, args);
    EXPECT_EQ(r.exit_code, 2) << opts[0];
    EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(d / "x.ply"));
  }
  // The smallest positive float is a valid AO distance.
  ChildResult r = cli(d, {"bake", mesh, "-o", d / "x.ply", "-q", "--ao", "2", "--ao-distance", "1.2e-38"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CliOutputs, EveryOutputNameTheFileSystemTakesIsWritten) {
  Dir d;
  const std::string mesh = torus_copy(d);
  const long max = ::pathconf(d.path.c_str(), _PC_NAME_MAX);
  ASSERT_GT(max, 20);
  // Every length the file system takes is written, the longest included (the
  // temporary beside it then carries a shortened name); nothing else is left.
  // One byte longer: refused up front, naming the limit.
  for (std::size_t length : {std::size_t(max) - 20, std::size_t(max) - 16, std::size_t(max) - 15, std::size_t(max)}) {
    const std::string name = std::string(length - 4, 'a') + ".ply";
    SCOPED_TRACE(length);
    ChildResult r = cli(d, {"bake", mesh, "-o", d / name, "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(d.path / name));
    EXPECT_EQ(slurp(d / name).rfind("ply\n", 0), 0u);
    fs::remove(d.path / name);
  }
  EXPECT_EQ(d.entries(), (std::vector<std::string>{"stderr.txt", "stdout.txt", "torus.ply"}));
  const std::string long_name = std::string(std::size_t(max) + 1 - 4, 'b') + ".ply";
  ChildResult r = cli(d, {"bake", mesh, "-o", d / long_name, "-q"});
  EXPECT_EQ(r.exit_code, 1);
  expect_one_error_line(r, "file name too long (" + std::to_string(max + 1) + " bytes; at most " + std::to_string(max) + ")");
}

// A modelview the renderer or the lighting cannot invert is the scene's
// fault: a one-line error naming the scene file, never a crash (Embree
// asserts on the NaN rays a singular view would give).
TEST(CliOutputs, SingularViewsAreTheScenesFault) {
  Dir d;
  const std::string mesh = torus_copy(d);
  const std::vector<std::string> matrices = {
      "[1,0,0,0, 0,0,0,0, 0,0,1,0, 0,0,0,1]",                // a zero column
      "[0,0,0,0, 0,0,0,0, 0,0,0,0, 0,0,0,0]",                // all zero
      "[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,0]",                // w row 0
      "[1e-30,0,0,0, 0,1e-30,0,0, 0,0,1e-30,0, 0,0,0,1]",    // scale 1e-30: determinant 1e-90 underflows in float
  };
  for (const std::string& m : matrices) {
    SCOPED_TRACE(m);
    std::ofstream(d / "view.json") << "{\"modelview\": " << m << "}";
    ChildResult r = cli(d, {"render", mesh, "-o", d / "x.png", "--scene", d / "view.json", "-q"});
    EXPECT_EQ(r.exit_code, 1);
    expect_one_error_line(r, "litbake: error: " + (d / "view.json") + ": ");
    // The lighting needs only the inverse transpose of the upper 3x3 (normals,
    // OpenGL 2.1 section 2.11.3) and handles a projective w row: the first
    // two matrices cannot light, the w-row-0 and 1e-30 ones bake.
    r = cli(d, {"bake", mesh, "-o", d / "x.ply", "--scene", d / "view.json", "-q"});
    if (&m - &matrices[0] < 2) {
      EXPECT_EQ(r.exit_code, 1);
      expect_one_error_line(r, "litbake: error: " + (d / "view.json") + ": ");
    }
    fs::remove(d / "x.ply");
    EXPECT_FALSE(fs::exists(d / "x.png"));
    EXPECT_FALSE(fs::exists(d / "x.ply"));
  }
  // An eye beyond Embree's range through --camera.
  // An eye far away: 1e30 is refused while parsing (its distance to the
  // target overflows float), 1e19 by the renderer (beyond Embree's range).
  ChildResult r = cli(d, {"render", mesh, "-o", d / "x.png", "-q", "--camera", "0,0,1e30,0,0,0,0,1,0"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_error_line(r, "--camera");
  r = cli(d, {"render", mesh, "-o", d / "x.png", "-q", "--camera", "0,0,1e19,0,0,0,0,1,0"});
  EXPECT_EQ(r.exit_code, 1);
  expect_one_error_line(r, "litbake: error: --camera: ");
  EXPECT_FALSE(fs::exists(d / "x.png"));
}

// Coordinates Embree cannot trace from are an error, not an abort.
TEST(CliOutputs, CoordinatesBeyondEmbreesRangeAreAnError) {
  Dir d;
  std::ofstream(d / "far.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1e19 0 0\nf 1 2 3\nf 1 2 4\n";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"bake", d / "far.obj", "-o", d / "x.ply", "--shadows", "-q"},
        std::vector<std::string>{"bake", d / "far.obj", "-o", d / "x.ply", "--ao", "4", "-q"},
        std::vector<std::string>{"render", d / "far.obj", "-o", d / "x.png", "-q", "--size", "16x12"}}) {
    ChildResult r = cli(d, args);
    EXPECT_EQ(r.exit_code, 1) << args[0] << "\n" << r.err;
    expect_one_error_line(r, "beyond +-1e18");
    EXPECT_FALSE(fs::exists(d / "x.ply"));
    EXPECT_FALSE(fs::exists(d / "x.png"));
  }
  // Without rays the same mesh bakes, from OBJ and from OFF: the limit is
  // the rays', not a reader's.
  ChildResult r = cli(d, {"bake", d / "far.obj", "-o", d / "x.ply", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::ofstream(d / "far.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1e19 0 0\n3 0 1 2\n3 0 1 3\n";
  r = cli(d, {"bake", d / "far.off", "-o", d / "y.ply", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "y.ply"));
  r = cli(d, {"bake", d / "far.off", "-o", d / "z.ply", "--shadows", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  expect_one_error_line(r, "beyond +-1e18");
  EXPECT_FALSE(fs::exists(d / "z.ply"));
}
