// litbake/litbake.h: the whole public API of the core library
// (target litbake::litbake), in pipeline order.
//
// The extras (target litbake::extras: render, PNG pictures, compare reports,
// mesh statistics, generated meshes) have their own headers: <litbake/render.h>,
// <litbake/image.h>, <litbake/compare.h>, <litbake/info.h>, <litbake/generate.h>.
#pragma once

#include <litbake/version.h>
#include <litbake/status.h>

#include <litbake/formats.h>  // load and write: the format table
#include <litbake/mesh.h>     // load: the Mesh and its readers
#include <litbake/normals.h>  // normals: face, vertex and crease normals
#include <litbake/scene.h>    // shade: OpenGL state as a scene
#include <litbake/lighting.h> // shade: the lighting kernels
#include <litbake/texture.h>  // shade: diffuse textures sampled at the vertices
#include <litbake/rays.h>     // rays: shadows and ambient occlusion
#include <litbake/bake.h>     // bake: the whole pipeline
#include <litbake/export.h>   // write: PLY, OBJ, .om (write_mesh)
#include <litbake/gltf.h>     // write: glTF 2.0
