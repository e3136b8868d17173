// support/surface_scenes.h: the scenes and the mesh that the surface-error,
// least-squares and refinement tests (tests/bake) share.
#pragma once

#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/scene.h>
#include <litbake/surface_error.h>

#include <cstddef>

namespace litbake::test {

// A close white point light in front of a unit sphere, tight highlight.
inline Scene highlight_scene() {
  Scene scene = default_scene();
  scene.lights[0].position = glm::vec4(0.6f, 0.8f, 2.5f, 1.0f);
  scene.material.specular = glm::vec4(1.0f);
  scene.material.shininess = 64.0f;
  return scene;
}

// Only the emission, fed per vertex by the colour material: the lighting at
// a point is the interpolated vertex colour itself, linear over every
// triangle, so the truth equals the interpolated bake.
inline Scene emission_scene() {
  Scene scene = default_scene();
  scene.lights.clear();
  scene.material = Material{};
  scene.material.ambient = glm::vec4(0, 0, 0, 1);
  scene.material.diffuse = glm::vec4(0, 0, 0, 1);
  scene.color_material = ColorMaterial::emission;
  return scene;
}

// make_plane(n) with scattered per-vertex colours (residues of v mod three
// primes, no pattern across the grid), alpha 1: with emission_scene() a
// field that is linear on every triangle but on no larger piece.
inline Mesh plane_with_scattered_colors(int n) {
  Mesh mesh = make_plane(n);
  mesh.colors.resize(4 * mesh.vertex_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    mesh.colors[4 * v] = float((v * 37) % 101) / 100.0f;
    mesh.colors[4 * v + 1] = float((v * 53) % 89) / 88.0f;
    mesh.colors[4 * v + 2] = float((v * 11) % 13) / 12.0f;
    mesh.colors[4 * v + 3] = 1.0f;
  }
  return mesh;
}

// A baked mesh as the surface error takes it (the scene's one material).
inline BakedSurface surface_of(const BakedMesh& m) {
  BakedSurface s;
  s.positions = m.positions.data();
  s.normals = m.normals.data();
  s.baked = m.colors.data();
  s.vertex_count = m.vertex_count();
  s.triangles = m.triangles.data();
  s.triangle_count = m.triangle_count();
  s.back = m.back.empty() ? nullptr : m.back.data();
  s.faces_per_side = m.faces_per_side;
  return s;
}

}  // namespace litbake::test
