// tests/openmesh/test_openmesh_adapter.cpp: litbake::openmesh (litbake/openmesh.h).
// bake_openmesh against bake_mesh on the same arrays (bit-for-bit colours on
// shared meshes, with shadows and AO), flat face colours, polygon meshes by
// hand against closed-form colours and against litbake's OBJ reader. The .om
// files are litbake's own (tests/io/test_om_*.cpp).
#include <litbake/bake.h>
#include <litbake/mesh.h>
#include <litbake/normals.h>
#include <litbake/openmesh.h>
#include <litbake/scene.h>

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace litbake;

// RGBA float colours: the lit values exactly, to compare bit for bit.
struct FloatColorTraits : OpenMesh::DefaultTraits {
  using Color = OpenMesh::Vec4f;
};
using TriF = OpenMesh::TriMesh_ArrayKernelT<FloatColorTraits>;
using PolyF = OpenMesh::PolyMesh_ArrayKernelT<FloatColorTraits>;
using Tri8 = OpenMesh::TriMesh_ArrayKernelT<>;  // OpenMesh's default: Vec3uc colours
using Poly8 = OpenMesh::PolyMesh_ArrayKernelT<>;

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

// An OpenMesh mesh with litbake's vertices and triangles, in the same order.
template <class M>
M openmesh_from(const std::vector<float>& p, const std::vector<std::uint32_t>& t) {
  M m;
  for (std::size_t v = 0; v < p.size() / 3; ++v) m.add_vertex(typename M::Point(p[3 * v], p[3 * v + 1], p[3 * v + 2]));
  for (std::size_t i = 0; i < t.size() / 3; ++i)
    m.add_face(m.vertex_handle(t[3 * i]), m.vertex_handle(t[3 * i + 1]), m.vertex_handle(t[3 * i + 2]));
  return m;
}

// Lights around the mesh's bounding box: a positional, attenuated light
// with a sphere for soft shadows, a bluish directional one, a shiny material
// (and a blue back material), local viewer, a camera off to the side that is
// the scene's viewer (as a scene file's "camera" makes it). `two_side`:
// GL_LIGHT_MODEL_TWO_SIDE.
Scene scene_around(const std::vector<float>& p, bool two_side = false) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::size_t i = 0; i < p.size(); i += 3) {
    lo = glm::min(lo, glm::vec3(p[i], p[i + 1], p[i + 2]));
    hi = glm::max(hi, glm::vec3(p[i], p[i + 1], p[i + 2]));
  }
  const glm::vec3 c = 0.5f * (lo + hi);
  const float d = glm::length(hi - lo);
  Scene s;
  s.light_model.local_viewer = true;
  s.light_model.two_side = two_side;
  s.material.diffuse = {0.7f, 0.5f, 0.3f, 1.0f};
  s.material.specular = {0.5f, 0.5f, 0.5f, 1.0f};
  s.material.shininess = 24.0f;
  s.back_material = s.material;
  s.back_material->diffuse = {0.2f, 0.4f, 0.8f, 1.0f};
  Light a = Light::light0();
  a.position = glm::vec4(c + d * glm::vec3(0.6f, 0.9f, 1.1f), 1.0f);
  a.linear_attenuation = 0.5f / d;
  a.area.shape = LightShape::sphere;
  a.area.radius = 0.05f * d;
  Light b;
  b.position = {-1.0f, 0.5f, 0.25f, 0.0f};
  b.diffuse = {0.2f, 0.3f, 0.6f, 1.0f};
  b.specular = {0.3f, 0.3f, 0.3f, 1.0f};
  s.lights = {a, b};
  s.modelview = look_at(c + d * glm::vec3(0.3f, 0.5f, 2.0f), c, {0, 1, 0});
  s.viewer = true;
  return s;
}

BakeOptions rays_on(BakeOptions o) {
  o.rays.shadows = true;
  o.rays.shadow_samples = 4;
  o.rays.ao_samples = 8;
  o.rays.seed = 7;
  return o;
}

