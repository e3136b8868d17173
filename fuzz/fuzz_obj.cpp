// libFuzzer target: the OBJ path (tinyobjloader + litbake's triangulation and
// checks). The fuzz build compiles tinyobjloader itself into the target
// (fuzz/tinyobj_impl.cpp) so that its parser is instrumented too.
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace litbake;
  fuzz::MemFile f(data, size);
  Mesh m;
  Warnings w;
  const Status s = load_obj(f.path(), m, w);
  fuzz::check_loaded(s, m);
  return 0;
}
