// bench/bench_process.h: a program run as a child process with its standard
// output captured, for the benchmarks that time work in a fresh process
// (bench_load's loads, bench_library's bakes): a process whose memory has
// never been touched, as a program that does one bake meets it.
#pragma once

#include <string>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace bench {

// Runs `args` (args[0]: the program's path; the environment is this
// process's) and gives its standard output in `out`. True where it ran and
// exited with status 0.
inline bool run_captured(std::vector<std::string> args, std::string& out) {
  out.clear();
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return false;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buf, sizeof buf)) > 0;) out.append(buf, std::size_t(n));
  ::close(pipe_fds[0]);
  if (spawned != 0) return false;
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// This program's own path (/proc/self/exe), to run it again as a child.
inline std::string self_path() { return "/proc/self/exe"; }

}  // namespace bench
