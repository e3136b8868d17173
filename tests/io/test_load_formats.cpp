// PLY, OFF and STL loaders and polygon triangulation: the real-mesh corpus
// (counts from ../shared/meshes/README.md, computed by an independent reader)
// and small files generated here for the cases the corpus lacks.
#include "support/test_support.h"

#include <litbake/mesh.h>
#include "io/triangulate.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

namespace fs = std::filesystem;
using namespace litbake;

namespace {

// ---- helpers ---------------------------------------------------------------

Status load_by_extension(const std::string& path, Mesh& m, Warnings& w, const LoadLimits& limits = {}) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".ply") return load_ply(path, m, w, limits);
  if (ext == ".off") return load_off(path, m, w, limits);
  if (ext == ".stl") return load_stl(path, m, w, limits);
  return Status::error("not a PLY/OFF/STL file");
}

// The loaders' shared postconditions, checked here independently of
// validate_mesh.
void expect_well_formed(const Mesh& m, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(m.positions.size() % 3, 0u);
  ASSERT_EQ(m.triangles.size() % 3, 0u);
  EXPECT_EQ(m.triangle_source.size(), m.triangle_count());
  if (m.has_normals()) {
    EXPECT_EQ(m.normals.size(), m.positions.size());
  }
  if (m.has_colors()) {
    EXPECT_EQ(m.colors.size(), 4 * m.vertex_count());
  }
  for (float p : m.positions) ASSERT_TRUE(std::isfinite(p));
  for (std::uint32_t i : m.triangles) ASSERT_LT(i, m.vertex_count());
  // triangle_source is non-decreasing face record indices below file_faces.
  for (std::size_t t = 0; t < m.triangle_source.size(); ++t) {
    ASSERT_LT(m.triangle_source[t], m.counts.file_faces);
    if (t > 0) {
      ASSERT_LE(m.triangle_source[t - 1], m.triangle_source[t]);
    }
  }
}

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("litbake-formats-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string write(const std::string& name, const std::string& bytes) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return p.string();
  }

 private:
  fs::path path_;
};

// Appends a scalar in the requested byte order.
template <class T>
void put(std::string& s, T v, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

// ---- corpus ------------------------------------------------------------------

struct Expected {
  long long v = -1, f = -1, t = -1;  // t < 0: must fail
  const char* fail_substring = "";   // for failures: part of the message
};

// V, F, T from ../shared/meshes/README.md. Differences from the README:
//  - toomanyvertices.stl: F is 13 here, the README's reader drops the facet
//    with 4 vertex lines from F; we count it as a record (and skip it, so T
//    agrees).
const std::map<std::string, Expected>& corpus_table() {
  static const std::map<std::string, Expected> table = {
      // PLY
      {"common3d/igea.ply", {134345, 268686, 268686}},
      {"stanford/Armadillo.ply", {172974, 345944, 345944}},
      {"cgal/colored_tetra.ply", {4, 4, 4}},
      {"assimp/PLY/Wuson.ply", {11184, 3732, 3732}},
      {"assimp/PLY/cube_binary.ply", {8, 12, 12}},
      {"assimp/PLY/float-color.ply", {3, 1, 1}},
      {"assimp/PLY/issue623.ply", {-1, -1, -1, "vertex 0"}},  // list in the vertex element; no list data
      {"assimp/PLY/pond.0.ply", {-1, -1, -1, "truncated binary PLY"}},
      {"assimp/invalid/empty.ply", {-1, -1, -1, "empty"}},
      // OFF
      {"cgal/ChineseDragon-10kv.off", {10000, 19994, 19994}},
      {"cgal/blobby-shuffled.off", {2027, 4050, 4050}},
      {"cgal/boeing.off", {2741, 2564, 2564}},
      {"cgal/cactus.off", {620, 1236, 1236}},
      {"cgal/cube-ouvert.off", {9, 10, 10}},
      {"cgal/degtri_sliding.off", {8, 8, 8}},
      {"cgal/double-torus-3-holes.off", {228, 201, 428}},
      {"cgal/elephant-with-holes.off", {2798, 4463, 4463}},
      {"cgal/mech-holes-shark.off", {5246, 10192, 10192}},
      {"cgal/mesh_with_colors.off", {8, 4, 6}},
      {"cgal/mpi.off", {90, 52, 180}},
      {"cgal/oblong-shuffled.off", {424, 840, 840}},
      {"cgal/prim.off", {11, 7, 12}},
      {"cgal/quads_to_stitch.off", {20, 8, 16}},
      {"cgal/refined_elephant.off", {44460, 88928, 88928}},
      {"assimp/OFF/Wuson.off", {3205, 3732, 3732}},
      {"assimp/OFF/invalid.off", {-1, -1, -1, "face 1"}},  // "2\r20": 2 vertices, 1 index
      {"assimp/invalid/OutOfMemory.off", {-1, -1, -1, "353535235358"}},
      {"assimp/invalid/empty.off", {-1, -1, -1, "empty"}},
      // STL (V after exact welding)
      {"cgal/pig.stl", {8642, 16848, 16848}},
      {"openfoam/AcrossRiver.stl", {10464, 20520, 20520}},
      {"openfoam/bullet.stl", {13878, 27752, 27752}},
      {"assimp/STL/3DSMaxExport.STL", {1042, 2000, 2000}},
      {"assimp/STL/Spider_ascii.stl", {722, 1368, 1368}},
      {"assimp/STL/Spider_binary.stl", {722, 1368, 1368}},
      {"assimp/STL/Wuson.stl", {2117, 3732, 3732}},
      {"assimp/STL/sphereWithHole.stl", {146, 285, 285}},
      {"assimp/STL/triangle_with_two_solids.stl", {6, 2, 2}},
      {"openscad/adns2610_dev_circuit_inv.stl", {424, 900, 900}},
      {"openscad/bad-stl-tardis.stl", {1796, 3636, 3636}},
      {"openscad/invalidvertex.stl", {-1, -1, -1, "blah"}},
      {"openscad/issue1580-zero-area-triangle.stl", {9, 14, 14}},
      {"openscad/toomanyvertices.stl", {8, 13, 12}},
  };
  return table;
}

TEST(LoadFormats, EveryCorpusFileLoadsWithTheReadmeCountsOrFailsCleanly) {
  const std::string root = test::shared_meshes();
  if (root.empty()) GTEST_SKIP() << "../shared/meshes is absent";
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".ply" || ext == ".off" || ext == ".stl")
      files.push_back(fs::relative(entry.path(), root).generic_string());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  const auto& table = corpus_table();
  for (const std::string& rel : files) {
    SCOPED_TRACE(rel);
    const auto it = table.find(rel);
    if (it == table.end()) {
      ADD_FAILURE() << "corpus file without expected counts: " << rel;
      continue;
    }
    const Expected& e = it->second;
    Mesh m;
    Warnings w;
    const Status s = load_by_extension(root + "/" + rel, m, w);
    if (e.t < 0) {
      EXPECT_FALSE(s.ok) << "should fail";
      EXPECT_FALSE(s.message.empty());
      EXPECT_NE(s.message.find(e.fail_substring), std::string::npos) << s.message;
      EXPECT_EQ(s.message.find('\n'), std::string::npos) << "one line";
      EXPECT_EQ(s.message.find(rel), std::string::npos) << "message must not name the file";
      EXPECT_EQ(m.vertex_count(), 0u);
      EXPECT_EQ(m.triangle_count(), 0u);
      continue;
    }
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_EQ(m.triangle_count(), std::size_t(e.t));
    EXPECT_EQ(m.vertex_count(), std::size_t(e.v));
    EXPECT_EQ(m.counts.file_faces, std::size_t(e.f));
    expect_well_formed(m, rel);
  }
  // Every table entry is a file that exists (a typo would silently test nothing).
  for (const auto& [rel, e] : table) EXPECT_TRUE(fs::exists(root + "/" + rel)) << rel;
}

