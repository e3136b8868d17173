// extras/render.cpp: pictures of baked meshes (render.h): one Embree primary
// ray per subpixel sample, the hit triangle's vertex colours interpolated.
// The Embree device and scene are rays/embree_scene.h's.
#include <litbake/formats.h>
#include <litbake/gltf.h>
#include <litbake/mesh.h>
#include <litbake/options.h>
#include <litbake/render.h>

#include "rays/embree_scene.h"
#include "base/progress.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>

namespace litbake {

// The names of --projection and Python's `projection` (options.h).
template <>
std::span<const OptionValue<Projection>> option_values<Projection>() {
  static constexpr OptionValue<Projection> v[] = {{Projection::automatic, "auto"},
                                                  {Projection::orthographic, "ortho"},
                                                  {Projection::perspective, "perspective"}};
  return v;
}

namespace {

// Fits [lo, hi] x [lo, hi] into a window of the given aspect with a margin.
void fit_window(double xmin, double xmax, double ymin, double ymax, double aspect, double margin, View& v) {
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  double hx = 0.5 * (xmax - xmin), hy = 0.5 * (ymax - ymin);
  if (!(hx > 0.0) && !(hy > 0.0)) hx = hy = 1.0;
  const double k = 1.0 / std::max(1e-3, 1.0 - 2.0 * margin);
  const double h = std::max(hy, hx / aspect) * k;
  v.left = float(cx - h * aspect);
  v.right = float(cx + h * aspect);
  v.bottom = float(cy - h);
  v.top = float(cy + h);
}

// The view must map eye space back to mesh space (rays are cast in mesh
// space) and put the eye where Embree can trace from: a singular or
// non-finite modelview, or an eye beyond +-1e18, is refused.
Status check_view(const glm::mat4& view) {
  const glm::dmat4 v(view);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(v[c][r])) return Status::error("the view matrix has a non-finite entry");
  const double det = glm::determinant(v);
  if (!std::isfinite(det) || det == 0.0) return Status::error("the view matrix cannot be inverted (it is singular)");
  const glm::dmat4 inv = glm::inverse(v);
  const glm::dvec4 eye = inv * glm::dvec4(0, 0, 0, 1);
  // Ray directions are the inverse applied to window directions: an inverse
  // with entries beyond Embree's range gives rays it cannot trace.
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!(std::fabs(inv[c][r]) <= detail::kEmbreeCoordinateLimit))
        return Status::error("the view matrix is nearly singular (its inverse has entries beyond +-1e18)");
  if (!(std::fabs(eye.x) <= detail::kEmbreeCoordinateLimit && std::fabs(eye.y) <= detail::kEmbreeCoordinateLimit &&
        std::fabs(eye.z) <= detail::kEmbreeCoordinateLimit))
    return Status::error("the view puts the eye beyond +-1e18, where Embree cannot trace rays");
  return Status::success();
}

}  // namespace

Status fit_view(const std::vector<float>& positions, const glm::mat4& view, const RenderOptions& opt, View& out) {
  if (Status s = check_view(view); !s) return s;
  const std::size_t nv = positions.size() / 3;
  if (nv == 0) return Status::error("nothing to render: the mesh has no vertices");
  if (opt.width <= 0 || opt.height <= 0) return Status::error("image size must be positive");
  out = View{};
  out.view = view;
  bool all_front = true;
  glm::dvec3 lo(1e300), hi(-1e300);  // the mesh's bounding box
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  std::vector<glm::dvec3> eye(nv);
  const glm::dmat4 V(view);
  for (std::size_t i = 0; i < nv; ++i) {
    const glm::dvec4 e = V * glm::dvec4(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0);
    if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.z))
      return Status::error("nothing to render: non-finite vertex position");
    eye[i] = glm::dvec3(e);
    const glm::dvec3 p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    all_front = all_front && e.z < 0.0;
  }
  const glm::dvec3 eye_mesh(glm::inverse(V) * glm::dvec4(0, 0, 0, 1));
  const bool eye_inside = glm::all(glm::greaterThanEqual(eye_mesh, lo)) && glm::all(glm::lessThanEqual(eye_mesh, hi));
  const bool clipped = !all_front && (opt.projection == Projection::perspective ||
                                      (opt.projection == Projection::automatic && opt.explicit_camera && eye_inside));
  if (clipped) {
    // Part of the mesh is behind the eye: a fixed field of view and a near plane.
    if (!(opt.fov > 0.0f && opt.fov < 180.0f)) return Status::error("field of view must be in (0, 180) degrees");
    out.perspective = true;
    out.near = opt.near > 0.0f ? opt.near : float(1e-4 * glm::length(hi - lo));
    const double t = std::tan(0.5 * double(opt.fov) * 3.14159265358979323846 / 180.0);
    const double aspect = double(opt.width) / double(opt.height);
    out.left = float(-t * aspect);
    out.right = float(t * aspect);
    out.bottom = float(-t);
    out.top = float(t);
    return Status::success();
  }
  out.perspective = opt.projection == Projection::perspective || (opt.projection == Projection::automatic && all_front);
  for (const glm::dvec3& e : eye) {
    const double x = out.perspective ? e.x / -e.z : e.x, y = out.perspective ? e.y / -e.z : e.y;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  fit_window(x0, x1, y0, y1, double(opt.width) / double(opt.height), double(opt.margin), out);
  return Status::success();
}

