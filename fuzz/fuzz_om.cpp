// libFuzzer target: litbake's reader of OpenMesh's .om format (io/om_read.cpp;
// half-edge topology of version 2.x, vertex index lists before 2.0, custom
// properties, positions and normals as floats or doubles, 8-bit colours).
// The input is read as .om whatever its first bytes (load_mesh_as).
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace litbake;
  fuzz::MemFile f(data, size);
  Mesh m;
  Warnings w;
  const Status s = load_mesh_as(f.path(), "om", m, w);
  fuzz::check_loaded(s, m);
  return 0;
}