TEST(LoadFormats, ArmadilloBigEndianWithPropertyBeforeIndices) {
  LITBAKE_REQUIRE_SHARED(path, "stanford/Armadillo.ply");
  Mesh m;
  Warnings w;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(load_ply(path, m, w).ok);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("armadillo_load_seconds", std::to_string(seconds));
  EXPECT_EQ(m.triangle_count(), 345944u);
  EXPECT_EQ(m.counts.polygons_triangulated, 0u);
  EXPECT_EQ(m.counts.skipped_elements, 0u);
  // Values decoded independently (Python struct, '>3f' and '>3i').
  EXPECT_EQ(m.positions[0], 5.894577503204346f);
  EXPECT_EQ(m.positions[1], 11.788400650024414f);
  EXPECT_EQ(m.positions[2], 27.283239364624023f);
  EXPECT_EQ(m.positions[3 * 172973 + 0], -57.97610855102539f);
  EXPECT_EQ((std::vector<std::uint32_t>(m.triangles.begin(), m.triangles.begin() + 3)),
            (std::vector<std::uint32_t>{170671, 67345, 67377}));
  EXPECT_EQ((std::vector<std::uint32_t>(m.triangles.end() - 3, m.triangles.end())),
            (std::vector<std::uint32_t>{1685, 2009, 2003}));
  EXPECT_FALSE(m.has_normals());
  EXPECT_FALSE(m.has_colors());
}

TEST(LoadFormats, IgeaTristripsAlternateWinding) {
  LITBAKE_REQUIRE_SHARED(path, "common3d/igea.ply");
  Mesh m;
  Warnings w;
  ASSERT_TRUE(load_ply(path, m, w).ok);
  EXPECT_EQ(m.triangle_count(), 268686u);
  EXPECT_EQ(m.counts.file_faces, 268686u);
  EXPECT_EQ(m.counts.repeated_index_faces, 0u);
  // The first strip starts 0 1 2 3 4: triangles (0 1 2), (2 1 3), (2 3 4).
  EXPECT_EQ((std::vector<std::uint32_t>(m.triangles.begin(), m.triangles.begin() + 9)),
            (std::vector<std::uint32_t>{0, 1, 2, 2, 1, 3, 2, 3, 4}));
  EXPECT_EQ(m.positions[0], 0.008178000338375568f);
}

TEST(LoadFormats, CorpusAttributes) {
  const std::string root = test::shared_meshes();
  if (root.empty()) GTEST_SKIP() << "../shared/meshes is absent";
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_ply(root + "/cgal/colored_tetra.ply", m, w).ok);
    ASSERT_TRUE(m.has_normals());
    ASSERT_TRUE(m.has_colors());
    // vertex 2: "0 1 0 -0.5 0 -0.5 128 0 255 2"
    EXPECT_FLOAT_EQ(m.normals[6], -0.5f);
    EXPECT_FLOAT_EQ(m.colors[8], 128.0f / 255.0f);
    EXPECT_FLOAT_EQ(m.colors[9], 0.0f);
    EXPECT_FLOAT_EQ(m.colors[10], 1.0f);
    EXPECT_FLOAT_EQ(m.colors[11], 1.0f);
    EXPECT_FALSE(w.empty()) << "the edge element is skipped with a warning";
  }
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_ply(root + "/assimp/PLY/float-color.ply", m, w).ok);
    ASSERT_TRUE(m.has_colors());
    EXPECT_EQ((std::vector<float>(m.colors.begin(), m.colors.begin() + 4)), (std::vector<float>{0, 0, 1, 1}));
  }
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_ply(root + "/assimp/PLY/Wuson.ply", m, w).ok);
    EXPECT_TRUE(m.has_normals());
    EXPECT_FALSE(w.empty()) << "the bare 'Created by' header line is reported";
  }
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_off(root + "/cgal/cactus.off", m, w).ok);
    ASSERT_TRUE(m.has_colors());
    EXPECT_FLOAT_EQ(m.colors[0], 192.0f / 255.0f);
    EXPECT_FLOAT_EQ(m.colors[3], 1.0f);
  }
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_off(root + "/cgal/mesh_with_colors.off", m, w).ok);
    ASSERT_TRUE(m.has_colors());
    EXPECT_EQ((std::vector<float>(m.colors.begin(), m.colors.begin() + 4)), (std::vector<float>{0.9f, 0, 0, 1}));
    EXPECT_EQ(m.counts.polygons_triangulated, 1u);  // the pentagon
    EXPECT_FALSE(w.empty()) << "face colours are reported as ignored";
  }
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_off(root + "/cgal/mpi.off", m, w).ok);
    EXPECT_EQ(m.counts.polygons_triangulated, 52u - 13u);
  }
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_off(root + "/cgal/prim.off", m, w).ok);
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_FALSE(w.empty()) << "the face line beyond the declared 7 is reported";
  }
  for (const char* rel : {"assimp/STL/Spider_ascii.stl", "assimp/STL/Spider_binary.stl"}) {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_stl(root + "/" + rel, m, w).ok) << rel;
    EXPECT_EQ(m.counts.repeated_index_faces, 56u) << rel;
    EXPECT_EQ(m.counts.file_vertices, 3u * 1368u) << rel;
    EXPECT_FALSE(m.has_normals());
  }
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_stl(root + "/openscad/toomanyvertices.stl", m, w).ok);
    EXPECT_EQ(m.counts.skipped_elements, 1u);
    EXPECT_FALSE(w.empty());
  }
}