// Compares RGBA colours bit for bit; reports the first difference.
// `want` may be longer (bake_mesh's copies of vertices for a second side come
// after the mesh's own): its first got.size() values are compared.
void expect_same_colors(const std::vector<float>& want, const std::vector<float>& got, const std::string& what) {
  ASSERT_GE(want.size(), got.size()) << what;
  std::size_t diff = 0, first = want.size();
  for (std::size_t i = 0; i < got.size(); ++i)
    if (!same_bits(want[i], got[i])) {
      if (!diff++) first = i;
    }
  EXPECT_EQ(diff, 0u) << what << ": " << diff << " floats differ, first at [" << first / 4 << "][" << first % 4
                      << "]: " << (first < got.size() ? want[first] : 0.0f) << " vs "
                      << (first < got.size() ? got[first] : 0.0f);
}

template <class M>
std::vector<float> vertex_colors_of(const M& m) {
  std::vector<float> out;
  for (const auto vh : m.vertices())
    for (int k = 0; k < 4; ++k) out.push_back(m.color(vh)[k]);
  return out;
}

template <class M>
std::vector<float> face_colors_of(const M& m) {
  std::vector<float> out;
  for (const auto fh : m.faces())
    for (int k = 0; k < 4; ++k) out.push_back(m.color(fh)[k]);
  return out;
}

// Loads a shared mesh with litbake's reader; it must have neither normals
// nor materials, so that bake_mesh keeps its vertices as they are, and its
// texture coordinates are dropped (an OpenMesh mesh here has none, and
// bake_mesh would split vertices at their seams).
Mesh load_plain(const std::string& path) {
  Mesh m;
  Warnings w;
  EXPECT_TRUE(load_mesh(path, m, w)) << path;
  EXPECT_FALSE(m.has_normals()) << path;
  EXPECT_TRUE(m.triangle_material.empty() || m.materials.empty()) << path;
  m.texcoords.clear();
  m.corner_texcoords.clear();
  return m;
}

