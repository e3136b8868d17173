// cli/commands.h: the litbake program's subcommands. Each lives in its own file and
// registers itself on the root CLI11 app; main.cpp only lists them.
#pragma once

#include <litbake/options.h>
#include <litbake/status.h>

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace litbake::cli {

constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

// What a run that ran out of memory says about its input.
constexpr const char* kOutOfMemory = "out of memory (the input needs more memory than this machine has)";

// Text the program prints: escape_controls (status.h), so that every line
// it prints stays one line, whatever a file name or a file's text holds.
inline std::string shown(std::string_view text) { return escape_controls(text); }

// Prints "litbake: error: <file>: <reason>" (or without the file) and
// returns kExitError.
int error(const std::string& file, const std::string& reason);

// A usage error found after parsing (a bad value of a valid option, options
// that contradict each other): prints "litbake: error: <reason> (see litbake
// <command> --help)" and returns kExitUsage, as CLI11's own parse errors do.
int usage_error(const std::string& command, const std::string& reason);

// Prints warnings as "litbake: warning: <file>: <text>", <file> being the
// one the warning names (an OBJ's MTL) or else `file`, at most `limit` of
// them, then one line saying how many more there were.
void print_warnings(const std::string& file, const litbake::Warnings& warnings, std::size_t limit = 5);

// Prints each option that cannot change the output (idle_options) as
// "litbake: warning: --up has no effect without --lights auto".
void print_idle(const std::vector<OptionError>& idle);

struct Command {
  CLI::App* app = nullptr;       // the subcommand, to test whether it was chosen
  std::function<int()> run;      // runs it after parsing
  const std::string* subject = nullptr;  // the file it works on, named by errors that escape `run`
};

Command add_bake_command(CLI::App& root);
Command add_info_command(CLI::App& root);
Command add_render_command(CLI::App& root);
Command add_compare_command(CLI::App& root);

}  // namespace litbake::cli
