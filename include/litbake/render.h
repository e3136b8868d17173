// litbake/render.h: pictures of baked meshes (Embree primary rays).
//
// render_mesh draws a mesh with its vertex colours interpolated across each
// triangle (barycentric, which is perspective-correct) and no lighting: the
// bake is the lighting. Both sides of every triangle are drawn. Each pixel
// averages a fixed stratified pattern of samples x samples subpixel rays (a
// box filter, like a multisample resolve), so pictures are antialiased and
// identical from run to run and for any thread count. Colours are averaged
// as the display values they are (what OpenGL's Gouraud shading and its
// multisample resolve do), not in linear light.
//
// Camera: a view matrix maps mesh space to eye space, where the camera looks
// down -z with +y up (OpenGL's convention, the scene's modelview). The frame
// is fitted to the mesh: an orthographic window, or a perspective frustum
// from the eye, that holds every vertex with a margin and has the image's
// aspect ratio.
//
// Cameras inside the mesh (a room seen from within): when part of the mesh is
// behind the eye, a perspective view cannot hold every vertex, so it shows a
// fixed field of view (RenderOptions::fov, vertically) and is clipped at a
// near plane: primary rays start at eye-space depth `near` (View::near), so
// geometry nearer than that (and behind the eye) is not drawn.
#pragma once

#include <litbake/export.h>
#include <litbake/image.h>
#include <litbake/status.h>

#include <glm/glm.hpp>

#include <functional>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// Named "auto", "ortho" and "perspective" (option_values<Projection>, options.h).
enum class Projection { automatic, orthographic, perspective };

// A fitted camera: eye space from `view`, and the window on the image plane.
// Orthographic: the window is in eye-space units at any depth. Perspective:
// the window is on the plane z = -1 (x/-z, y/-z), the eye at the origin.
struct View {
  glm::mat4 view{1.0f};              // mesh space -> eye space
  bool perspective = false;
  float left = -1, right = 1, bottom = -1, top = 1;
  float near = 0.0f;                 // perspective: rays start at this eye-space depth (0: at the eye)
};

// How far render_mesh is: picture rows finished.
struct RenderProgress {
  int rows_done = 0;
  int rows_total = 0;
  double elapsed_s = 0.0;  // since the start of the render (BVH build included)
};

struct RenderOptions {
  int width = 800, height = 600;
  int samples = 4;                   // samples x samples rays per pixel (>= 1)
  glm::vec4 background{1.0f, 1.0f, 1.0f, 1.0f};  // display values, RGBA
  Projection projection = Projection::automatic;  // automatic: see fit_view
  // The caller chose the camera (--camera, a scene's camera or modelview):
  // with `automatic`, a camera inside the mesh's bounding box looks through a
  // near plane instead of switching to orthographic.
  bool explicit_camera = false;
  float fov = 60.0f;                 // degrees, vertical: perspective with part of the mesh behind the eye
  float near = 0.0f;                 // that case's near plane depth (mesh units); 0 = 1e-4 of the bounding-box diagonal
  float margin = 0.05f;              // fraction of the window left free on each side
  int threads = 0;                   // 0 = all cores
  // Called from a worker thread, never concurrently, about 10 times a second
  // and once at the end (rows_done == rows_total).
  std::function<void(const RenderProgress&)> progress{};
};

// Fits a frame around `positions` (3 floats each, mesh space) for the camera
// `view`. `automatic` chooses perspective when every vertex has eye-space
// z < 0 (in front of the eye); else perspective through the near plane when
// options.explicit_camera and the eye is inside the mesh's bounding box; else
// orthographic. `perspective` with part of the mesh behind the eye is the
// near-plane view (fov, near). Fails on an empty or non-finite mesh.
Status fit_view(const std::vector<float>& positions, const glm::mat4& view, const RenderOptions& options, View& out);

// Renders `mesh` (positions, colors, triangles; normals unused). Colours are
// RGBA in [0, 1] (clamped); alpha is coverage times the vertex alpha,
// composited over the background.
Status render_mesh(const BakedMesh& mesh, const View& view, const RenderOptions& options, Image& out);

// Reads a mesh for rendering, any format load_mesh reads (formats.h):
// .gltf/.glb through read_gltf (linear COLOR_0 turned back into display
// values), every other format through load_mesh (colours as stored; meshes
// without colours are drawn light grey); `limits` as load_mesh's.
Status load_for_render(const std::string& path, BakedMesh& out, Warnings& warnings, const LoadLimits& limits = {});

#pragma GCC visibility pop
}  // namespace litbake