// The same colours from bake_openmesh as from bake_mesh, for the shared mesh
// at `path`: smooth with computed normals, with the mesh's vertex normals,
// with OpenMesh's update_normals(), each with and without shadows and AO,
// with one- and two-sided lighting. bake_mesh's output vertex i is mesh
// vertex i (two-sided lighting appends copies for vertices whose faces show
// both sides; the mesh's own vertex shows its first face's side).
void check_smooth_against_bake_mesh(const std::string& path) {
  const Mesh mesh = load_plain(path);
  for (const bool two_side : {false, true})
  for (const BakeOptions& opt : {BakeOptions{}, rays_on(BakeOptions{})}) {
    const Scene scene = scene_around(mesh.positions, two_side);
    const std::string what = path + (opt.rays.shadows ? " (shadows, AO)" : "") + (two_side ? " (two-sided)" : "");
    BakeResult want;
    ASSERT_TRUE(bake_mesh(mesh, scene, opt, want));
    if (two_side) ASSERT_GT(want.mesh.vertex_count(), mesh.vertex_count());  // copies for the silhouette's vertices
    else ASSERT_EQ(want.mesh.vertex_count(), mesh.vertex_count());           // shared vertices, one per mesh vertex

    TriF om = openmesh_from<TriF>(mesh.positions, mesh.triangles);
    ASSERT_EQ(om.n_faces(), mesh.triangle_count()) << "OpenMesh refused faces of " << path;
    BakeReport report;
    ASSERT_TRUE(bake_openmesh(om, scene, opt, report));
    ASSERT_TRUE(om.has_vertex_colors());
    expect_same_colors(want.mesh.colors, vertex_colors_of(om), what + ", computed normals");
    if (two_side) {
      EXPECT_TRUE(std::any_of(report.warnings.begin(), report.warnings.end(), [](const Warning& w) {
        return w.message.find("faces showing different sides") != std::string::npos;
      })) << what;
    }
    EXPECT_EQ(report.counts.input_triangles, mesh.triangle_count());
    EXPECT_FALSE(report.counts.file_normals_used);
    if (opt.rays.shadows) {
      ASSERT_TRUE(report.counts.ao_rays);
      EXPECT_GT(*report.counts.ao_rays, 0u);
      if (!scene.light_model.two_side) {  // else bake_mesh also traces its copies' rays
        EXPECT_EQ(report.counts.shadow_rays, want.report.counts.shadow_rays);
        EXPECT_EQ(report.counts.ao_rays, want.report.counts.ao_rays);
      }
    }

    // The mesh's own vertex normals (here Max-weighted ones) as the source.
    NormalStats ns;
    Mesh with_normals = mesh;
    with_normals.normals = compute_vertex_normals(mesh.positions, mesh.triangles, NormalWeighting::max, ns);
    BakeResult want_n;
    ASSERT_TRUE(bake_mesh(with_normals, scene, opt, want_n));
    TriF omn = openmesh_from<TriF>(mesh.positions, mesh.triangles);
    omn.request_vertex_normals();
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
      omn.set_normal(omn.vertex_handle(unsigned(v)),
                     TriF::Normal(with_normals.normals[3 * v], with_normals.normals[3 * v + 1], with_normals.normals[3 * v + 2]));
    ASSERT_TRUE(bake_openmesh(omn, scene, opt, report));
    expect_same_colors(want_n.mesh.colors, vertex_colors_of(omn), what + ", the mesh's vertex normals");
    EXPECT_TRUE(report.counts.file_normals_used);

    // OpenMesh's update_normals(): the normals it leaves on the mesh are
    // the ones lit.
    TriF omu = openmesh_from<TriF>(mesh.positions, mesh.triangles);
    OpenMeshOptions use_openmesh;
    use_openmesh.update_normals = true;
    ASSERT_TRUE(bake_openmesh(omu, scene, opt, report, use_openmesh));
    ASSERT_TRUE(omu.has_vertex_normals());
    Mesh with_om_normals = mesh;
    for (const auto vh : omu.vertices())
      for (int k = 0; k < 3; ++k) with_om_normals.normals.push_back(omu.normal(vh)[k]);
    BakeOptions file = opt;
    file.normals = NormalSource::file;
    BakeResult want_u;
    ASSERT_TRUE(bake_mesh(with_om_normals, scene, file, want_u));
    expect_same_colors(want_u.mesh.colors, vertex_colors_of(omu), what + ", OpenMesh's update_normals()");
  }
}

TEST(OpenMeshAdapter, FandiskSmoothEqualsBakeMesh) {
  LITBAKE_REQUIRE_SHARED(path, "common3d/fandisk.obj");
  check_smooth_against_bake_mesh(path);
}

TEST(OpenMeshAdapter, SpotSmoothEqualsBakeMesh) {
  LITBAKE_REQUIRE_SHARED(path, "common3d/spot/spot_triangulated.obj");
  check_smooth_against_bake_mesh(path);
}

TEST(OpenMeshAdapter, PointsArePassedNotCopied) {
  Tri8 m = openmesh_from<Tri8>({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2});
  openmesh_detail::Arrays a;
  const PolygonArrays in = openmesh_detail::arrays_of(m, false, a);
  EXPECT_EQ(in.positions, reinterpret_cast<const float*>(m.points()));
  EXPECT_TRUE(a.positions.empty());
  EXPECT_EQ(in.face_count, 1u);
}

// 8-bit colours (OpenMesh's default Vec3uc) are quantize_unorm8 of the lit values.
TEST(OpenMeshAdapter, EightBitColorsAreQuantized) {
  LITBAKE_REQUIRE_SHARED(path, "common3d/fandisk.obj");
  const Mesh mesh = load_plain(path);
  const Scene scene = scene_around(mesh.positions);
  BakeResult want;
  ASSERT_TRUE(bake_mesh(mesh, scene, BakeOptions{}, want));
  Tri8 om = openmesh_from<Tri8>(mesh.positions, mesh.triangles);
  BakeReport report;
  ASSERT_TRUE(bake_openmesh(om, scene, BakeOptions{}, report));
  std::size_t diff = 0;
  for (const auto vh : om.vertices())
    for (int k = 0; k < 3; ++k) diff += om.color(vh)[k] != quantize_unorm8(want.mesh.colors[4 * vh.idx() + k]);
  EXPECT_EQ(diff, 0u);
}