TEST(LoadFormats, SameWusonInFourFormatsHasTheSameFaceCount) {
  const std::string root = test::shared_meshes();
  if (root.empty()) GTEST_SKIP() << "../shared/meshes is absent";
  for (const char* rel : {"assimp/OFF/Wuson.off", "assimp/PLY/Wuson.ply", "assimp/STL/Wuson.stl"}) {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_by_extension(root + "/" + rel, m, w).ok) << rel;
    EXPECT_EQ(m.triangle_count(), 3732u) << rel;
  }
}

// ---- generated PLY -------------------------------------------------------------

// A small mesh with normals, colours, a triangle, a quad and a concave
// pentagon, written in each PLY encoding.
struct SmallMesh {
  std::vector<float> pos = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0.5f, 3, 1, 0.25f, 2.5f, 0.5f, 0};
  std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 0};  // last one zero
  std::vector<unsigned char> rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 128, 10, 20, 30, 40,
                                     1, 2, 3, 4,   5, 6, 7, 8,   9, 10, 11, 12};
  std::vector<std::vector<int>> faces = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5, 2}, {1, 4, 6, 5, 2}, {3, 0}};
};

std::string small_ply(const std::string& format) {
  const SmallMesh s;
  std::string h = "ply\nformat " + format + " 1.0\ncomment generated by test_load_formats\nobj_info nothing\n";
  h += "element vertex 7\nproperty float x\nproperty float y\nproperty float z\n";
  h += "property short junk\nproperty float nx\nproperty float ny\nproperty float nz\n";
  h += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  h += "property list ushort double vertex_lists_are_skipped\n";
  h += "element face 5\nproperty uchar intensity\nproperty list uchar int vertex_indices\nproperty float quality\n";
  h += "element edge 2\nproperty int vertex1\nproperty int vertex2\n";
  h += "end_header\n";
  const bool ascii = format == "ascii";
  const bool be = format == "binary_big_endian";
  std::ostringstream a;
  a.precision(9);
  std::string b;
  for (int v = 0; v < 7; ++v) {
    if (ascii) {
      a << s.pos[3 * v] << ' ' << s.pos[3 * v + 1] << ' ' << s.pos[3 * v + 2] << " -7 " << s.nrm[3 * v] << ' '
        << s.nrm[3 * v + 1] << ' ' << s.nrm[3 * v + 2];
      for (int k = 0; k < 4; ++k) a << ' ' << int(s.rgba[4 * v + k]);
      a << " 2 1.5 -2.5\n";
    } else {
      for (int k = 0; k < 3; ++k) put(b, s.pos[3 * v + k], be);
      put(b, std::int16_t(-7), be);
      for (int k = 0; k < 3; ++k) put(b, s.nrm[3 * v + k], be);
      for (int k = 0; k < 4; ++k) put(b, s.rgba[4 * v + k], be);
      put(b, std::uint16_t(2), be);
      put(b, 1.5, be);
      put(b, -2.5, be);
    }
  }
  for (const auto& f : s.faces) {
    if (ascii) {
      a << "9 " << f.size();
      for (int i : f) a << ' ' << i;
      a << " 0.5\n";
    } else {
      put(b, std::uint8_t(9), be);
      put(b, std::uint8_t(f.size()), be);
      for (int i : f) put(b, std::int32_t(i), be);
      put(b, 0.5f, be);
    }
  }
  if (ascii) {
    a << "0 1\n1 2\n";
  } else {
    for (int i : {0, 1, 1, 2}) put(b, std::int32_t(i), be);
  }
  return h + (ascii ? a.str() : b);
}

void expect_same_mesh(const Mesh& a, const Mesh& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.triangle_source, b.triangle_source);
  EXPECT_EQ(a.counts.file_vertices, b.counts.file_vertices);
  EXPECT_EQ(a.counts.file_faces, b.counts.file_faces);
  EXPECT_EQ(a.counts.polygons_triangulated, b.counts.polygons_triangulated);
  EXPECT_EQ(a.counts.repeated_index_faces, b.counts.repeated_index_faces);
  EXPECT_EQ(a.counts.skipped_elements, b.counts.skipped_elements);
  EXPECT_EQ(a.counts.invalid_normals, b.counts.invalid_normals);
}

TEST(LoadFormats, PlyAsciiAndBothBinaryEncodingsGiveIdenticalArrays) {
  TempDir dir;
  Mesh ascii, le, be;
  Warnings w;
  Status s = load_ply(dir.write("a.ply", small_ply("ascii")), ascii, w);
  ASSERT_TRUE(s.ok) << s.message;
  s = load_ply(dir.write("le.ply", small_ply("binary_little_endian")), le, w);
  ASSERT_TRUE(s.ok) << s.message;
  s = load_ply(dir.write("be.ply", small_ply("binary_big_endian")), be, w);
  ASSERT_TRUE(s.ok) << s.message;
  expect_same_mesh(ascii, le);
  expect_same_mesh(ascii, be);

  const SmallMesh ref;
  EXPECT_EQ(ascii.positions, ref.pos);
  EXPECT_EQ(ascii.normals, ref.nrm);
  ASSERT_EQ(ascii.colors.size(), 28u);
  for (std::size_t i = 0; i < 28; ++i) EXPECT_FLOAT_EQ(ascii.colors[i], ref.rgba[i] / 255.0f);
  EXPECT_EQ(ascii.counts.invalid_normals, 1u);
  EXPECT_EQ(ascii.counts.file_vertices, 7u);
  EXPECT_EQ(ascii.counts.file_faces, 5u);
  EXPECT_EQ(ascii.counts.skipped_elements, 1u);  // the 2-vertex face
  EXPECT_EQ(ascii.counts.polygons_triangulated, 2u);
  EXPECT_EQ(ascii.triangle_count(), 1u + 1u + 2u + 3u);
  EXPECT_EQ(ascii.triangle_source, (std::vector<std::uint32_t>{0, 1, 2, 2, 3, 3, 3}));
  expect_well_formed(ascii, "ascii");
}

