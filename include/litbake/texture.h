// litbake/texture.h: sampling a material's diffuse texture at the output
// vertices (--texture bake; docs/textures.md).
#pragma once

#include <litbake/export.h>
#include <litbake/mesh.h>
#include <litbake/status.h>

#include <cstdint>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// Per output vertex of `mesh`, the RGBA its material's diffuse texture gives
// at its texture coordinates (BakedMesh::texcoords), 1 where it has none: the
// factor OpenGL's GL_MODULATE multiplies the lit colour by (OpenGL 2.1
// section 3.8.13, table 3.22: C = Cf Ct, A = Af At). A vertex's material is
// that of the first triangle using it (output vertices are split at material
// boundaries); `triangle_material` holds one per output triangle.
Status sample_textures(const std::vector<NamedMaterial>& materials, const std::vector<std::int32_t>& triangle_material,
                       const BakedMesh& mesh, std::vector<float>& rgba_scale);

#pragma GCC visibility pop
}  // namespace litbake
