// Shared helpers for the test programs.
#pragma once

#include <gtest/gtest.h>

#include <litbake/scene.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace litbake::test {

// Whether this program is built with AddressSanitizer (GCC defines
// __SANITIZE_ADDRESS__, clang answers __has_feature): its shadow memory
// needs more address space than an RLIMIT_AS a test would set.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

// ../shared/meshes beside the project, or "" when it is absent.
// A 1 x 1 rectangle light with light 0's colours, centred at `centre`,
// its edges along x and y.
inline Light unit_rectangle_light(const glm::vec3& centre) {
  Light l = Light::light0();
  l.position = glm::vec4(centre, 1.0f);
  l.area.shape = LightShape::rectangle;
  l.area.u = {1, 0, 0};
  l.area.v = {0, 1, 0};
  return l;
}

inline std::string shared_meshes() {
  std::filesystem::path p(LITBAKE_SHARED_MESHES);
  return std::filesystem::is_directory(p) ? p.lexically_normal().string() : std::string();
}

inline std::string project_path(const std::string& rel) {
  return (std::filesystem::path(LITBAKE_SOURCE_DIR) / rel).string();
}

// Path of a shared mesh; the calling test must GTEST_SKIP when it is empty.
inline std::string shared_mesh(const std::string& rel) {
  const std::string root = shared_meshes();
  if (root.empty()) return {};
  return (std::filesystem::path(root) / rel).string();
}

// A whole file's bytes ("" when it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

struct ChildResult {
  int exit_code = -1;  // -signal when killed
  std::string out, err;
};

// Runs argv (argv[0] a path) in a child process with stdout and stderr
// written to files (an empty out_path leaves stdout inherited) and returns
// what it printed. `in_child` runs in the child just before exec (rlimits,
// dropping root).
inline ChildResult run_child(const std::vector<std::string>& argv, const std::string& out_path,
                             const std::string& err_path, const std::function<void()>& in_child = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!out_path.empty()) ::dup2(::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666), 1);
    ::dup2(::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666), 2);
    if (in_child) in_child();
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ChildResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  if (!out_path.empty()) r.out = slurp(out_path);
  r.err = slurp(err_path);
  return r;
}

// A fresh folder for the running test,
// <tmp>/litbake-<tag>-<pid>-<test name>, removed with everything in it when
// the object goes. ctest runs every test in its own process, two at a time,
// so a folder shared by name between tests (or by two test runs) would be
// removed under another test's feet.
struct TestDir {
  std::filesystem::path path;
  explicit TestDir(const std::string& tag) {
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = test ? test->name() : "none";
    std::replace(name.begin(), name.end(), '/', '_');  // a TEST_P's "Name/3"
    path = std::filesystem::temp_directory_path() / ("litbake-" + tag + "-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TestDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TestDir(const TestDir&) = delete;
  TestDir& operator=(const TestDir&) = delete;
  std::string operator/(const std::string& name) const { return (path / name).string(); }
  // The names in the folder, sorted (to prove nothing was left behind).
  std::vector<std::string> entries() const {
    std::vector<std::string> e;
    for (const auto& it : std::filesystem::directory_iterator(path)) e.push_back(it.path().filename().string());
    std::sort(e.begin(), e.end());
    return e;
  }
};

#ifdef LITBAKE_CLI
// Runs the litbake program with `args`, its stdout and stderr kept in `d`.
inline ChildResult run_cli(const TestDir& d, std::vector<std::string> args) {
  args.insert(args.begin(), LITBAKE_CLI);
  return run_child(args, d / "stdout.txt", d / "stderr.txt");
}
#endif

}  // namespace litbake::test

#define LITBAKE_REQUIRE_SHARED(var, rel)                                             \
  const std::string var = ::litbake::test::shared_mesh(rel);                         \
  if (var.empty()) GTEST_SKIP() << "../shared/meshes is absent: skipping (" rel ")"; \
  else if (!std::filesystem::exists(var)) GTEST_SKIP() << "missing shared mesh " rel
