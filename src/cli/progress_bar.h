// cli/progress_bar.h: the progress bars of long work on stderr: each stage
// of a bake that reports progress (BakeOptions::progress), the files of a
// batch, render's rows, compare's variants. Drawn only where the run wants
// them (progress_wanted: not -q or --no-progress, and stderr is a
// terminal), and only once the work has run for a second.
#pragma once

#include <litbake/bake.h>

#include <unistd.h>

#include <cstdio>
#include <string>

namespace litbake::cli {

inline bool progress_wanted(bool quiet, bool no_progress) {
  return !quiet && !no_progress && ::isatty(::fileno(stderr));
}

struct ProgressBar {
  std::string label;       // "rays:", "render:", "compare:"
  std::FILE* out = stderr;
  bool drawn = false;
  // `note`: what follows the percentage, e.g. "1.23 Mrays/s" ("": nothing).
  void update(double done, double total, double elapsed_s, const std::string& note = "") {
    if (elapsed_s < 1.0 && !drawn) return;
    const double frac = total > 0.0 ? done / total : 1.0;
    const double left = done > 0.0 ? elapsed_s * (total - done) / done : 0.0;
    const int width = 30, fill = int(frac * width + 0.5);
    std::fprintf(out, "\r  %-10s[%.*s%*s] %3d%%  %s%s%.0f s left ", label.c_str(), fill,
                 "##############################", width - fill, "", int(frac * 100.0 + 0.5), note.c_str(),
                 note.empty() ? "" : "  ", left);
    std::fflush(out);
    drawn = true;
  }
  // Ends the line of a drawn bar; the next update starts a new one.
  void finish() {
    if (drawn) std::fprintf(out, "\n");
    drawn = false;
  }
};

// The bar of a bake's stages, fed by BakeOptions::progress (from the bake's
// worker thread, never two calls at once): a bar per stage, labelled as the
// stage list labels it ("rays:", "fit solve:"), and in a refinement pass
// N > 0 "refine pass N <stage>:" ("refine pass N:" for the refine stage
// itself). The rays stage also shows its rate in Mrays/s.
struct StageBar {
  ProgressBar bar;
  bool started = false;
  Stage stage = Stage::load;
  std::size_t pass = 0;

  static std::string label_of(const BakeProgress& p) {
    const std::string name = stage_info(p.stage).label;
    if (p.pass == 0) return name + ":";
    const std::string refine = "refine pass " + std::to_string(p.pass);
    return p.stage == Stage::refine ? refine + ":" : refine + " " + name + ":";
  }

  void update(const BakeProgress& p) {
    if (!started || p.stage != stage || p.pass != pass) {
      bar.finish();
      bar.label = label_of(p);
      stage = p.stage;
      pass = p.pass;
      started = true;
    }
    std::string note;
    if (p.stage == Stage::rays && p.elapsed_s > 0.0) {
      char text[32];
      std::snprintf(text, sizeof text, "%.2f Mrays/s", double(p.done) / p.elapsed_s * 1e-6);
      note = text;
    }
    bar.update(double(p.done), double(p.total), p.elapsed_s, note);
  }
  void finish() {
    bar.finish();
    started = false;
  }
};

}  // namespace litbake::cli
