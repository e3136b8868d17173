// cli/main.cpp: the litbake command-line program. It parses arguments, calls the library
// and prints; all the work is in the library (include/litbake/). Each
// subcommand is in its own cmd_*.cpp.
#include "commands.h"

#include <litbake/export.h>
#include <litbake/version.h>

#include <cstdio>
#include <new>
#include <vector>

namespace litbake::cli {

int error(const std::string& file, const std::string& reason) {
  if (file.empty()) std::fprintf(stderr, "litbake: error: %s\n", shown(reason).c_str());
  else std::fprintf(stderr, "litbake: error: %s: %s\n", shown(file).c_str(), shown(reason).c_str());
  return kExitError;
}

int usage_error(const std::string& command, const std::string& reason) {
  std::fprintf(stderr, "litbake: error: %s (see litbake %s --help)\n", shown(reason).c_str(), command.c_str());
  return kExitUsage;
}

void print_warnings(const std::string& file, const litbake::Warnings& warnings, std::size_t limit) {
  for (std::size_t i = 0; i < warnings.size() && i < limit; ++i) {
    const litbake::Warning& w = warnings[i];
    std::fprintf(stderr, "litbake: warning: %s: %s\n", shown(w.file.empty() ? file : w.file).c_str(),
                 shown(w.message).c_str());
  }
  if (warnings.size() > limit)
    std::fprintf(stderr, "litbake: warning: %s: ... and %zu more warnings\n", shown(file).c_str(),
                 warnings.size() - limit);
}

void print_idle(const std::vector<OptionError>& idle) {
  for (const OptionError& i : idle)
    std::fprintf(stderr, "litbake: warning: %s\n", shown(idle_text(i, OptionStyle::cli)).c_str());
}

}  // namespace litbake::cli

int main(int argc, char** argv) {
  using namespace litbake::cli;
  CLI::App app{"litbake: bakes OpenGL fixed-function lighting into mesh vertex colours"};
  app.set_version_flag("--version", std::string("litbake ") + LITBAKE_VERSION_STRING);
  app.require_subcommand(1);
  // A run killed while writing leaves no temporary behind (docs/robustness.md).
  litbake::remove_partial_outputs_on_signals();

  const std::vector<Command> commands = {
      add_bake_command(app),
      add_info_command(app),
      add_render_command(app),
      add_compare_command(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "litbake: error: %s (see litbake --help)\n", shown(e.what()).c_str());
    return kExitUsage;
  }
  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    // The library reports failures as Status; what escapes as an exception
    // is named after the file the command works on (read when it escapes:
    // the command sets it), never with the exception's own text (a standard
    // library message means nothing to a user).
    const auto subject = [&c] { return c.subject ? *c.subject : std::string(); };
    try {
      return c.run();
    } catch (const std::bad_alloc&) {
      return error(subject(), kOutOfMemory);
    } catch (const std::exception&) {
      return error(subject(), "cannot be processed: internal error (please report it with this file)");
    }
  }
  return kExitUsage;
}