// Flat: a face's colour is the mean of bake_mesh's flat colours at its three
// corners (each lit with the face normal at its own position).
TEST(OpenMeshAdapter, FlatFaceColorsAreCornerMeans) {
  LITBAKE_REQUIRE_SHARED(path, "common3d/fandisk.obj");
  const Mesh mesh = load_plain(path);
  for (const bool two_side : {false, true})
  for (BakeOptions opt : {BakeOptions{}, rays_on(BakeOptions{})}) {
    const Scene scene = scene_around(mesh.positions, two_side);
    opt.shading = Shading::flat;
    BakeResult want;
    ASSERT_TRUE(bake_mesh(mesh, scene, opt, want));
    ASSERT_EQ(want.mesh.vertex_count(), 3 * mesh.triangle_count());
    std::vector<float> means(4 * mesh.triangle_count());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
      for (int k = 0; k < 4; ++k)
        means[4 * t + k] = float((double(want.mesh.colors[4 * (3 * t) + k]) + double(want.mesh.colors[4 * (3 * t + 1) + k]) +
                                  double(want.mesh.colors[4 * (3 * t + 2) + k])) / 3.0);
    TriF om = openmesh_from<TriF>(mesh.positions, mesh.triangles);
    BakeReport report;
    ASSERT_TRUE(bake_openmesh(om, scene, opt, report));
    ASSERT_TRUE(om.has_face_colors());
    EXPECT_FALSE(om.has_vertex_colors());  // flat writes faces only
    expect_same_colors(means, face_colors_of(om),
                       std::string(opt.rays.shadows ? "flat, shadows and AO" : "flat") + (two_side ? ", two-sided" : ""));
  }
}

// With only directional lights and an infinite viewer every corner of a face
// gets the same colour, and the face colour is that colour exactly.
TEST(OpenMeshAdapter, FlatDirectionalFaceColorIsTheCornerColor) {
  LITBAKE_REQUIRE_SHARED(path, "common3d/spot/spot_triangulated.obj");
  const Mesh mesh = load_plain(path);
  Scene scene = default_scene();
  scene.material.specular = {0.4f, 0.4f, 0.4f, 1.0f};
  scene.material.shininess = 10.0f;
  scene.lights[0].position = {0.3f, 0.8f, 0.5f, 0.0f};
  BakeOptions opt;
  opt.shading = Shading::flat;
  BakeResult want;
  ASSERT_TRUE(bake_mesh(mesh, scene, opt, want));
  TriF om = openmesh_from<TriF>(mesh.positions, mesh.triangles);
  BakeReport report;
  ASSERT_TRUE(bake_openmesh(om, scene, opt, report));
  std::vector<float> corner(4 * mesh.triangle_count());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    for (int k = 0; k < 4; ++k) {
      corner[4 * t + k] = want.mesh.colors[4 * (3 * t) + k];
      ASSERT_TRUE(same_bits(corner[4 * t + k], want.mesh.colors[4 * (3 * t + 2) + k])) << "corners differ at " << t;
    }
  }
  expect_same_colors(corner, face_colors_of(om), "flat, directional");
}

