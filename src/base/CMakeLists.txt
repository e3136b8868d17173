# base: what every other part may use: mapped and regular-file reading
# (file_data.h), the side-file rule (side_file.h), file identity
# (file_identity.h), the memory a process may use (memory.h), atomic
# writes, the path and weld rules, the floating-point environment, progress
# reporting, timing and warnings as JSON. It depends on no other part of litbake.
target_sources(litbake PRIVATE
  atomic_file.cpp
  memory.cpp
  side_file.cpp
  weld.cpp)