TEST(LoadFormats, PlyFaceElementBeforeVertexElement) {
  TempDir dir;
  std::string b;
  std::string h = "ply\nformat binary_little_endian 1.0\nelement face 2\nproperty list uchar uint vertex_index\n"
                  "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  // A concave quad whose reflex vertex is 1: the split must be 1-3.
  put(b, std::uint8_t(4), false);
  for (std::uint32_t i : {0u, 1u, 2u, 3u}) put(b, i, false);
  put(b, std::uint8_t(3), false);
  for (std::uint32_t i : {0u, 1u, 2u}) put(b, i, false);
  for (float f : {0.0f, 2.0f, 0.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 3.0f, 1.0f, 0.0f}) put(b, f, false);
  Mesh m;
  Warnings w;
  const Status s = load_ply(dir.write("f.ply", h + b), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{1, 2, 3, 1, 3, 0, 0, 1, 2}));
  EXPECT_EQ(m.triangle_source, (std::vector<std::uint32_t>{0, 0, 1}));
}

TEST(LoadFormats, PlyFloatAndUcharColours) {
  TempDir dir;
  const std::string f = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                        "property float r\nproperty float g\nproperty float b\nproperty float a\n"
                        "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                        "0 0 0 0.25 0.5 1 0.75\n1 0 0 0 0 0 0\n0 1 0 1 1 1 1\n3 0 1 2\n";
  const std::string u = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                        "property uint8 diffuse_red\nproperty uint8 diffuse_green\nproperty uint8 diffuse_blue\n"
                        "element face 1\nproperty list uint8 int32 vertex_indices\nend_header\n"
                        "0 0 0 255 128 0\n1 0 0 0 0 0\n0 1 0 51 102 204\n3 0 1 2\n";
  Mesh mf, mu;
  Warnings w;
  ASSERT_TRUE(load_ply(dir.write("f.ply", f), mf, w).ok);
  ASSERT_TRUE(load_ply(dir.write("u.ply", u), mu, w).ok);
  EXPECT_EQ((std::vector<float>(mf.colors.begin(), mf.colors.begin() + 4)),
            (std::vector<float>{0.25f, 0.5f, 1.0f, 0.75f}));
  ASSERT_EQ(mu.colors.size(), 12u);
  EXPECT_FLOAT_EQ(mu.colors[0], 1.0f);
  EXPECT_FLOAT_EQ(mu.colors[1], 128.0f / 255.0f);
  EXPECT_FLOAT_EQ(mu.colors[2], 0.0f);
  EXPECT_FLOAT_EQ(mu.colors[3], 1.0f);  // no alpha property: opaque
  EXPECT_FLOAT_EQ(mu.colors[8], 0.2f);
  EXPECT_FLOAT_EQ(mu.colors[10], 0.8f);
}

TEST(LoadFormats, PlyDoubleCoordinates) {
  TempDir dir;
  std::string h = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                  "property float64 z\nelement face 1\nproperty list int32 uint16 vertex_indices\nend_header\n";
  std::string b;
  for (double d : {0.1, 0.2, 1e-30, 1e6 + 0.3, -7.25, 0.0, 3.0, 4.0, 5.0}) put(b, d, true);
  put(b, std::int32_t(3), true);
  for (std::uint16_t i : {0, 1, 2}) put(b, i, true);
  Mesh m;
  Warnings w;
  const Status s = load_ply(dir.write("d.ply", h + b), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.positions, (std::vector<float>{0.1f, 0.2f, 1e-30f, float(1e6 + 0.3), -7.25f, 0.0f, 3, 4, 5}));
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(LoadFormats, PlyTristripsRestartAndJoints) {
  TempDir dir;
  // Strip 1: 0 1 2 3 (2 triangles); restart; strip 2: 4 5 5 6 (a joint: both
  // triangles repeat 5); a lone 2-index strip gives nothing.
  const std::string p = "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
                        "element tristrips 2\nproperty list int int vertex_indices\nend_header\n"
                        "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 0 0\n3 0 0\n2 1 0\n"
                        "9 0 1 2 3 -1 4 5 5 6\n2 0 1\n";
  Mesh m;
  Warnings w;
  const Status s = load_ply(dir.write("s.ply", p), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 2, 1, 3, 4, 5, 5, 5, 5, 6}));
  EXPECT_EQ(m.counts.file_faces, 4u);
  EXPECT_EQ(m.counts.repeated_index_faces, 2u);
  EXPECT_EQ(m.triangle_source, (std::vector<std::uint32_t>{0, 1, 2, 3}));
}