// A square and the same square tilted by 60 degrees about x, under OpenGL's
// default light 0 (directional along +z, white) and material: the lit colour
// is ambient 0.2 * 0.2 + diffuse 0.8 * (n . l), so 0.84 and 0.8 * 0.5 + 0.04 = 0.44.
TEST(OpenMeshAdapter, QuadPolyMeshByHand) {
  for (const double tilt : {0.0, 60.0}) {
    const double a = tilt * std::numbers::pi / 180.0;
    const auto p = [&](double x, double y) {
      return PolyF::Point(float(x), float(y * std::cos(a)), float(y * std::sin(a)));
    };
    const float expected = float(0.2 * 0.2 + 0.8 * std::cos(a));
    for (const Shading shading : {Shading::flat, Shading::smooth}) {
      PolyF m;
      const PolyF::VertexHandle v[4] = {m.add_vertex(p(0, 0)), m.add_vertex(p(1, 0)), m.add_vertex(p(1, 1)),
                                        m.add_vertex(p(0, 1))};
      m.add_face(std::vector<PolyF::VertexHandle>(v, v + 4));
      ASSERT_EQ(m.n_faces(), 1u);
      BakeOptions opt;
      opt.shading = shading;
      BakeReport report;
      ASSERT_TRUE(bake_openmesh(m, default_scene(), opt, report));
      EXPECT_EQ(report.counts.input_triangles, 2u);
      EXPECT_EQ(report.counts.polygons_triangulated, 1u);
      const std::vector<float> got = shading == Shading::flat ? face_colors_of(m) : vertex_colors_of(m);
      ASSERT_EQ(got.size(), shading == Shading::flat ? 4u : 16u);
      for (std::size_t i = 0; i < got.size(); i += 4) {
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[i + k], expected, 2e-6) << "tilt " << tilt;
        EXPECT_EQ(got[i + 3], 1.0f);  // alpha: the material diffuse's
      }
    }
  }
}

// AO in ambient mode under a black ambient light changes nothing (OpenGL
// 2.1 equation 2.1: the ambient terms are a_cm times a black a_cs and
// a_cli), and bake_openmesh says so with the warning bake_mesh gives; a
// visible ambient, or AO on the whole colour, gives none.
TEST(OpenMeshAdapter, AoWithBlackAmbientWarnsAsBakeMesh) {
  const auto quad = [] {
    PolyF m;
    const PolyF::VertexHandle v[4] = {m.add_vertex({0, 0, 0}), m.add_vertex({1, 0, 0}), m.add_vertex({1, 1, 0}),
                                      m.add_vertex({0, 1, 0})};
    m.add_face(std::vector<PolyF::VertexHandle>(v, v + 4));
    // An occluder over the quad, so AO is below 1 where it is seen.
    const PolyF::VertexHandle w[4] = {m.add_vertex({0, 0, 0.5f}), m.add_vertex({0, 1, 0.5f}),
                                      m.add_vertex({1, 1, 0.5f}), m.add_vertex({1, 0, 0.5f})};
    m.add_face(std::vector<PolyF::VertexHandle>(w, w + 4));
    return m;
  };
  const auto unseen = [](const BakeReport& r) {
    return std::count_if(r.warnings.begin(), r.warnings.end(), [](const Warning& w) {
      return w.message.rfind("ambient occlusion has no visible effect", 0) == 0;
    });
  };
  Scene dark = default_scene();
  dark.light_model.ambient = glm::vec4(0, 0, 0, 1);  // the default light 0's ambient is black too
  BakeOptions opt;
  opt.rays.ao_samples = 16;
  opt.rays.ao_distance = std::numeric_limits<float>::infinity();  // the rays reach the occluder
  BakeReport report;
  PolyF with_ao = quad(), without = quad();
  ASSERT_TRUE(bake_openmesh(with_ao, dark, opt, report));
  EXPECT_EQ(unseen(report), 1);
  ASSERT_TRUE(bake_openmesh(without, dark, BakeOptions{}, report));
  EXPECT_EQ(unseen(report), 0);
  EXPECT_EQ(vertex_colors_of(with_ao), vertex_colors_of(without));

  // bake_mesh on the same triangles gives the same warning, word for word.
  Mesh arrays;
  arrays.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  arrays.triangles = {0, 1, 2, 0, 2, 3};
  BakeResult br;
  ASSERT_TRUE(bake_mesh(arrays, dark, opt, br).ok);
  ASSERT_EQ(unseen(br.report), 1);
  PolyF again = quad();
  ASSERT_TRUE(bake_openmesh(again, dark, opt, report));
  const auto same = std::find_if(report.warnings.begin(), report.warnings.end(), [](const Warning& w) {
    return w.message.rfind("ambient occlusion", 0) == 0;
  });
  ASSERT_NE(same, report.warnings.end());
  EXPECT_EQ(same->message, std::find_if(br.report.warnings.begin(), br.report.warnings.end(), [](const Warning& w) {
                             return w.message.rfind("ambient occlusion", 0) == 0;
                           })->message);

  PolyF lit = quad();
  ASSERT_TRUE(bake_openmesh(lit, default_scene(), opt, report));  // ambient 0.2 * 0.2
  EXPECT_EQ(unseen(report), 0);
  opt.ao_mode = AoMode::full;
  PolyF full = quad();
  ASSERT_TRUE(bake_openmesh(full, dark, opt, report));
  EXPECT_EQ(unseen(report), 0);
}

