// tests/io/test_write_text.cpp: write_text_file, remove_partial_outputs_on_signals
// and RemoveOnSignal (litbake/export.h). The text lands whole, atomically
// (a failed write leaves the old file and no temporary); the signal
// handlers run in child processes (fork), which end by the signal, and the
// parent looks at what they left.
#include <litbake/export.h>

#include "base/atomic_file.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using namespace litbake;
using litbake::test::slurp;
using litbake::test::TestDir;
namespace fs = std::filesystem;

using Names = std::vector<std::string>;

void write_raw(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
}

// The wait status of a child that runs `body` and then exits with its
// return value.
int run_in_child(const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(body());
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

::testing::AssertionResult killed_by(int status, int sig) {
  if (WIFSIGNALED(status) && WTERMSIG(status) == sig) return ::testing::AssertionSuccess();
  if (WIFSIGNALED(status)) return ::testing::AssertionFailure() << "killed by signal " << WTERMSIG(status);
  return ::testing::AssertionFailure() << "exited with " << WEXITSTATUS(status);
}

::testing::AssertionResult exited_with(int status, int code) {
  if (WIFEXITED(status) && WEXITSTATUS(status) == code) return ::testing::AssertionSuccess();
  if (WIFSIGNALED(status)) return ::testing::AssertionFailure() << "killed by signal " << WTERMSIG(status);
  return ::testing::AssertionFailure() << "exited with " << WEXITSTATUS(status);
}

constexpr int kSignals[] = {SIGTERM, SIGINT, SIGHUP, SIGXFSZ};

// In a child: every signal the handlers take back to its default action.
void default_signals() {
  for (int s : kSignals) ::signal(s, SIG_DFL);
}

// The wait status of a child that, with `before` done, installs the
// handlers, guards `path` and raises `sig`; it exits with 0 where it lives
// on.
int guard_and_raise(const std::string& path, int sig, const std::function<void()>& before = {}) {
  return run_in_child([&] {
    default_signals();
    if (before) before();
    remove_partial_outputs_on_signals();
    RemoveOnSignal guard(path);
    std::raise(sig);
    return 0;
  });
}

}  // namespace

TEST(WriteTextFile, WritesTheBytesExactly) {
  TestDir d("write-text");
  const char raw[] = "{\"a\": 1}\r\nline two\0after a NUL, then UTF-8: \xC3\xA9, and no final newline";
  const std::string text(raw, sizeof raw - 1);
  ASSERT_TRUE(write_text_file(d / "report.json", text).ok);
  EXPECT_EQ(slurp(d / "report.json"), text);
  EXPECT_EQ(d.entries(), Names{"report.json"});  // no temporary left
  // An empty text is an empty file.
  ASSERT_TRUE(write_text_file(d / "empty.txt", "").ok);
  EXPECT_TRUE(fs::exists(d / "empty.txt"));
  EXPECT_EQ(fs::file_size(d / "empty.txt"), 0u);
  // A text beyond the writer's 1 MiB buffer.
  std::string big(3 * (1 << 20) + 17, 'x');
  for (std::size_t i = 0; i < big.size(); i += 4093) big[i] = char('a' + i % 26);
  ASSERT_TRUE(write_text_file(d / "big.txt", big).ok);
  EXPECT_EQ(slurp(d / "big.txt"), big);
}

TEST(WriteTextFile, ReplacesAnExistingFileWhole) {
  TestDir d("write-text-replace");
  write_raw(d / "out.txt", std::string(1000, 'o'));
  ASSERT_TRUE(write_text_file(d / "out.txt", "short").ok);
  EXPECT_EQ(slurp(d / "out.txt"), "short");
  EXPECT_EQ(d.entries(), Names{"out.txt"});
}

TEST(WriteTextFile, NewFilesGetTheUsualPermissions) {
  TestDir d("write-text-mode");
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ASSERT_TRUE(write_text_file(d / "m.txt", "m").ok);
  struct stat st {};
  ASSERT_EQ(::stat((d / "m.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666u & ~mask);
}

TEST(WriteTextFile, FailuresSayWhyAndLeaveNothing) {
  TestDir d("write-text-fail");
  Status s = write_text_file(d / "no-such-dir/x.txt", "x");
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message.rfind("cannot create a file in " + (d.path / "no-such-dir").string() + ": ", 0), 0u)
      << s.message;
  fs::create_directory(d.path / "folder");
  s = write_text_file(d / "folder", "x");
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "is a directory");
  EXPECT_TRUE(fs::is_directory(d.path / "folder"));
  EXPECT_TRUE(fs::is_empty(d.path / "folder"));
  // Devices are written directly, and their errors reported.
  EXPECT_TRUE(write_text_file("/dev/null", "x").ok);
  s = write_text_file("/dev/full", "x");
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "write failed: No space left on device");
  EXPECT_EQ(d.entries(), Names{"folder"});
}

TEST(WriteTextFile, AWriterThatThrowsLeavesTheOldFileAndNoTemporary) {
  // A writer's body that throws part way (a chunk's buffer out of memory,
  // say): the exception reaches the caller, the target keeps its bytes and
  // the temporary goes.
  TestDir d("write-throws");
  const std::string target = d / "out.ply";
  write_raw(target, "old contents");
  bool thrown = false;
  try {
    (void)detail::write_atomically(target, [](std::FILE* f) -> bool {
      std::fputs("partial", f);
      throw std::bad_alloc();
    });
  } catch (const std::bad_alloc&) {
    thrown = true;
  }
  EXPECT_TRUE(thrown);
  EXPECT_EQ(slurp(target), "old contents");
  EXPECT_EQ(d.entries(), Names{"out.ply"});
}

