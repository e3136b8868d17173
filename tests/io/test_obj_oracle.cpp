// litbake's OBJ parser against tinyobjloader as the oracle: every OBJ of the
// corpus (../shared/meshes and Debian's assimp test models) that both read
// gives the same mesh, array by array and bit for bit; the files litbake
// refuses are the ones whose bytes tinyobjloader reads otherwise than
// written (docs/robustness.md), each with its reason.
//
// The oracle's mesh is built from tinyobjloader's LoadObj (no triangulation,
// default colours) the way litbake's reader built it before it had its own
// parser: polygons triangulated by io/triangulate.h, each triangle corner
// with the normal and texture coordinate record of the polygon corner it is,
// white colours taken for none.
#include <litbake/mesh.h>

#include "io/triangulate.h"
#include "support/test_support.h"

#include <tiny_obj_loader.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

using namespace litbake;
namespace fs = std::filesystem;

namespace {

// The mesh tinyobjloader reads, in litbake's arrays.
struct OracleMesh {
  std::vector<float> positions, colors, normals, texcoords;
  std::vector<std::uint32_t> triangles, corner_normals, corner_texcoords, triangle_source;
  std::vector<std::int32_t> triangle_material;
  std::vector<std::string> materials;
  std::size_t faces = 0, polygons = 0;
};

std::uint32_t record(int index, std::size_t count) {
  return index >= 0 && std::size_t(index) < count ? std::uint32_t(index) : kNoNormal;
}

// A polygon's triangles with their corners' records, appended to `o`.
void add_oracle_face(const tinyobj::index_t* ix, std::size_t k, int material, const tinyobj::attrib_t& a,
                     OracleMesh& o) {
  std::vector<std::uint32_t> poly, tri;
  for (std::size_t j = 0; j < k; ++j) poly.push_back(std::uint32_t(ix[j].vertex_index));
  if (k == 3) tri = poly;
  else triangulate_polygon(o.positions.data(), poly.data(), k, tri);
  for (std::size_t t = 0; t < tri.size(); ++t) {
    std::size_t at = t;
    if (k > 3) at = std::size_t(std::find(poly.begin(), poly.end(), tri[t]) - poly.begin());
    o.triangles.push_back(tri[t]);
    o.corner_normals.push_back(record(ix[at].normal_index, a.normals.size() / 3));
    o.corner_texcoords.push_back(record(ix[at].texcoord_index, a.texcoords.size() / 2));
  }
  for (std::size_t t = 0; t < tri.size() / 3; ++t) {
    o.triangle_source.push_back(std::uint32_t(o.faces));
    o.triangle_material.push_back(material);
  }
  ++o.faces;
  if (k > 3) ++o.polygons;
}

// tinyobjloader keeps a face's vertex count in an unsigned char
// (num_face_vertices), so a face of 256 or more vertices wraps around: then
// the true counts are those of the file's `f` lines of 3 or more corners
// (tinyobjloader drops shorter ones), as litbake's reader recovered them
// while it read through tinyobjloader.
std::vector<std::size_t> face_sizes_from_lines(const std::string& path) {
  std::string text = test::slurp(path);
  std::replace(text.begin(), text.end(), '\r', '\n');
  std::vector<std::size_t> sizes;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const std::size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line.compare(b, 2, "f ") != 0) continue;
    std::size_t n = 0;
    for (std::size_t i = b + 1; i < line.size();) {
      i = line.find_first_not_of(" \t", i);
      if (i == std::string::npos) break;
      ++n;
      i = line.find_first_of(" \t", i);
    }
    if (n >= 3) sizes.push_back(n);
  }
  return sizes;
}

bool oracle_load(const std::string& path, OracleMesh& o) {
  tinyobj::attrib_t a;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  if (!tinyobj::LoadObj(&a, &shapes, &materials, &warn, &err, path.c_str(),
                        (fs::path(path).parent_path().string() + "/").c_str(), false, true))
    return false;
  o.positions = a.vertices;
  if (std::any_of(a.colors.begin(), a.colors.end(), [](float c) { return c != 1.0f; }))
    for (std::size_t v = 0; v < a.vertices.size() / 3; ++v)
      o.colors.insert(o.colors.end(), {a.colors[3 * v], a.colors[3 * v + 1], a.colors[3 * v + 2], 1.0f});
  o.normals = a.normals;
  o.texcoords = a.texcoords;
  for (const tinyobj::material_t& m : materials) o.materials.push_back(m.name);
  std::size_t counted = 0, indices = 0;
  for (const tinyobj::shape_t& s : shapes) {
    for (unsigned char k : s.mesh.num_face_vertices) counted += k;
    indices += s.mesh.indices.size();
  }
  const std::vector<std::size_t> true_sizes = counted != indices ? face_sizes_from_lines(path) : std::vector<std::size_t>();
  std::size_t record = 0;
  for (const tinyobj::shape_t& s : shapes) {
    std::size_t offset = 0;
    for (std::size_t f = 0; f < s.mesh.num_face_vertices.size(); ++f, ++record) {
      const std::size_t k = true_sizes.empty() ? s.mesh.num_face_vertices[f] : true_sizes.at(record);
      const int mat = s.mesh.material_ids[f];
      add_oracle_face(&s.mesh.indices[offset], k, mat >= 0 && std::size_t(mat) < materials.size() ? mat : -1, a, o);
      offset += k;
    }
  }
  return true;
}