// A quad whose face normal OpenMesh holds pointing away from the light:
// flat shading takes the mesh's face normal, so the face gets only ambient
// (0.04); with a litbake weighting the computed normal (+z) gets 0.84.
TEST(OpenMeshAdapter, FlatUsesTheMeshFaceNormals) {
  PolyF m;
  const PolyF::VertexHandle v[4] = {m.add_vertex({0, 0, 0}), m.add_vertex({1, 0, 0}), m.add_vertex({1, 1, 0}),
                                    m.add_vertex({0, 1, 0})};
  const PolyF::FaceHandle f = m.add_face(std::vector<PolyF::VertexHandle>(v, v + 4));
  m.request_face_normals();
  m.set_normal(f, PolyF::Normal(0, 0, -1));
  BakeOptions opt;
  opt.shading = Shading::flat;
  BakeReport report;
  ASSERT_TRUE(bake_openmesh(m, default_scene(), opt, report));
  EXPECT_NEAR(m.color(f)[0], 0.04f, 1e-7);
  EXPECT_TRUE(report.counts.file_normals_used);
  opt.normals = NormalSource::computed;
  opt.weighting = NormalWeighting::angle;
  ASSERT_TRUE(bake_openmesh(m, default_scene(), opt, report));
  EXPECT_NEAR(m.color(f)[0], 0.84f, 1e-6);
}

// The polygons of meshes/ngons.obj (a quad, a pentagon, a concave hexagon)
// as a PolyMesh are triangulated as litbake's OBJ reader triangulates them:
// smooth colours equal bake_mesh's on the loaded file, bit for bit, and each
// polygon's flat colour is the mean of bake_mesh's flat colours at its
// vertices (the polygons are planar, so every triangle has the polygon's normal).
TEST(OpenMeshAdapter, PolygonsTriangulatedAsTheReaders) {
  const std::string path = test::project_path("meshes/ngons.obj");
  Mesh mesh;
  Warnings w;
  ASSERT_TRUE(load_mesh(path, mesh, w));
  std::ifstream in(path);
  PolyF om;
  std::vector<std::vector<std::uint32_t>> polygons;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      float x, y, z;
      ls >> x >> y >> z;
      om.add_vertex({x, y, z});
    } else if (tag == "f") {
      std::vector<PolyF::VertexHandle> face;
      polygons.emplace_back();
      for (std::uint32_t i; ls >> i;) {
        face.push_back(om.vertex_handle(i - 1));
        polygons.back().push_back(i - 1);
      }
      om.add_face(face);
    }
  }
  ASSERT_EQ(om.n_faces(), 3u);
  ASSERT_EQ(om.n_vertices(), mesh.vertex_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(same_bits(om.points()[v][k], mesh.positions[3 * v + k]));

  Scene scene = scene_around(mesh.positions);
  BakeOptions opt;
  opt.file_materials = false;  // one material: bake_mesh keeps the file's vertices
  BakeResult want;
  ASSERT_TRUE(bake_mesh(mesh, scene, opt, want));
  BakeReport report;
  ASSERT_TRUE(bake_openmesh(om, scene, opt, report));
  expect_same_colors(want.mesh.colors, vertex_colors_of(om), "ngons smooth");
  EXPECT_EQ(report.counts.input_triangles, mesh.triangle_count());
  EXPECT_EQ(report.counts.polygons_triangulated, 3u);

  opt.shading = Shading::flat;
  ASSERT_TRUE(bake_mesh(mesh, scene, opt, want));
  std::map<std::uint32_t, const float*> at_vertex;  // bake_mesh's flat colour at each mesh vertex
  for (std::size_t c = 0; c < mesh.triangles.size(); ++c) at_vertex[mesh.triangles[c]] = &want.mesh.colors[4 * c];
  std::vector<float> means;
  for (const auto& poly : polygons)
    for (int k = 0; k < 4; ++k) {
      double sum = 0.0;
      for (std::uint32_t v : poly) sum += double(at_vertex.at(v)[k]);
      means.push_back(float(sum / double(poly.size())));
    }
  ASSERT_TRUE(bake_openmesh(om, scene, opt, report));
  expect_same_colors(means, face_colors_of(om), "ngons flat");
}

