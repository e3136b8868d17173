// libFuzzer target: the glTF reader that `litbake render` uses
// (load_for_render -> read_gltf: tinygltf, then litbake's accessor, index and
// node-hierarchy reading), and the render of what it returns; and the side-
// file rule (base/side_file.h) for the files a glTF names.
//
// Input: one file. If it starts with the GLB magic "glTF" it is written as
// <dir>/mesh/in.glb, otherwise as <dir>/mesh/in.gltf (read_gltf picks the
// parser by the extension), in a private temporary directory laid out once:
//   <dir>/outside.bin               a valid buffer outside the mesh's folder
//   <dir>/mesh/inside.bin           the same bytes, in the folder
//   <dir>/mesh/sub/inside.bin       the same bytes, below it
//   <dir>/mesh/link-out.bin         a symbolic link to ../outside.bin
//   <dir>/mesh/sub/link-in.bin      a symbolic link to ../inside.bin
//   <dir>/mesh/dir-out              a symbolic link to .. (the folder above)
// so that a URI (relative, "..", percent-encoded, with a scheme, through a
// link) may name each of them (the seeds tests/regressions/fuzz_gltf-seed-*
// and the dictionary fuzz/gltf.dict hold such URIs, and morph targets).
//
// Checked: a failure has a one-line message (status.h; tinygltf's own error
// text spans lines, and read_gltf words it itself, e.g. for
// tests/regressions/fuzz_gltf-multiline-error-message-handmade-7bc8d346.gltf);
// a success has triangles, every index names a vertex, colours are 4 per
// vertex, and fit_view / render_mesh on a small picture either fail with a
// one-line message or draw the whole picture. And load_mesh (the reader of
// bake and info): every file it read (Mesh::read_files) lies in the mesh's
// folder after every link is followed, and files_read, the list a program
// checks its outputs against before any work, names each of them.
#include "fuzz_support.h"

#include <litbake/gltf.h>
#include <litbake/mesh.h>
#include <litbake/render.h>

#include "base/file_identity.h"

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace {

// The layout above, made once; returns the mesh's folder.
const std::string& mesh_folder() {
  static const std::string folder = [] {
    namespace fs = std::filesystem;
    const std::string dir = litbake::fuzz::TempDir::path();
    fs::create_directories(dir + "/mesh/sub");
    std::vector<float> floats(1024);
    for (std::size_t i = 0; i < floats.size(); ++i) floats[i] = float(i % 7) * 0.25f;
    for (const char* name : {"outside.bin", "mesh/inside.bin", "mesh/sub/inside.bin"})
      litbake::fuzz::TempDir::write(name, floats.data(), floats.size() * sizeof(float));
    std::error_code ec;
    fs::create_symlink("../outside.bin", dir + "/mesh/link-out.bin", ec);
    fs::create_symlink("../inside.bin", dir + "/mesh/sub/link-in.bin", ec);
    fs::create_directory_symlink("..", dir + "/mesh/dir-out", ec);
    return dir + "/mesh";
  }();
  return folder;
}

std::string real_path(const std::string& path) {
  const std::unique_ptr<char, decltype(&std::free)> r(::realpath(path.c_str(), nullptr), &std::free);
  return r ? std::string(r.get()) : std::string();
}

// load_mesh's side files: inside the folder, and listed by files_read.
void check_side_files(const std::string& path) {
  litbake::Mesh mesh;
  litbake::Warnings w;
  const litbake::Status s = litbake::load_mesh(path, mesh, w);
  litbake::fuzz::check_loaded(s, mesh);
  if (!s) return;
  const std::string folder = real_path(mesh_folder()) + "/";
  const std::vector<std::string> listed = litbake::files_read(path);
  LITBAKE_FUZZ_CHECK(!mesh.read_files.empty());
  for (const std::string& f : mesh.read_files) {
    const std::string real = real_path(f);
    LITBAKE_FUZZ_CHECK(real.rfind(folder, 0) == 0);
    bool found = false;
    for (const std::string& l : listed)
      found |= litbake::detail::same_file(litbake::detail::file_identity(l), litbake::detail::file_identity(f));
    LITBAKE_FUZZ_CHECK(found);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace litbake;
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string folder = mesh_folder();
  std::remove((folder + (glb ? "/in.gltf" : "/in.glb")).c_str());  // only the one input file
  const std::string path = fuzz::TempDir::write(glb ? "mesh/in.glb" : "mesh/in.gltf", data, size);
  check_side_files(path);

  BakedMesh m;
  Warnings w;
  const Status s = load_for_render(path, m, w);
  if (!s) {
    fuzz::check_message(s);
    return 0;
  }
  const std::size_t nv = m.vertex_count();
  LITBAKE_FUZZ_CHECK(m.positions.size() == 3 * nv);
  LITBAKE_FUZZ_CHECK(m.colors.size() == 4 * nv);
  LITBAKE_FUZZ_CHECK(m.triangles.size() % 3 == 0 && !m.triangles.empty());
  for (std::uint32_t t : m.triangles) LITBAKE_FUZZ_CHECK(t < nv);

  // What `render` does next, on a small picture.
  if (m.triangle_count() > 100000) return 0;
  RenderOptions ro;
  ro.width = 16;
  ro.height = 12;
  ro.samples = 1;
  ro.threads = 1;
  View v;
  if (const Status f = fit_view(m.positions, glm::mat4(1.0f), ro, v); !f) {
    fuzz::check_message(f);
    return 0;
  }
  Image img;
  if (const Status r = render_mesh(m, v, ro, img); !r) {
    fuzz::check_message(r);
    return 0;
  }
  LITBAKE_FUZZ_CHECK(img.width == ro.width && img.height == ro.height);
  LITBAKE_FUZZ_CHECK(img.rgba.size() == 4 * std::size_t(ro.width) * std::size_t(ro.height));
  return 0;
}