std::string binary_header(std::uint64_t vertices, std::uint64_t faces) {
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

TEST(LoadFormats, PlyTruncatedBinaryFails) {
  TempDir dir;
  std::string b;
  for (int i = 0; i < 9; ++i) put(b, float(i), false);  // 3 of 5 vertices
  Mesh m;
  Warnings w;
  Status s = load_ply(dir.write("t.ply", binary_header(5, 1) + b), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "truncated binary PLY: 3 of 5 vertices read");
  EXPECT_EQ(m.vertex_count(), 0u);

  // All vertices present, the face list cut short.
  for (int i = 0; i < 6; ++i) put(b, float(i), false);
  put(b, std::uint8_t(3), false);
  put(b, std::int32_t(0), false);
  s = load_ply(dir.write("t2.ply", binary_header(5, 1) + b), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "truncated binary PLY: 0 of 1 faces read");

  // Truncated ascii.
  s = load_ply(dir.write("t3.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                   "property float z\nend_header\n0.000000 0.000000 0.000000\n1.000000 1.000000 1.000000\n2 2\n"),
               m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("truncated ascii PLY: 2 of 3 vertices read"), std::string::npos) << s.message;
}

TEST(LoadFormats, PlyHugeHeaderCountFailsFastWithoutAllocating) {
  TempDir dir;
  std::string b;
  for (int i = 0; i < 9; ++i) put(b, float(i), false);
  const std::string path = dir.write("huge.ply", binary_header(350000000000ull, 1) + b);
  for (const LoadLimits& limits : {LoadLimits{}, LoadLimits{std::size_t(1) << 62, std::size_t(1) << 62}}) {
    Mesh m;
    Warnings w;
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = load_ply(path, m, w, limits);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_FALSE(s.ok);
    EXPECT_NE(s.message.find("350000000000"), std::string::npos) << s.message;
    EXPECT_LT(seconds, 0.5);
  }
  // The same claim in ascii, and in a face element.
  Mesh m;
  Warnings w;
  Status s = load_ply(dir.write("huge_a.ply", "ply\nformat ascii 1.0\nelement vertex 350000000000\nproperty float x\n"
                                              "property float y\nproperty float z\nend_header\n0 0 0\n"),
                      m, w, LoadLimits{std::size_t(1) << 62, std::size_t(1) << 62});
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("350000000000"), std::string::npos) << s.message;
  s = load_ply(dir.write("huge_f.ply", binary_header(3, 350000000000ull) + b), m, w,
               LoadLimits{std::size_t(1) << 62, std::size_t(1) << 62});
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("350000000000"), std::string::npos) << s.message;
  // A list claiming 2^31 indices.
  s = load_ply(dir.write("huge_l.ply",
                         "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n" +
                             b + std::string("\0\0\0\x80", 4) + std::string(12, '\0')),
               m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("truncated binary PLY"), std::string::npos) << s.message;
}

TEST(LoadFormats, PlyIndexOutOfRangeAndNanFail) {
  TempDir dir;
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  Mesh m;
  Warnings w;
  Status s = load_ply(dir.write("i.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 7 2\n"), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "face 1 uses vertex index 7, but the file has 3 vertices");
  s = load_ply(dir.write("neg.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n3 0 1 2\n"), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "face 0 uses vertex index -1, but the file has 3 vertices");
  s = load_ply(dir.write("nan.ply", head + "0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n3 0 1 2\n"), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("vertex 2"), std::string::npos) << s.message;
  EXPECT_EQ(m.vertex_count(), 0u);

  // Binary infinity, and a double too large for float.
  std::string b;
  for (float f : {0.0f, 0.0f, 0.0f, 1.0f, std::numeric_limits<float>::infinity(), 0.0f, 0.0f, 1.0f, 0.0f}) put(b, f, false);
  s = load_ply(dir.write("inf.ply", binary_header(3, 0) + b), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("vertex 1"), std::string::npos) << s.message;
  s = load_ply(dir.write("big.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
                                    "property double z\nend_header\n1e300 0 0\n"),
               m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("vertex 0"), std::string::npos) << s.message;
}

TEST(LoadFormats, PlyMalformedHeadersFail) {
  TempDir dir;
  Mesh m;
  Warnings w;
  for (const std::string& text : {
           std::string("plx\n"),
           std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"),  // no end_header
           std::string("ply\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n"),
           std::string("ply\nformat binary_middle_endian 1.0\nend_header\n"),
           std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n0\n"),
           std::string("ply\nformat ascii 1.0\nelement vertex -5\nend_header\n"),
           std::string("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n"),
           std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n"),
           std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                       "element face 1\nproperty list float int vertex_indices\nend_header\n0 0 0\n1 0\n"),
           std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                       "end_header\n0 zero 0\n"),
       }) {
    const Status s = load_ply(dir.write("bad.ply", text), m, w);
    EXPECT_FALSE(s.ok) << text;
    EXPECT_FALSE(s.message.empty());
    EXPECT_EQ(m.vertex_count(), 0u);
  }
  const Status s = load_ply((fs::temp_directory_path() / "litbake-no-such-file.ply").string(), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message.find("litbake-no-such-file"), std::string::npos) << s.message;
}

// ---- generated OFF ---------------------------------------------------------

