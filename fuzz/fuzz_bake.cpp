// libFuzzer target: the whole bake on a fuzzed small mesh and scene.
//
// Input layout: byte 0 picks the mesh format (low 2 bits: OBJ, PLY, OFF, STL)
// and the options (bit 2: flat shading, bit 3: HDR float colours, bit 4: the
// rays, on meshes of at most 2,000 vertices and scenes of at most 8 lights:
// shadows with 4 samples per light with a size, AO with 4 rays, 2 bounces
// from 4 gather rays, and bit 5 with them: adaptive sampling to 2 steps, at
// most 16 rays per term; bit 6: two threads); then the scene JSON, a NUL
// byte, and the mesh file. Checked:
// every input triangle is in the output (twice with two-sided lighting and
// no viewer), every output number is finite, colours are in [0, 1] unless
// HDR, writing PLY and OBJ succeeds, and every kernel variant
// (ShadeOptions::variant) gives finite colours on the baked vertices too.
#include "fuzz_support.h"

#include <litbake/bake.h>

#include <algorithm>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace litbake;
  if (size < 2) return 0;
  const std::uint8_t mode = data[0];
  const std::uint8_t* rest = data + 1;
  const std::size_t n = size - 1;
  const std::uint8_t* nul = static_cast<const std::uint8_t*>(std::memchr(rest, 0, n));
  if (!nul) return 0;
  const std::string scene_text(reinterpret_cast<const char*>(rest), std::size_t(nul - rest));
  const std::uint8_t* mesh_data = nul + 1;
  const std::size_t mesh_size = n - std::size_t(nul - rest) - 1;
  if (mesh_size > 1 << 16) return 0;  // small meshes only: the bake is what is fuzzed here

  Scene scene;
  if (!parse_scene(scene_text.empty() ? "{}" : scene_text, scene)) return 0;
  if (scene.lights.size() > 64) return 0;

  fuzz::MemFile f(mesh_data, mesh_size);
  Mesh mesh;
  Warnings w;
  Status s;
  switch (mode & 3) {
    case 0: s = load_obj(f.path(), mesh, w); break;
    case 1: s = load_ply(f.path(), mesh, w); break;
    case 2: s = load_off(f.path(), mesh, w); break;
    default: s = load_stl(f.path(), mesh, w); break;
  }
  fuzz::check_loaded(s, mesh);
  if (!s || mesh.triangle_count() == 0 || mesh.vertex_count() > 20000) return 0;

  BakeOptions opt;
  opt.shading = (mode & 4) ? Shading::flat : Shading::smooth;
  opt.clamp = !(mode & 8);
  opt.write.colors = (mode & 8) ? ColorType::float32 : ColorType::uchar;
  opt.threads = (mode & 64) ? 2 : 1;
  if (mode & 16) {
    if (mesh.vertex_count() > 2000 || scene.lights.size() > 8) return 0;
    opt.rays.shadows = true;
    opt.rays.shadow_samples = 4;
    opt.rays.ao_samples = 4;
    opt.rays.bounces = 2;
    opt.rays.bounce_samples = 4;
    if (mode & 32) {
      opt.rays.noise = 2.0;
      opt.rays.max_samples = 16;
    }
  }
  BakeResult r;
  const Status b = bake_mesh(mesh, scene, opt, r);
  if (!b) {
    fuzz::check_message(b);
    return 0;
  }
  const BakedMesh& o = r.mesh;
  // No face lost. Two-sided lighting without a viewer writes every face twice
  // (front and back copies; docs/scene-format.md, "Which side a vertex shows").
  const bool both_copies = scene.light_model.two_side && !scene.viewer;
  LITBAKE_FUZZ_CHECK(o.triangle_count() == (both_copies ? 2 : 1) * mesh.triangle_count());
  LITBAKE_FUZZ_CHECK(o.colors.size() == 4 * o.vertex_count());
  for (std::uint32_t t : o.triangles) LITBAKE_FUZZ_CHECK(t < o.vertex_count());
  for (float c : o.colors) {
    LITBAKE_FUZZ_CHECK(std::isfinite(c));
    if (opt.clamp) LITBAKE_FUZZ_CHECK(c >= 0.0f && c <= 1.0f);
  }
  for (float p : o.positions) LITBAKE_FUZZ_CHECK(std::isfinite(p));
  for (float x : o.normals) LITBAKE_FUZZ_CHECK(std::isfinite(x));
  LITBAKE_FUZZ_CHECK(write_ply("/dev/null", o, opt.write).ok);
  LITBAKE_FUZZ_CHECK(write_obj("/dev/null", o, opt.write).ok);

  // The same vertices through every kernel variant.
  PreparedLighting L;
  LITBAKE_FUZZ_CHECK(prepare_lighting(scene, L).ok);  // bake_mesh accepted it
  if (o.normals.size() == o.positions.size()) {
    std::vector<float> out(o.colors.size());
    VertexArrays va{o.positions.data(), o.normals.data(), nullptr, o.vertex_count()};
    for (KernelVariant v : {KernelVariant::exact_float, KernelVariant::double_precision, KernelVariant::fast_float,
                            KernelVariant::scalar_float}) {
      ShadeOptions so;
      so.clamp = opt.clamp;
      so.variant = v;
      shade_vertices(L, scene.material, scene.back(), va, so, out.data());
      for (float c : out) LITBAKE_FUZZ_CHECK(std::isfinite(c));
    }
  }
  return 0;
}