// Deleted faces (before garbage collection) are left out: not lit, not coloured.
TEST(OpenMeshAdapter, DeletedFacesAreLeftOut) {
  PolyF m;
  m.request_vertex_status();
  m.request_edge_status();
  m.request_halfedge_status();
  m.request_face_status();
  const PolyF::VertexHandle v[4] = {m.add_vertex({0, 0, 0}), m.add_vertex({1, 0, 0}), m.add_vertex({1, 1, 0}),
                                    m.add_vertex({0, 1, 0})};
  const PolyF::FaceHandle keep = m.add_face(v[0], v[1], v[2]);
  const PolyF::FaceHandle gone = m.add_face(v[0], v[2], v[3]);
  m.request_face_colors();
  m.set_color(gone, {0.5f, 0.5f, 0.5f, 0.5f});
  m.delete_face(gone, false);
  BakeOptions opt;
  opt.shading = Shading::flat;
  BakeReport report;
  ASSERT_TRUE(bake_openmesh(m, default_scene(), opt, report));
  EXPECT_EQ(report.counts.input_faces, 1u);
  EXPECT_NEAR(m.color(keep)[0], 0.84f, 1e-6);
  EXPECT_EQ(m.color(gone)[0], 0.5f);
}

TEST(OpenMeshAdapter, CreaseIsRefused) {
  Tri8 m = openmesh_from<Tri8>({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2});
  BakeOptions opt;
  opt.shading = Shading::crease;
  BakeReport report;
  const Status s = bake_openmesh(m, default_scene(), opt, report);
  EXPECT_FALSE(s);
  EXPECT_NE(s.message.find("crease"), std::string::npos);
  EXPECT_FALSE(m.has_vertex_colors());
}

TEST(OpenMeshAdapter, BadArraysAreErrors) {
  const float p[] = {0, 0, 0, 1, 0, 0, 0, 1, NAN};
  const std::uint32_t fv[] = {0, 1, 2}, starts[] = {0, 3};
  PolygonArrays a;
  a.positions = p;
  a.vertex_count = 3;
  a.face_vertices = fv;
  a.face_starts = starts;
  a.face_count = 1;
  PolygonBake out;
  Status s = bake_polygons(a, default_scene(), BakeOptions{}, out);
  EXPECT_EQ(s.message, "vertex 2 has a non-finite coordinate");
  const float q[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::uint32_t bad[] = {0, 1, 5};
  a.positions = q;
  a.face_vertices = bad;
  s = bake_polygons(a, default_scene(), BakeOptions{}, out);
  EXPECT_EQ(s.message, "face 0 uses vertex index 5, but there are 3 vertices");
}

}  // namespace