TEST(LoadFormats, OffVariants) {
  TempDir dir;
  Mesh m;
  Warnings w;
  // Counts on the keyword line, comments everywhere, an L-shaped hexagon.
  Status s = load_off(dir.write("a.off", "# leading comment\n\nOFF 6 2 0 # counts here\n"
                                          "0 0 0\n2 0 0\n2 1 0 # trailing\n1 1 0\n1 2 0\n0 2 0\n"
                                          "6 0 1 2 3 4 5\n# between faces\n2 0 1\n"),
                      m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.triangle_count(), 4u);
  EXPECT_EQ(m.counts.skipped_elements, 1u);
  EXPECT_EQ(m.counts.polygons_triangulated, 1u);
  EXPECT_EQ(m.triangle_source, (std::vector<std::uint32_t>{0, 0, 0, 0}));
  EXPECT_FALSE(w.empty());

  // COFF with 0..255 integers (3 and 4 components), and with 0..1 floats.
  s = load_off(dir.write("c.off", "COFF\n3 1 0\n0 0 0 255 0 51\n1 0 0 0 255 0 102\n0 1 0 0 0 255\n3 0 1 2\n"), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_EQ(m.colors.size(), 12u);
  EXPECT_FLOAT_EQ(m.colors[0], 1.0f);
  EXPECT_FLOAT_EQ(m.colors[2], 0.2f);
  EXPECT_FLOAT_EQ(m.colors[3], 1.0f);
  EXPECT_FLOAT_EQ(m.colors[7], 0.4f);
  s = load_off(dir.write("cf.off", "COFF\n3 1 0\n0 0 0 1 0 0.5\n1 0 0 0 1 0 0.25\n0 1 0 0 0 1\n3 0 1 2 1 0 0\n"), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.colors, (std::vector<float>{1, 0, 0.5f, 1, 0, 1, 0, 0.25f, 0, 0, 1, 1}));

  // NOFF normals (one zero), CNOFF normals + colours.
  s = load_off(dir.write("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 0\n3 0 1 2\n"), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.normals, (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(m.counts.invalid_normals, 1u);
  s = load_off(dir.write("cn.off", "CNOFF\n3 1 0\n0 0 0 0 0 1 1 1 1\n1 0 0 0 0 1 1 1 1\n0 1 0 0 0 1 1 1 1\n3 0 1 2\n"),
               m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_TRUE(m.has_normals());
  EXPECT_TRUE(m.has_colors());

  // Failures.
  for (const std::string& text : {
           std::string("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),            // index out of range
           std::string("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),            // a face missing
           std::string("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n"),                      // a vertex missing
           std::string("OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"),          // infinity
           std::string("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n"),            // too few indices
           std::string("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n"),              // short vertex
           std::string("OFF\n350000000000 1 0\n0 0 0\n"),                          // hostile count
           std::string("4OFF\n1 0 0\n0 0 0 0\n"),
           std::string("OFF BINARY\n"),
           std::string("# only a comment\n"),
           std::string("hello\n"),
       }) {
    const Status f = load_off(dir.write("bad.off", text), m, w);
    EXPECT_FALSE(f.ok) << text;
    EXPECT_FALSE(f.message.empty());
    EXPECT_EQ(m.vertex_count(), 0u);
  }
  s = load_off(dir.write("huge.off", "OFF\n350000000000 1 0\n0 0 0\n"), m, w,
               LoadLimits{std::size_t(1) << 62, std::size_t(1) << 62});
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("350000000000"), std::string::npos) << s.message;
}

// ---- generated STL ---------------------------------------------------------

std::string binary_stl(const std::string& header80, const std::vector<std::array<float, 9>>& facets) {
  std::string s = header80;
  s.resize(80, ' ');
  put(s, std::uint32_t(facets.size()), false);
  for (const auto& f : facets) {
    for (int i = 0; i < 3; ++i) put(s, 0.0f, false);
    for (float v : f) put(s, v, false);
    put(s, std::uint16_t(0xBEEF), false);
  }
  return s;
}

TEST(LoadFormats, StlBinaryStartingWithSolidAndWelding) {
  TempDir dir;
  // Two facets sharing an edge; one shared corner is written as -0.0 in one
  // facet and +0.0 in the other. The third facet is degenerate.
  const std::vector<std::array<float, 9>> facets = {
      {0, 0, 0, 1, 0, 0, 0, 1, 0},
      {1, 0, 0, 1, 1, 0, -0.0f, 1, -0.0f},
      {0, 0, 0, 0, 0, 0, 1, 1, 0},
  };
  Mesh m;
  Warnings w;
  Status s = load_stl(dir.write("b.stl", binary_stl("solid but actually binary", facets)), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2, 0, 0, 3}));
  EXPECT_EQ(m.counts.repeated_index_faces, 1u);
  EXPECT_EQ(m.counts.file_vertices, 9u);
  EXPECT_EQ(m.counts.file_faces, 3u);
  EXPECT_FALSE(m.has_normals());

  // The same mesh in ascii, two solids, upper-case keywords in one.
  const std::string ascii =
      "solid one two three\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
      "   vertex 0 1 0\n  endloop\n endfacet\nendsolid one two three\n"
      "SOLID x\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 1 0 0\nVERTEX 1 1 0\nVERTEX -0 1 -0\nENDLOOP\nENDFACET\n"
      "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0e0 +0 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid x\n";
  Mesh a;
  s = load_stl(dir.write("a.stl", ascii), a, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(a.positions, m.positions);
  EXPECT_EQ(a.triangles, m.triangles);
  EXPECT_EQ(a.counts.repeated_index_faces, 1u);
}

TEST(LoadFormats, StlFailures) {
  TempDir dir;
  Mesh m;
  Warnings w;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Status s = load_stl(dir.write("nan.stl", binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, nan, 0}})), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("facet 0"), std::string::npos) << s.message;
  std::string t = binary_stl("x", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 0, 1, 0, 0, 0, 1, 0}});
  t.resize(t.size() - 10);
  s = load_stl(dir.write("trunc.stl", t), m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "truncated binary STL: 1 of 2 facets read");
  for (const std::string& text : {
           std::string("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\n"
                       "endloop\nendfacet\nendsolid\n"),
           std::string("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n"),
           std::string("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"),
           std::string("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                       "colour 1 2 3\nendloop\nendfacet\nendsolid\n"),
           std::string("tiny"),
       }) {
    s = load_stl(dir.write("bad.stl", text), m, w);
    EXPECT_FALSE(s.ok) << text;
    EXPECT_FALSE(s.message.empty());
    EXPECT_EQ(m.vertex_count(), 0u);
  }
}

// ---- triangulation ---------------------------------------------------------

