// Writes the files the viewer checks load (tests/viewers/CMakeLists.txt):
// meshes/torus.ply baked with scenes/shiny.json, once smooth (shared
// vertices) and once flat, as PLY (binary, uchar), OBJ, glTF (.glb uchar
// COLOR_0, .gltf float COLOR_0), plus expected.json: what litbake wrote,
// per vertex, for the independent readers to compare against.
//   make_viewer_files OUT_DIR
#include <litbake/bake.h>
#include <litbake/gltf.h>
#include <litbake/lighting.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_viewer_files OUT_DIR\n");
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path out = argv[1];
  fs::create_directories(out);
  litbake::Scene scene;
  if (litbake::Status s = litbake::load_scene(LITBAKE_SOURCE_DIR "/scenes/shiny.json", scene); !s) {
    std::fprintf(stderr, "scene: %s\n", s.message.c_str());
    return 1;
  }
  litbake::Mesh mesh;
  litbake::Warnings w;
  if (litbake::Status s = litbake::load_mesh(LITBAKE_SOURCE_DIR "/meshes/torus.ply", mesh, w); !s) {
    std::fprintf(stderr, "mesh: %s\n", s.message.c_str());
    return 1;
  }
  nlohmann::json manifest;
  manifest["meshes"] = nlohmann::json::array();
  for (const char* variant : {"smooth", "flat"}) {
    litbake::BakeOptions opt;
    opt.shading = std::string(variant) == "flat" ? litbake::Shading::flat : litbake::Shading::smooth;
    litbake::BakeResult r;
    if (litbake::Status s = litbake::bake_mesh(mesh, scene, opt, r); !s) {
      std::fprintf(stderr, "bake: %s\n", s.message.c_str());
      return 1;
    }
    const litbake::BakedMesh& m = r.mesh;
    const std::string base = std::string("torus-") + variant;
    litbake::WriteOptions uchar, flt;
    flt.colors = litbake::ColorType::float32;
    struct File {
      std::string name;
      const litbake::WriteOptions* opt;
      const char* colors;  // what the file stores
    };
    const File files[] = {{base + ".ply", &uchar, "display_unorm8"},
                          {base + ".obj", &uchar, "display_unorm8"},
                          {base + ".glb", &uchar, "linear_unorm8"},
                          {base + ".gltf", &flt, "linear_float"}};
    nlohmann::json e;
    e["variant"] = variant;
    e["vertices"] = m.vertex_count();
    e["faces"] = m.triangle_count();
    e["files"] = nlohmann::json::array();
    for (const File& f : files) {
      if (litbake::Status s = litbake::write_mesh((out / f.name).string(), m, *f.opt); !s) {
        std::fprintf(stderr, "%s: %s\n", f.name.c_str(), s.message.c_str());
        return 1;
      }
      e["files"].push_back({{"name", f.name}, {"colors", f.colors}});
    }
    std::vector<int> display, lin8;
    std::vector<float> linf;
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
      for (int c = 0; c < 3; ++c) {
        const float x = m.colors[4 * v + std::size_t(c)];
        display.push_back(litbake::quantize_unorm8(x));
        lin8.push_back(litbake::gltf_unorm8(x));
        linf.push_back(litbake::gltf_float(x));
      }
    e["triangles"] = m.triangles;
    e["positions"] = m.positions;
    e["display_unorm8"] = display;   // PLY bytes; OBJ value * 255
    e["linear_unorm8"] = lin8;       // .glb COLOR_0 bytes
    e["linear_float"] = linf;        // .gltf COLOR_0 floats
    manifest["meshes"].push_back(e);
  }
  std::ofstream(out / "expected.json") << manifest.dump() << "\n";
  std::printf("make_viewer_files: wrote %s\n", out.string().c_str());
  return 0;
}
