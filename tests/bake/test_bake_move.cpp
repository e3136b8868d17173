// bake_mesh(Mesh&&) takes the mesh's arrays where the output uses them as
// they are (src/bake/layout.cpp, the identity layout) and must give exactly what
// bake_mesh(const Mesh&) gives, for every layout: shared vertices with file
// normals (usable or partly not), computed normals, flat, crease, several
// materials, colour material, shadows and AO (the rays need the identity
// layout's receivers).
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace litbake;

namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

struct Case {
  std::string name;
  Mesh mesh;
  Scene scene;
  BakeOptions opt;
  bool identity;  // expected: output vertex i is mesh vertex i
};

std::vector<Case> cases() {
  std::vector<Case> cs;
  const Mesh torus = make_torus(24, 12);
  Scene scene = default_scene();
  {
    Case c{"file normals", torus, scene, {}, true};
    cs.push_back(c);
  }
  {
    Case c{"one NaN file normal", torus, scene, {}, true};
    c.mesh.normals[3 * 5 + 1] = std::numeric_limits<float>::quiet_NaN();
    cs.push_back(c);
  }
  {
    Case c{"computed normals", torus, scene, {}, true};
    c.mesh.normals.clear();
    cs.push_back(c);
  }
  {
    Case c{"flat", torus, scene, {}, false};
    c.opt.shading = Shading::flat;
    cs.push_back(c);
  }
  {
    Case c{"crease", torus, scene, {}, false};
    c.opt.shading = Shading::crease;
    cs.push_back(c);
  }
  {
    Case c{"two materials", torus, scene, {}, false};
    NamedMaterial a, b;
    a.name = "a";
    b.name = "b";
    b.material.diffuse = {0.1f, 0.9f, 0.2f, 1};
    c.mesh.materials = {a, b};
    c.mesh.triangle_material.resize(c.mesh.triangle_count());
    for (std::size_t t = 0; t < c.mesh.triangle_material.size(); ++t) c.mesh.triangle_material[t] = std::int32_t(t % 2);
    cs.push_back(c);
  }
  {
    Case c{"colour material", torus, scene, {}, true};
    c.scene.color_material = ColorMaterial::ambient_and_diffuse;
    c.mesh.colors.resize(4 * c.mesh.vertex_count());
    for (std::size_t i = 0; i < c.mesh.colors.size(); ++i) c.mesh.colors[i] = float(i % 7) / 7.0f;
    cs.push_back(c);
  }
  {
    Case c{"shadows and AO", torus, scene, {}, true};
    c.opt.rays.shadows = true;
    c.opt.rays.ao_samples = 8;
    c.opt.write_ao = true;
    cs.push_back(c);
  }
  return cs;
}

TEST(BakeMove, SameOutputAsTheCopyingOverload) {
  for (Case& c : cases()) {
    const std::size_t nv = c.mesh.vertex_count();
    BakeResult copied, moved;
    ASSERT_TRUE(bake_mesh(c.mesh, c.scene, c.opt, copied).ok) << c.name;
    Mesh owned = c.mesh;
    ASSERT_TRUE(bake_mesh(std::move(owned), c.scene, c.opt, moved).ok) << c.name;
    EXPECT_TRUE(same_bits(copied.mesh.positions, moved.mesh.positions)) << c.name;
    EXPECT_TRUE(same_bits(copied.mesh.normals, moved.mesh.normals)) << c.name;
    EXPECT_TRUE(same_bits(copied.mesh.colors, moved.mesh.colors)) << c.name;
    EXPECT_TRUE(same_bits(copied.mesh.triangles, moved.mesh.triangles)) << c.name;
    EXPECT_TRUE(same_bits(copied.mesh.ao, moved.mesh.ao)) << c.name;
    EXPECT_EQ(copied.report.counts, moved.report.counts) << c.name;

    // The identity layout really is one: the mesh's own vertices and
    // triangles, and the copying overload left the input untouched.
    const BakedMesh& o = moved.mesh;
    if (c.identity) {
      EXPECT_EQ(nv, o.vertex_count()) << c.name;
      EXPECT_TRUE(same_bits(c.mesh.positions, o.positions)) << c.name;
      EXPECT_TRUE(same_bits(c.mesh.triangles, o.triangles)) << c.name;
      EXPECT_EQ(0u, moved.report.counts.duplicated_vertices) << c.name;
    } else {
      EXPECT_GT(o.vertex_count(), nv) << c.name;
    }
    EXPECT_EQ(c.mesh.triangle_count(), o.triangle_count()) << c.name;
    ASSERT_EQ(3 * o.vertex_count(), o.normals.size()) << c.name;
    for (float x : o.normals) ASSERT_TRUE(std::isfinite(x)) << c.name;
    for (float x : o.colors) ASSERT_TRUE(x >= 0.0f && x <= 1.0f) << c.name;
  }
}

// The NaN file normal is replaced by the computed one (docs/robustness.md),
// the usable file normals are kept as they are.
TEST(BakeMove, UnusableFileNormalReplacedOthersKept) {
  Mesh m = make_torus(24, 12);
  const std::vector<float> file = m.normals;
  m.normals[3 * 5 + 1] = std::numeric_limits<float>::quiet_NaN();
  BakeResult r;
  ASSERT_TRUE(bake_mesh(std::move(m), default_scene(), BakeOptions{}, r).ok);
  for (std::size_t v = 0; v < file.size() / 3; ++v) {
    for (int c = 0; c < 3; ++c) {
      if (v == 5) EXPECT_NEAR(file[3 * v + c], r.mesh.normals[3 * v + c], 0.05) << "computed vs analytic normal";
      else EXPECT_EQ(file[3 * v + c], r.mesh.normals[3 * v + c]) << "vertex " << v;
    }
  }
}

}  // namespace