template <class T>
bool bits_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Where litbake's mesh keeps only the records a corner uses, the oracle's
// records are compared only then.
void expect_same_mesh(const Mesh& m, const OracleMesh& o) {
  EXPECT_TRUE(bits_equal(m.positions, o.positions));
  EXPECT_TRUE(bits_equal(m.colors, o.colors));
  EXPECT_EQ(m.triangles, o.triangles);
  EXPECT_EQ(m.triangle_source, o.triangle_source);
  EXPECT_EQ(m.counts.file_faces, o.faces);
  EXPECT_EQ(m.counts.polygons_triangulated, o.polygons);
  const bool normals = std::any_of(o.corner_normals.begin(), o.corner_normals.end(), [](std::uint32_t n) { return n != kNoNormal; });
  EXPECT_EQ(m.has_normals(), normals);
  if (normals) {
    EXPECT_TRUE(bits_equal(m.normals, o.normals));
    EXPECT_EQ(m.corner_normals, o.corner_normals);
  }
  const bool texcoords =
      std::any_of(o.corner_texcoords.begin(), o.corner_texcoords.end(), [](std::uint32_t n) { return n != kNoNormal; });
  EXPECT_EQ(!m.texcoords.empty(), texcoords);
  if (texcoords) {
    EXPECT_TRUE(bits_equal(m.texcoords, o.texcoords));
    EXPECT_EQ(m.corner_texcoords, o.corner_texcoords);
  }
  std::vector<std::string> names;
  for (const NamedMaterial& nm : m.materials) names.push_back(nm.name);
  EXPECT_EQ(names, o.materials);
  if (!m.materials.empty()) {
    EXPECT_EQ(m.triangle_material, o.triangle_material);
  }
}

std::vector<std::string> corpus_objs() {
  std::vector<std::string> files;
  for (const std::string& root : {test::shared_meshes(), std::string("/usr/share/assimp/models")}) {
    if (root.empty() || !fs::is_directory(root)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
      if (e.is_regular_file() && ext == ".obj") files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(ObjOracle, EveryCorpusObjGivesTinyobjloadersMeshOrFailsForItsReason) {
  // The files litbake refuses, by name, with a part of the reason: bytes
  // tinyobjloader reads otherwise than written.
  const std::map<std::string, std::string> refused = {
      {"box_UTF16BE.obj", "UTF-16"},
      {"empty.obj", "empty file"},
      {"number_formats.obj", "not a number"},
      {"test-nan.obj", "non-finite coordinate"},
      {"invalid-relative-vertex-index.obj", "before the first vertex"},
      {"issue-140-zero-face-idx.obj", "OBJ indices start at 1"},
      {"malformed.obj", "OBJ indices start at 1"},
      {"point_cloud.obj", "no faces"},
      {"testline.obj", "no faces"},
      {"testpoints.obj", "no faces"},
  };
  const std::vector<std::string> files = corpus_objs();
  if (files.empty()) GTEST_SKIP() << "no corpus OBJ (../shared/meshes and assimp-testmodels are absent)";
  std::size_t compared = 0;
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    Mesh m;
    Warnings w;
    const Status s = load_mesh(path, m, w);
    const auto it = refused.find(fs::path(path).filename().string());
    if (it != refused.end()) {
      EXPECT_FALSE(s.ok);
      EXPECT_NE(s.message.find(it->second), std::string::npos) << s.message;
      continue;
    }
    ASSERT_TRUE(s.ok) << s.message;
    OracleMesh o;
    ASSERT_TRUE(oracle_load(path, o));
    expect_same_mesh(m, o);
    ++compared;
  }
  // Every file is either compared or refused for its reason; the counts
  // guard against a corpus that silently shrank: 18 OBJs both readers read
  // in assimp-testmodels, 40 with ../shared/meshes beside them.
  EXPECT_GE(compared, test::shared_meshes().empty() ? 18u : 40u);
}
