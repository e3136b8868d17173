// bake/counts.h: the BakeCounts that bake_mesh (bake/bake.cpp) and
// bake_polygons (openmesh/bake_polygons.cpp) take alike from the load's
// counts, the normals stage's and the scene. Internal, inline for
// litbake_openmesh (a shared litbake exports only the public API).
#pragma once

#include <litbake/bake.h>
#include <litbake/mesh.h>
#include <litbake/normals.h>
#include <litbake/scene.h>

namespace litbake::detail {

inline void count_common(const LoadCounts& loaded, const NormalStats& normals, const Scene& scene, BakeCounts& c) {
  c.degenerate_faces = normals.degenerate_faces;
  c.repeated_index_faces = loaded.repeated_index_faces;
  c.polygons_triangulated = loaded.polygons_triangulated;
  c.skipped_points_lines = loaded.skipped_elements;
  c.unused_vertices = normals.unused_vertices;
  c.fallback_normals = normals.fallback_vertices;
  c.lights = scene.lights.size();
}

}  // namespace litbake::detail