TEST(WriteTextFile, AFailedWriteKeepsTheOldFile) {
  // A file size limit (RLIMIT_FSIZE) with SIGXFSZ ignored makes the write
  // fail with EFBIG part way: the target keeps its bytes and the temporary
  // goes.
  TestDir d("write-text-efbig");
  const std::string target = d / "out.txt";
  write_raw(target, "old contents");
  const std::string text(1 << 16, 'n');
  const int status = run_in_child([&] {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return 10;
    const Status s = write_text_file(target, text);
    if (s.ok) return 11;
    return s.message == "write failed: File too large" ? 0 : 12;
  });
  EXPECT_TRUE(exited_with(status, 0));
  EXPECT_EQ(slurp(target), "old contents");
  EXPECT_EQ(d.entries(), Names{"out.txt"});
}

// ---------------------------------------------------------------------------
// remove_partial_outputs_on_signals and RemoveOnSignal

TEST(RemoveOnSignal, AGuardedFileGoesWhenASignalEndsTheProgram) {
  for (int sig : kSignals) {
    SCOPED_TRACE("signal " + std::to_string(sig));
    TestDir d("remove-on-signal");
    const std::string path = d / "backup.ply";
    write_raw(path, "kept during the run");
    EXPECT_TRUE(killed_by(guard_and_raise(path, sig), sig));
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(d.entries(), Names{});
  }
}

TEST(RemoveOnSignal, OnlyWhileTheGuardLives) {
  TestDir d("remove-on-signal-scope");
  const std::string gone = d / "gone.txt", kept = d / "kept.txt";
  write_raw(gone, "g");
  write_raw(kept, "k");
  const int status = run_in_child([&] {
    default_signals();
    remove_partial_outputs_on_signals();
    { RemoveOnSignal ended(kept); }
    RemoveOnSignal guard(gone);
    std::raise(SIGTERM);
    return 20;
  });
  EXPECT_TRUE(killed_by(status, SIGTERM));
  EXPECT_FALSE(fs::exists(gone));
  EXPECT_EQ(slurp(kept), "k");
}

TEST(RemoveOnSignal, NothingWithoutTheHandlers) {
  TestDir d("remove-on-signal-none");
  const std::string path = d / "a.txt";
  write_raw(path, "a");
  const int status = run_in_child([&] {
    default_signals();
    RemoveOnSignal guard(path);
    std::raise(SIGTERM);
    return 20;
  });
  EXPECT_TRUE(killed_by(status, SIGTERM));
  EXPECT_EQ(slurp(path), "a");
}

TEST(RemoveOnSignal, SignalsTheProgramHandlesOrIgnoresAreLeftAlone) {
  TestDir d("remove-on-signal-own");
  const std::string path = d / "a.txt";
  write_raw(path, "a");
  // Ignored before the handlers are installed: still ignored, the file stays.
  EXPECT_TRUE(exited_with(guard_and_raise(path, SIGTERM, [] { ::signal(SIGTERM, SIG_IGN); }), 0));
  EXPECT_EQ(slurp(path), "a");
  // The program's own handler stays its handler.
  const int status = guard_and_raise(path, SIGINT, [] { ::signal(SIGINT, [](int) { ::_exit(42); }); });
  EXPECT_TRUE(exited_with(status, 42));
  EXPECT_EQ(slurp(path), "a");
}

TEST(RemoveOnSignal, AtMostSixtyFourFilesAreTracked) {
  TestDir d("remove-on-signal-64");
  std::vector<std::string> paths;
  for (int i = 0; i < 65; ++i) {
    std::string name = "f";  // appended: `"f" + std::string` trips GCC 12's bogus -Wrestrict
    name += std::to_string(i);
    paths.push_back(d / name);
    write_raw(paths.back(), "x");
  }
  const int status = run_in_child([&] {
    default_signals();
    remove_partial_outputs_on_signals();
    std::vector<std::unique_ptr<RemoveOnSignal>> guards;
    for (const std::string& p : paths) guards.push_back(std::make_unique<RemoveOnSignal>(p));
    std::raise(SIGHUP);
    return 20;
  });
  EXPECT_TRUE(killed_by(status, SIGHUP));
  for (int i = 0; i < 64; ++i) EXPECT_FALSE(fs::exists(paths[std::size_t(i)])) << i;
  EXPECT_TRUE(fs::exists(paths[64]));  // no slot was left for the 65th
}

TEST(RemoveOnSignal, AWriteInProgressLeavesNoTemporary) {
  // A write past the file size limit raises SIGXFSZ inside write_text_file:
  // the handler deletes its temporary, and the target never appears.
  TestDir d("remove-on-signal-write");
  const std::string target = d / "stats.json";
  const std::string text(1 << 21, 's');
  const int status = run_in_child([&] {
    default_signals();
    remove_partial_outputs_on_signals();
    const rlimit limit{8192, 8192};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return 10;
    const Status s = write_text_file(target, text);
    return s.ok ? 11 : 12;  // not reached: SIGXFSZ ends the child
  });
  EXPECT_TRUE(killed_by(status, SIGXFSZ));
  EXPECT_EQ(d.entries(), Names{});
}