namespace {

// The fitted view as rays in mesh space.
struct RayCamera {
  glm::dmat4 inv;      // eye space -> mesh space
  glm::dvec3 origin;   // perspective: the eye, in mesh space
  double front = 0.0;  // orthographic: eye-space z the rays start at, in front of every vertex
};

RayCamera make_camera(const BakedMesh& mesh, const View& view) {
  RayCamera cam;
  cam.inv = glm::inverse(glm::dmat4(view.view));
  cam.origin = glm::dvec3(cam.inv * glm::dvec4(0, 0, 0, 1));
  const std::size_t nv = mesh.vertex_count();
  if (view.perspective || nv == 0) return cam;
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < nv; ++i) {
    const glm::dvec3 p(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]);
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  cam.front = -std::numeric_limits<double>::infinity();
  const glm::dmat4 V(view.view);
  for (std::size_t i = 0; i < nv; ++i)
    cam.front = std::max(cam.front, (V * glm::dvec4(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                                                    mesh.positions[3 * i + 2], 1.0)).z);
  cam.front += 1.0 + 1e-3 * glm::length(hi - lo);
  return cam;
}

// The primary ray through (u, v) of the window (0..1 from the top left).
RTCRayHit primary_ray(const View& view, const RayCamera& cam, double u, double v) {
  const double wx = view.left + u * (double(view.right) - view.left);
  const double wy = view.top - v * (double(view.top) - view.bottom);
  glm::dvec3 org, dir;
  if (view.perspective) {
    org = cam.origin;
    dir = glm::dvec3(cam.inv * glm::dvec4(wx, wy, -1.0, 0.0));
  } else {
    org = glm::dvec3(cam.inv * glm::dvec4(wx, wy, cam.front, 1.0));
    dir = glm::dvec3(cam.inv * glm::dvec4(0.0, 0.0, -1.0, 0.0));
  }
  RTCRayHit rh;
  rh.ray.org_x = float(org.x);
  rh.ray.org_y = float(org.y);
  rh.ray.org_z = float(org.z);
  rh.ray.dir_x = float(dir.x);
  rh.ray.dir_y = float(dir.y);
  rh.ray.dir_z = float(dir.z);
  // The perspective ray's direction has eye-space z = -1, so t is eye-space
  // depth and tnear clips at the plane z = -near.
  rh.ray.tnear = view.perspective ? view.near : 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// The colour at a hit: the triangle's vertex colours, barycentric, clamped to [0, 1].
void hit_color(const BakedMesh& mesh, const RTCHit& hit, double c[4]) {
  const std::uint32_t* tri = &mesh.triangles[3 * std::size_t(hit.primID)];
  const double b1 = hit.u, b2 = hit.v, b0 = 1.0 - b1 - b2;
  const float* c0 = &mesh.colors[4 * std::size_t(tri[0])];
  const float* c1 = &mesh.colors[4 * std::size_t(tri[1])];
  const float* c2 = &mesh.colors[4 * std::size_t(tri[2])];
  for (int k = 0; k < 4; ++k) c[k] = std::clamp(b0 * c0[k] + b1 * c1[k] + b2 * c2[k], 0.0, 1.0);
}

// One pixel from the sum of its `n` samples (premultiplied colour and
// coverage), over the background: colour = sum(c * a) / n + bg * (1 - coverage).
void resolve_pixel(const double acc[4], double n, const float bg[4], std::uint8_t* o) {
  const double cov = acc[3] / n;
  const double a_out = cov + bg[3] * (1.0 - cov);
  for (int k = 0; k < 3; ++k) {
    const double premul = acc[k] / n + double(bg[k]) * bg[3] * (1.0 - cov);
    const double val = a_out > 0.0 ? premul / a_out : 0.0;
    o[k] = std::uint8_t(std::lround(std::clamp(val, 0.0, 1.0) * 255.0));
  }
  o[3] = std::uint8_t(std::lround(std::clamp(a_out, 0.0, 1.0) * 255.0));
}

// Rows [rows) of the picture: samples x samples rays per pixel.
void render_rows(RTCScene scene, const BakedMesh& mesh, const View& view, const RayCamera& cam,
                 const RenderOptions& opt, const float bg[4], const tbb::blocked_range<int>& rows, Image& out) {
  const int W = opt.width, H = opt.height, S = opt.samples;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (int py = rows.begin(); py != rows.end(); ++py) {
    for (int px = 0; px < W; ++px) {
      double acc[4] = {0, 0, 0, 0};  // premultiplied colour + coverage
      for (int sy = 0; sy < S; ++sy)
        for (int sx = 0; sx < S; ++sx) {
          const double u = (px + (sx + 0.5) / S) / W, v = (py + (sy + 0.5) / S) / H;
          RTCRayHit rh = primary_ray(view, cam, u, v);
          rtcIntersect1(scene, &ctx, &rh);
          if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
          double c[4];
          hit_color(mesh, rh.hit, c);
          for (int k = 0; k < 3; ++k) acc[k] += c[k] * c[3];
          acc[3] += c[3];
        }
      resolve_pixel(acc, double(S) * S, bg, out.at(px, py));
    }
  }
}

}  // namespace

