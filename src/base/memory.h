// base/memory.h: how much memory this process may use, for estimates made
// before allocating (the bake's, bake/engine.cpp). Internal.
#pragma once

#include <cstdint>
#include <string>

namespace litbake::detail {

// The least of: the machine's physical memory, the address space left under
// RLIMIT_AS (its soft limit less what the process has mapped), RLIMIT_DATA,
// and the cgroup's memory.max (cgroup v2). Bytes; UINT64_MAX where none is
// known.
std::uint64_t memory_available();

// "3.6 GB", "115 GB", "512 MB": bytes for a message, in TB, GB or MB, with
// one decimal below 10 GB or 10 TB, whole units from 10 up (no exponent).
std::string memory_text(double bytes);

}  // namespace litbake::detail