struct Vec {
  double x, y, z;
};
Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec cross(Vec a, Vec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec at(const std::vector<float>& p, std::uint32_t i) { return {p[3 * i], p[3 * i + 1], p[3 * i + 2]}; }

Vec newell(const std::vector<float>& p, const std::vector<std::uint32_t>& poly) {
  Vec n{0, 0, 0};
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec a = at(p, poly[i]), b = at(p, poly[(i + 1) % poly.size()]);
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

// Triangulates and checks the contract for a simple polygon: k-2 triangles,
// corners taken from the polygon, none facing against it, and (for a simple
// polygon, where the triangles tile it) the areas adding up to its area.
void check_simple(const std::vector<float>& p, const std::vector<std::uint32_t>& poly, const char* what) {
  SCOPED_TRACE(what);
  std::vector<std::uint32_t> out = {77, 78, 79};  // appends, keeps what is there
  triangulate_polygon(p.data(), poly.data(), poly.size(), out);
  ASSERT_EQ(out.size(), 3 + 3 * (poly.size() - 2));
  EXPECT_EQ(out[0], 77u);
  const Vec n = newell(p, poly);
  const double area = std::sqrt(dot(n, n)) / 2;
  const Vec unit{n.x / (2 * area), n.y / (2 * area), n.z / (2 * area)};
  double sum = 0;
  for (std::size_t t = 3; t < out.size(); t += 3) {
    for (int k = 0; k < 3; ++k) EXPECT_NE(std::find(poly.begin(), poly.end(), out[t + k]), poly.end());
    const Vec c = cross(at(p, out[t + 1]) - at(p, out[t]), at(p, out[t + 2]) - at(p, out[t]));
    const double signed_area = dot(c, unit) / 2;
    EXPECT_GE(signed_area, -1e-9 * area) << "triangle " << t / 3 - 1 << " faces against the polygon";
    sum += std::sqrt(dot(c, c)) / 2;
  }
  EXPECT_NEAR(sum, area, 1e-5 * area);
}

TEST(Triangulate, TriangleAndConvexQuadKeepTheFanSplit) {
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  std::vector<std::uint32_t> out;
  const std::uint32_t tri[] = {2, 0, 1};
  triangulate_polygon(p.data(), tri, 3, out);
  EXPECT_EQ(out, (std::vector<std::uint32_t>{2, 0, 1}));
  out.clear();
  const std::uint32_t quad[] = {0, 1, 2, 3};
  triangulate_polygon(p.data(), quad, 4, out);
  EXPECT_EQ(out, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(Triangulate, ConcaveQuadSplitsThroughTheReflexVertex) {
  // Arrowhead with its reflex corner at (1, 1); each rotation of the index
  // order must still give the split through it.
  const std::vector<float> p = {0, 0, 0, 3, 1, 0, 0, 2, 0, 1, 1, 0};
  for (std::uint32_t r = 0; r < 4; ++r) {
    const std::vector<std::uint32_t> q = {r, (r + 1) % 4, (r + 2) % 4, (r + 3) % 4};
    check_simple(p, q, ("rotation " + std::to_string(r)).c_str());
    std::vector<std::uint32_t> out;
    triangulate_polygon(p.data(), q.data(), 4, out);
    // The diagonal 1-3 appears in both triangles.
    for (int t = 0; t < 2; ++t) {
      const auto b = out.begin() + 3 * t;
      EXPECT_TRUE(std::find(b, b + 3, 1u) != b + 3 && std::find(b, b + 3, 3u) != b + 3);
    }
  }
}

TEST(Triangulate, LShapedHexagonInAnyPlaneAndWinding) {
  const double pts[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  // In the xy plane, then tilted and moved far from the origin.
  for (int variant = 0; variant < 2; ++variant) {
    std::vector<float> p;
    for (const auto& q : pts) {
      if (variant == 0) {
        p.insert(p.end(), {float(q[0]), float(q[1]), 0});
      } else {
        const double x = q[0], y = q[1];
        p.insert(p.end(), {float(1000 + 0.6 * x), float(-500 + 0.8 * x * 0.6 + 0.8 * y), float(250 + 0.6 * y - 0.8 * x * 0.8)});
      }
    }
    std::vector<std::uint32_t> ccw = {0, 1, 2, 3, 4, 5};
    check_simple(p, ccw, "ccw");
    std::vector<std::uint32_t> cw(ccw.rbegin(), ccw.rend());
    check_simple(p, cw, "cw");
    // Every starting vertex.
    for (int r = 1; r < 6; ++r) {
      std::rotate(ccw.begin(), ccw.begin() + 1, ccw.end());
      check_simple(p, ccw, "rotated");
    }
  }
  // In the xy plane the area is exactly 3.
  std::vector<float> p;
  for (const auto& q : pts) p.insert(p.end(), {float(q[0]), float(q[1]), 0});
  std::vector<std::uint32_t> out;
  const std::vector<std::uint32_t> poly = {0, 1, 2, 3, 4, 5};
  triangulate_polygon(p.data(), poly.data(), 6, out);
  double sum = 0;
  for (std::size_t t = 0; t < out.size(); t += 3)
    sum += cross(at(p, out[t + 1]) - at(p, out[t]), at(p, out[t + 2]) - at(p, out[t])).z / 2;
  EXPECT_DOUBLE_EQ(sum, 3.0);
}

TEST(Triangulate, ConcaveSixtySixGonFromAssimp) {
  LITBAKE_REQUIRE_SHARED(path, "assimp/OBJ/concave_polygon.obj");
  std::ifstream in(path);
  std::vector<float> p;
  std::vector<std::uint32_t> poly;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "v") {
      float x, y, z;
      ls >> x >> y >> z;
      p.insert(p.end(), {x, y, z});
    } else if (key == "f") {
      std::string corner;
      while (ls >> corner) poly.push_back(std::uint32_t(std::stoul(corner.substr(0, corner.find('/')))) - 1);
    }
  }
  ASSERT_EQ(p.size(), 3u * 64u);
  ASSERT_EQ(poly.size(), 66u);
  check_simple(p, poly, "66-gon");
  // Shoelace in the polygon's plane (x is constant): the same area.
  double shoelace = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec a = at(p, poly[i]), b = at(p, poly[(i + 1) % poly.size()]);
    shoelace += a.y * b.z - b.y * a.z;
  }
  shoelace = std::fabs(shoelace) / 2;
  std::vector<std::uint32_t> out;
  triangulate_polygon(p.data(), poly.data(), poly.size(), out);
  double sum = 0;
  for (std::size_t t = 0; t < out.size(); t += 3) {
    const Vec c = cross(at(p, out[t + 1]) - at(p, out[t]), at(p, out[t + 2]) - at(p, out[t]));
    sum += std::sqrt(dot(c, c)) / 2;
  }
  EXPECT_NEAR(sum, shoelace, 1e-6 * shoelace);
  // A fan would cover the hole of this ring: far more area.
  double fan = 0;
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
    const Vec c = cross(at(p, poly[i]) - at(p, poly[0]), at(p, poly[i + 1]) - at(p, poly[0]));
    fan += std::sqrt(dot(c, c)) / 2;
  }
  EXPECT_GT(fan, 1.1 * shoelace);
}

TEST(Triangulate, RandomSimplePolygons) {
  // Star-shaped polygons with random radii are simple and mostly concave.
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> radius(0.2, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t k = 5 + trial % 60;
    std::vector<float> p;
    std::vector<std::uint32_t> poly;
    for (std::size_t i = 0; i < k; ++i) {
      const double a = 2 * std::numbers::pi * double(i) / double(k), r = radius(rng);
      p.insert(p.end(), {float(r * std::cos(a)), 0.5f, float(r * std::sin(a))});
      poly.push_back(std::uint32_t(i));
    }
    check_simple(p, poly, ("star " + std::to_string(trial)).c_str());
  }
}

TEST(Triangulate, DegenerateInputAlwaysGivesKMinusTwoTriangles) {
  auto run = [](const std::vector<float>& p, const std::vector<std::uint32_t>& poly, const char* what) {
    SCOPED_TRACE(what);
    std::vector<std::uint32_t> out;
    triangulate_polygon(p.data(), poly.data(), poly.size(), out);
    EXPECT_EQ(out.size(), 3 * (poly.size() - 2));
    for (std::uint32_t i : out) EXPECT_NE(std::find(poly.begin(), poly.end(), i), poly.end());
    return out;
  };
  // Collinear points, coincident points.
  run({0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 4, 0, 0, 5, 0, 0}, {0, 1, 2, 3, 4, 5}, "collinear");
  run({1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}, {0, 1, 2, 3, 4}, "coincident");
  run({1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}, {0, 1, 2, 3}, "coincident quad");
  // A symmetric bow-tie (zero Newell normal) and a lopsided figure eight.
  run({0, 0, 0, 1, 1, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2, 3}, "bow-tie quad");
  run({0, 0, 0, 2, 2, 0, 2, 0, 0, 0, 2, 0, -1, 1, 0, 0, 1, 0}, {0, 1, 2, 3, 4, 5}, "self-intersecting");
  run({0, 0, 0, 3, 3, 0, 3, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0}, {0, 1, 2, 3, 4, 5}, "figure eight");
  // A square with every corner repeated: same area, zero-area extras.
  const std::vector<float> sq = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const auto out = run(sq, {0, 0, 1, 1, 2, 2, 3, 3}, "repeated corners");
  double sum = 0;
  for (std::size_t t = 0; t < out.size(); t += 3) {
    const double z = cross(at(sq, out[t + 1]) - at(sq, out[t]), at(sq, out[t + 2]) - at(sq, out[t])).z;
    EXPECT_GE(z, 0);
    sum += z / 2;
  }
  EXPECT_DOUBLE_EQ(sum, 1.0);
  // Random garbage: any order of random points, terminates with k-2.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coord(0, 3);  // few values: many coincidences
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t k = 3 + trial % 40;
    std::vector<float> p;
    std::vector<std::uint32_t> poly;
    for (std::size_t i = 0; i < k; ++i) {
      p.insert(p.end(), {float(coord(rng)), float(coord(rng)), float(coord(rng) % 2)});
      poly.push_back(std::uint32_t(i));
    }
    run(p, poly, "random");
  }
}

