// base/warning_json.h: a Warning in JSON (--stats, info --json, compare's
// report.json) is its warning_text: "<file>: <message>" when it is about
// another file than the input, else the message. Found by nlohmann::json
// through argument-dependent lookup, so `j["warnings"] = warnings` works.
#pragma once

#include <litbake/status.h>

#include <nlohmann/json.hpp>

namespace litbake {

inline void to_json(nlohmann::json& j, const Warning& w) { j = warning_text(w); }

}  // namespace litbake
