// base/atomic_file.h: atomic file output (a temporary file, then rename).
// Internal.
#pragma once

#include <litbake/status.h>

#include <cstdio>
#include <functional>
#include <string>

namespace litbake::detail {

// Calls `body` with a FILE* open on a temporary file beside `path`; when body
// succeeds and every byte reached the disk (fflush, fsync, fclose all
// succeed), renames it to `path`. On any failure the temporary is removed and
// `path` is untouched. `body` returns false on a write error it detected.
// Exported by a shared litbake for litbake_extras (docs/library.md).
[[gnu::visibility("default")]] Status write_atomically(const std::string& path, const std::function<bool(std::FILE*)>& body);

// Installs handlers for SIGTERM, SIGINT, SIGHUP and SIGXFSZ (only those whose
// disposition is the default) that delete the temporaries of writes in
// progress, then end the process with the same signal. For programs (the
// CLI calls it through litbake::remove_partial_outputs_on_signals); a
// library user decides about its own signals.
void remove_temporaries_on_signals();

// Tracks `path` for those handlers until untrack_temporary(handle); null when
// no slot is free or the path is too long.
void* track_temporary(const std::string& path);
void untrack_temporary(void* handle);

}  // namespace litbake::detail
