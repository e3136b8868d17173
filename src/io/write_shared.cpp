// io/write_shared.cpp: the public helpers of export.h that write no mesh:
// write_text_file (atomic, as the mesh writers) and the removal of partial
// outputs on signals (base/atomic_file.h).
#include <litbake/export.h>

#include "base/atomic_file.h"

#include <cstdio>
#include <string>

namespace litbake {

Status write_text_file(const std::string& path, const std::string& text) {
  return detail::write_atomically(path, [&](std::FILE* f) {
    return std::fwrite(text.data(), 1, text.size(), f) == text.size();
  });
}

void remove_partial_outputs_on_signals() { detail::remove_temporaries_on_signals(); }

RemoveOnSignal::RemoveOnSignal(const std::string& path) : slot_(detail::track_temporary(path)) {}
RemoveOnSignal::~RemoveOnSignal() { detail::untrack_temporary(slot_); }

}  // namespace litbake
