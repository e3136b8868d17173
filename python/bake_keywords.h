// python/bake_keywords.h: litbake.bake's keywords, the CLI's bake options
// with the same names in snake_case (option_keyword, options.h), read into
// BakeOptions. The values' types are checked here; every range and
// dependency is the library's validate() (litbake.Error with its message
// in keyword style: "max_error: must be 0 (off) or ..., got nan").
#pragma once

#include "arrays.h"

#include <litbake/bake.h>

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

namespace litbake_python {

// What one call's keywords give.
struct BakeKeywords {
  litbake::BakeOptions options;
  std::vector<std::string> given;  // the options given (their CLI names, "max-error"), for idle_options
  py::object progress;             // None or the callable(stage, pass, done, total, elapsed)
};

// Which call the keywords are for: litbake.bake (arrays) or
// litbake.bake_file (files), which also takes the CLI's options of how the
// file is read and written (texture, ascii, write_normals, force,
// read_outside_folder).
enum class KeywordsFor { bake, bake_file };

// Reads and checks the keywords of one call; an unknown keyword raises
// TypeError, a bad value litbake.Error. For bake, write_ao, when not given,
// is ao > 0 (the AO factors are returned whenever they are computed); for
// bake_file it is the CLI's (off unless given).
BakeKeywords bake_keywords(const py::kwargs& kwargs, KeywordsFor call = KeywordsFor::bake);

// Every keyword of the call, in the order of the CLI's help, progress last
// (litbake.bake_keywords, litbake.bake_file_keywords); bake_keyword_names
// joins them with ", ".
std::vector<std::string> bake_keyword_list(KeywordsFor call = KeywordsFor::bake);
std::string bake_keyword_names(KeywordsFor call = KeywordsFor::bake);

// Calls a progress callable from the bake's worker threads (never two at
// once) with the GIL held: stage (its name in the stage list, "rays",
// "fit_solve"), pass, done, total, elapsed seconds. The first exception it
// raises ends the calls; rethrow() raises it once the bake is over.
class ProgressRelay {
 public:
  explicit ProgressRelay(py::object callback) : callback_(std::move(callback)) {}
  ProgressRelay(const ProgressRelay&) = delete;
  ProgressRelay& operator=(const ProgressRelay&) = delete;
  void attach(litbake::BakeOptions& options);
  void rethrow();

 private:
  void call(const litbake::BakeProgress& p);
  py::object callback_;
  std::unique_ptr<py::error_already_set> error_;
};

}  // namespace litbake_python