TEST(Triangulate, BigSimplePolygonsAreExactAndRandomOnesEnd) {
  // A 5,000-gon with 2,500 reflex vertices: a proper triangulation.
  std::vector<float> p;
  std::vector<std::uint32_t> poly;
  const std::size_t k = 5000;
  for (std::size_t i = 0; i < k; ++i) {
    const double a = 2 * std::numbers::pi * double(i) / double(k), r = (i % 2) ? 1.0 : 0.9;
    p.insert(p.end(), {float(r * std::cos(a)), float(r * std::sin(a)), 0});
    poly.push_back(std::uint32_t(i));
  }
  check_simple(p, poly, "5000-gon");

  // A 12,000-vertex spiral band: simple, but a plain ear search degrades
  // towards O(k^3) on it; the z-order ear test keeps it inside the work
  // budget, so it too is triangulated properly (no fan past the budget,
  // whose triangles would overlap and miss the band's area).
  {
    std::vector<float> sp;
    std::vector<std::uint32_t> spoly;
    const int half = 6000;
    for (int i = 0; i < 2 * half; ++i) {
      const int j = i < half ? i : 2 * half - 1 - i;
      const double t = j * 0.05, r = 1 + 0.05 * t + (i < half ? 0.2 : 0.0);
      sp.insert(sp.end(), {float(r * std::cos(t)), float(r * std::sin(t)), 0});
      spoly.push_back(std::uint32_t(i));
    }
    check_simple(sp, spoly, "spiral band");
  }

  // Random self-intersecting 16,000-gons (the size of a 64 KB PLY face):
  // past the per-corner budget the rest becomes a fan, so each ends with
  // k-2 triangles whose corners are the polygon's.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coord(-1, 1);
  for (int trial = 0; trial < 2; ++trial) {
    const std::size_t n = 16000;
    std::vector<float> rp;
    std::vector<std::uint32_t> rpoly;
    for (std::size_t i = 0; i < n; ++i) {
      rp.insert(rp.end(), {coord(rng), coord(rng), trial == 0 ? 0.0f : coord(rng)});
      rpoly.push_back(std::uint32_t(i));
    }
    std::vector<std::uint32_t> out;
    triangulate_polygon(rp.data(), rpoly.data(), rpoly.size(), out);
    ASSERT_EQ(out.size(), 3 * (n - 2));
    for (std::uint32_t v : out) ASSERT_LT(v, n);
  }

  // assimp's box_longline.obj: one face of 936 indices over 8 vertices.
  const std::string path = test::shared_mesh("assimp/OBJ/box_longline.obj");
  if (path.empty() || !fs::exists(path)) return;
  std::ifstream in(path);
  std::vector<float> bp;
  std::vector<std::uint32_t> longest;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "v") {
      float x, y, z;
      ls >> x >> y >> z;
      bp.insert(bp.end(), {x, y, z});
    } else if (key == "f") {
      std::vector<std::uint32_t> f;
      std::string corner;
      while (ls >> corner) f.push_back(std::uint32_t(std::stoul(corner.substr(0, corner.find('/')))) - 1);
      if (f.size() > longest.size()) longest = f;
    }
  }
  ASSERT_EQ(longest.size(), 936u);
  std::vector<std::uint32_t> out;
  triangulate_polygon(bp.data(), longest.data(), longest.size(), out);
  EXPECT_EQ(out.size(), 3u * 934u);
}

}  // namespace