Status render_mesh(const BakedMesh& mesh, const View& view, const RenderOptions& opt, Image& out) {
  const auto start = detail::ThrottledProgress::Clock::now();
  const std::size_t nv = mesh.vertex_count();
  if (opt.width <= 0 || opt.height <= 0 || opt.samples < 1) return Status::error("bad image size or sample count");
  if (mesh.colors.size() != 4 * nv) return Status::error("internal: colour array does not match the vertices");
  for (std::uint32_t i : mesh.triangles)
    if (i >= nv) return Status::error("triangle index out of range");

  detail::EmbreeScene es;
  detail::EmbreeMesh em;
  em.positions = mesh.positions.data();
  em.vertex_count = nv;
  em.triangles = mesh.triangles.data();
  em.triangle_count = mesh.triangle_count();
  detail::EmbreeBuild how;
  how.quality = RTC_BUILD_QUALITY_HIGH;
  if (Status s = es.build(em, how); !s) return s;

  const RayCamera cam = make_camera(mesh, view);
  out = Image(opt.width, opt.height);
  const float bg[4] = {std::clamp(opt.background.r, 0.0f, 1.0f), std::clamp(opt.background.g, 0.0f, 1.0f),
                       std::clamp(opt.background.b, 0.0f, 1.0f), std::clamp(opt.background.a, 0.0f, 1.0f)};
  detail::ThrottledProgress::Report report;
  if (opt.progress)
    report = [&opt](std::uint64_t done, std::uint64_t total, double elapsed_s) {
      opt.progress(RenderProgress{int(done), int(total), elapsed_s});
    };
  detail::ThrottledProgress progress(std::move(report), start, std::uint64_t(opt.height));
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, opt.height, 4), [&](const tbb::blocked_range<int>& rows) {
      render_rows(es.scene(), mesh, view, cam, opt, bg, rows, out);
      progress.add(std::uint64_t(rows.size()));
      progress.report(false);
    });
  };
  if (opt.threads > 0) tbb::task_arena(opt.threads).execute(run);
  else run();
  progress.report(true);
  return es.status("tracing");
}

Status load_for_render(const std::string& path, BakedMesh& out, Warnings& warnings, const LoadLimits& limits) {
  out = BakedMesh{};
  // glTF through read_gltf, which keeps its colours as they are (no grey);
  // every other format litbake reads through load_mesh.
  const FormatInfo* format = format_for_path(path);
  if (format && (format->id == "gltf" || format->id == "glb"))
    return read_gltf(path, out, warnings, limits);
  Mesh m;
  if (Status s = load_mesh(path, m, warnings, limits); !s) return s;
  out.positions = std::move(m.positions);
  out.triangles = std::move(m.triangles);
  if (m.has_colors()) {
    out.colors = std::move(m.colors);
  } else {
    warnings.push_back("the file has no vertex colours: drawn light grey");
    out.colors.assign(4 * out.vertex_count(), 0.8f);
    for (std::size_t i = 0; i < out.vertex_count(); ++i) out.colors[4 * i + 3] = 1.0f;
  }
  return Status::success();
}

}  // namespace litbake
