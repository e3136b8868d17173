// surface/surface_error.cpp: the error of a bake against per-pixel lighting
// (surface_error.h, surface/surface_truth.h): stratified samples inside every
// triangle, lit in blocks by the bake's own kernel, compared with the
// interpolated vertex colours.
#include <litbake/surface_error.h>

#include "bake/bounces.h"
#include "base/timing.h"
#include "shade/shade_groups.h"
#include "surface/surface_bounces.h"
#include "surface/surface_truth.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <numeric>
#include <optional>

namespace litbake {
namespace {

glm::dvec3 vertex_position(const float* positions, std::uint32_t v) {
  return glm::dvec3(positions[3 * std::size_t(v)], positions[3 * std::size_t(v) + 1], positions[3 * std::size_t(v) + 2]);
}

double triangle_area(const float* positions, const std::uint32_t* tri) {
  const glm::dvec3 p0 = vertex_position(positions, tri[0]);
  const double a = 0.5 * glm::length(glm::cross(vertex_position(positions, tri[1]) - p0,
                                                vertex_position(positions, tri[2]) - p0));
  return std::isfinite(a) ? a : 0.0;
}

// Samples lit per kernel call and per compute_visibility call: bounds the
// memory of a measurement on large meshes. With bounces, 2^20 gather rays a
// block (12 bytes each), counting a sample's gather at its most (max_samples
// with a noise bound), and 1,024 samples at least.
constexpr std::size_t kBlock = std::size_t(1) << 20;

// The gather rays a sample may take.
int sample_gather_rays(const RayOptions& rays) {
  return std::max(1, rays.noise > 0.0 ? std::max(rays.bounce_samples, rays.max_samples) : rays.bounce_samples);
}

}  // namespace

std::size_t truth_block_samples(const RayOptions& rays) {
  return rays.bounces > 0 ? std::max<std::size_t>(1024, kBlock / std::size_t(sample_gather_rays(rays))) : kBlock;
}

double truth_block_gather_rays(const RayOptions& rays) {
  if (rays.bounces <= 0) return 0.0;
  return double(truth_block_samples(rays)) * double(sample_gather_rays(rays)) * (rays.noise > 0.0 ? 2.0 : 1.0);
}

namespace {

// The samples of one block, gathered for the kernel.
struct SampleBlock {
  std::vector<float> positions, normals, colors, visibility, ao, truth;
  std::vector<std::uint32_t> faces;       // per sample: the front copy of its triangle
  std::vector<std::int32_t> material;     // per sample: its triangle's material, with materials
  std::vector<std::uint8_t> back;         // per sample: 1 where its triangle shows the back, with sides
  GatherHits hits;                        // with bounces: the samples' gather rays
};

// Linear interpolation of the N-float attribute `a` (N floats per vertex) of
// triangle `tri` at barycentrics (b1, b2).
template <int N>
glm::vec<N, float> lerp(const float* a, const std::uint32_t* tri, float b1, float b2) {
  const float b0 = 1.0f - b1 - b2;
  glm::vec<N, float> r(0.0f);
  for (int c = 0; c < N; ++c)
    r[c] = b0 * a[N * std::size_t(tri[0]) + c] + b1 * a[N * std::size_t(tri[1]) + c] + b2 * a[N * std::size_t(tri[2]) + c];
  return r;
}

// The samples' rays (shadows, AO, bounce gathering) for block b, receivers inside their
// triangles; `lit` hears of the block's progress as samples, s0 + the share
// of the block's rays traced.
Status trace_block(const BakedSurface& surf, const PreparedLighting& lighting, const SurfaceErrorOptions& opt,
                   std::size_t s0, SampleBlock& b, const SamplesLit& lit, const GatherEstimate* estimate,
                   const GatherEmission* emission, const NoiseWeights* weights) {
  b.visibility.clear();
  b.ao.clear();
  if (!opt.rays.shadows && opt.rays.ao_samples <= 0 && opt.rays.bounces <= 0) return Status::success();
  const std::size_t n = b.faces.size();
  RayOptions rays = opt.rays;
  rays.progress = nullptr;
  if (lit)
    rays.progress = [&](const RayProgress& p) {
      if (p.rays_total > 0) lit(s0 + std::uint64_t(double(n) * double(p.rays_done) / double(p.rays_total)));
    };
  const RayGeometry geometry{surf.positions, surf.vertex_count, surf.triangles, front_count(surf)};
  RayReceivers receivers;
  receivers.normals = b.normals.data();
  receivers.count = n;
  receivers.positions = b.positions.data();
  receivers.faces = b.faces.data();
  return compute_visibility(geometry, receivers, lighting, rays, b.visibility, b.ao, nullptr,
                            opt.rays.bounces > 0 ? &b.hits : nullptr, estimate, emission, weights);
}

// Lights samples [s0, s1) into block.truth (4 per sample), one kernel call
// per (material, side) over the samples that use it, plus the bounce light
// with `bounces` (unclamped until it is added).
Status light_block(const BakedSurface& surf, const PreparedLighting& lighting, const SurfaceErrorOptions& opt,
                   const SurfaceSamples& samples, std::size_t s0, std::size_t s1, SampleBlock& b,
                   const detail::SurfaceBounces* bounces, const SamplesLit& lit) {
  const std::size_t n = s1 - s0;
  b.positions.resize(3 * n);
  b.normals.resize(3 * n);
  b.faces.resize(n);
  if (surf.input_colors) b.colors.resize(4 * n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t s = s0 + j;
    const std::uint32_t t = samples.triangle[s];
    const std::uint32_t* tri = surf.triangles + 3 * std::size_t(t);
    const float b1 = samples.bary[2 * s], b2 = samples.bary[2 * s + 1];
    const glm::vec3 p = lerp<3>(surf.positions, tri, b1, b2);
    glm::vec3 nrm = lerp<3>(surf.normals, tri, b1, b2);
    const float len = glm::length(nrm);
    if (len > 0.0f && std::isfinite(len)) nrm /= len;  // else left as is: the kernel's own fallback
    std::copy_n(&p[0], 3, &b.positions[3 * j]);
    std::copy_n(&nrm[0], 3, &b.normals[3 * j]);
    b.faces[j] = front_copy(surf, t);
    if (surf.input_colors) {
      const glm::vec4 c = lerp<4>(surf.input_colors, tri, b1, b2);
      std::copy_n(&c[0], 4, &b.colors[4 * j]);
    }
  }
  // Each sample with its triangle's material and side, as the bake's shade
  // stage lights its vertices (shade/shade_groups.h).
  b.material.assign(surf.triangle_material ? n : 0, -1);
  b.back.assign(surf.back ? n : 0, 0);
  for (std::size_t j = 0; j < n; ++j) {
    if (surf.triangle_material) b.material[j] = surf.triangle_material[b.faces[j]];
    if (surf.back) b.back[j] = surf.back[surf.triangles[3 * std::size_t(samples.triangle[s0 + j])]];
  }
  detail::VertexMaterials materials;
  materials.materials = std::span<const Material>(surf.materials, surf.triangle_material ? surf.material_count : 0);
  materials.material = surf.triangle_material ? b.material.data() : nullptr;
  materials.back = surf.back ? b.back.data() : nullptr;
  // The samples as the kernel lights them; their visibility and AO once traced.
  VertexArrays in{b.positions.data(), b.normals.data(), surf.input_colors ? b.colors.data() : nullptr, n, nullptr,
                  nullptr};
  // With bounces, the samples' rho (for their final gather, and with a noise
  // bound for its adaptive estimate, surface_bounces.h), lit once.
  std::vector<double> rho;
  GatherEstimate estimate;
  if (bounces) {
    if (Status s = detail::sample_reflectance(lighting, opt, in, materials, rho); !s) return s;
    if (opt.rays.noise > 0.0) estimate = detail::sample_gather_estimate(lighting, *bounces, rho);
  }
  const std::optional<GatherEmission> emission =
      bounces ? detail::gather_emission(bounces->sides, bounces->emission, bounces->emits) : std::nullopt;
  ShadeOptions shade = opt.shade;
  if (bounces) shade.clamp = false;
  // With a noise bound, the samples' AO and soft shadows bound the colour's
  // standard error, as the bake's vertices do (noise_weights).
  const detail::NoiseWeightArrays weights = detail::noise_weights(lighting, in, materials, shade, opt.rays);
  const NoiseWeights weight_view = weights.view();
  if (Status s = trace_block(surf, lighting, opt, s0, b, lit, estimate.value ? &estimate : nullptr,
                             emission ? &*emission : nullptr, &weight_view);
      !s)
    return s;
  in.light_visibility = b.visibility.empty() ? nullptr : b.visibility.data();
  in.ambient_occlusion = b.ao.empty() ? nullptr : b.ao.data();
  b.truth.resize(4 * n);
  detail::shade_by_material(lighting, in, materials, shade, b.truth.data());
  if (!bounces) return Status::success();
  detail::add_sample_bounces(lighting, *bounces, b.hits, rho, n, b.truth.data());
  if (opt.shade.clamp)
    for (float& v : b.truth) v = std::clamp(v, 0.0f, 1.0f);
  return Status::success();
}

// Lights the samples in blocks (bounded memory) and calls fn(s0, s1, truth)
// for samples [s0, s1) in order, truth holding 4 floats (RGBA, as the kernel
// returns them) per sample.
Status for_each_truth_block(const BakedSurface& surf, const PreparedLighting& lighting, const SurfaceErrorOptions& opt,
                            const SurfaceSamples& samples, const SamplesLit& lit,
                            const std::function<void(std::size_t, std::size_t, const float*)>& fn) {
  SampleBlock block;
  const std::size_t n = samples.triangle.size(), per_block = truth_block_samples(opt.rays);
  detail::SurfaceBounces bounces;
  if (opt.rays.bounces > 0 && n > 0)
    if (Status s = detail::prepare_surface_bounces(surf, lighting, opt, bounces); !s) return s;
  for (std::size_t s0 = 0; s0 < n; s0 += per_block) {
    const std::size_t s1 = std::min(n, s0 + per_block);
    if (Status s = light_block(surf, lighting, opt, samples, s0, s1, block, opt.rays.bounces > 0 ? &bounces : nullptr,
                               lit);
        !s)
      return s;
    fn(s0, s1, block.truth.data());
    if (lit) lit(s1);
  }
  return Status::success();
}

}  // namespace

// What the display shows for a colour value: clamped, and 8-bit if quantized.
float displayed(float c, bool quantized) {
  if (quantized) return float(quantize_unorm8(c)) / 255.0f;
  return c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;  // also maps NaN to 0
}

namespace {

// Each triangle's area, and its grid's k: about sqrt(density) for a
// triangle of the unit area (`unit_area`, or the mean where that is 0),
// more for larger ones, from 1 to 4096. Returns the unit.
double sample_grids(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count,
                    double density, double unit_area, std::vector<double>& area, std::vector<std::uint32_t>& k) {
  area.assign(triangle_count, 0.0);
  double total = 0.0;
  for (std::size_t t = 0; t < triangle_count; ++t) total += area[t] = triangle_area(positions, triangles + 3 * t);
  const double unit = unit_area > 0.0 ? unit_area : (triangle_count ? total / double(triangle_count) : 0.0);
  k.resize(triangle_count);
  for (std::size_t t = 0; t < triangle_count; ++t) {
    // Scaled by 1 - 1e-5 before the ceiling: equal triangles whose areas
    // differ by float rounding of their corners (a regular grid) get the same k.
    const double want =
        unit > 0.0 ? std::ceil(std::sqrt(std::max(density, 0.0) * area[t] / unit) * (1.0 - 1e-5)) : 1.0;
    k[t] = std::uint32_t(std::clamp(want, 1.0, 4096.0));
  }
  return unit;
}

}  // namespace

double mean_triangle_area(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count) {
  std::vector<double> area;
  std::vector<std::uint32_t> k;
  return sample_grids(positions, triangles, triangle_count, 1.0, 0.0, area, k);
}

std::uint64_t surface_sample_count(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count,
                                   double density, double unit_area) {
  std::vector<double> area;
  std::vector<std::uint32_t> k;
  sample_grids(positions, triangles, triangle_count, density, unit_area, area, k);
  std::uint64_t count = 0;
  for (std::uint32_t g : k) count += 3 * std::uint64_t(g) * g;
  return count;
}

SurfaceSamples surface_samples(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count,
                               double density, double unit_area) {
  SurfaceSamples out;
  std::vector<double> area;
  out.unit = sample_grids(positions, triangles, triangle_count, density, unit_area, area, out.k);
  std::size_t count = 0;
  for (std::uint32_t k : out.k) count += std::size_t(k) * k;
  out.triangle.resize(3 * count);
  out.bary.resize(6 * count);
  out.weight.resize(3 * count);
  std::size_t s = 0;
  // The three points of the degree-2 rule in a sub-triangle (corners a, b, c
  // in barycentrics of the whole triangle): (2/3, 1/6, 1/6) and its
  // permutations, each with a third of the sub-triangle's area (Strang and
  // Fix, "An Analysis of the Finite Element Method", 1973, table 4.1).
  const auto push = [&](std::uint32_t t, double w, const double (&a)[2], const double (&b)[2], const double (&c)[2]) {
    const double* corner[3] = {a, b, c};
    for (int q = 0; q < 3; ++q) {
      double u = 0.0, v = 0.0;
      for (int r = 0; r < 3; ++r) {
        const double f = r == q ? 2.0 / 3.0 : 1.0 / 6.0;
        u += f * corner[r][0];
        v += f * corner[r][1];
      }
      out.triangle[s] = t;
      out.bary[2 * s] = float(u);
      out.bary[2 * s + 1] = float(v);
      out.weight[s] = w;
      ++s;
    }
  };
  for (std::size_t t = 0; t < triangle_count; ++t) {
    const std::uint32_t k = out.k[t];
    const double w = area[t] / (3.0 * double(k) * k), h = 1.0 / double(k);
    // Grid cell (i, j), i + j < k, in (b1, b2): the upward sub-triangle
    // (i, j), (i+1, j), (i, j+1) and, where i + j < k - 1, the downward one
    // (i+1, j), (i+1, j+1), (i, j+1): k(k+1)/2 + k(k-1)/2 = k^2 in all.
    for (std::uint32_t i = 0; i < k; ++i) {
      for (std::uint32_t j = 0; i + j < k; ++j) {
        const double p00[2] = {i * h, j * h}, p10[2] = {(i + 1) * h, j * h}, p01[2] = {i * h, (j + 1) * h};
        push(std::uint32_t(t), w, p00, p10, p01);
        if (i + j + 1 < k) {
          const double p11[2] = {(i + 1) * h, (j + 1) * h};
          push(std::uint32_t(t), w, p10, p11, p01);
        }
      }
    }
  }
  return out;
}

Status surface_truth(const BakedSurface& surf, const PreparedLighting& lighting, const SurfaceErrorOptions& opt,
                     const SurfaceSamples& samples, std::vector<float>& truth, const SamplesLit& lit) {
  truth.resize(3 * samples.triangle.size());
  const bool clamp = opt.shade.clamp;
  return for_each_truth_block(surf, lighting, opt, samples, lit, [&](std::size_t s0, std::size_t s1, const float* t) {
    for (std::size_t s = s0; s < s1; ++s)
      for (int c = 0; c < 3; ++c) {
        const float v = t[4 * (s - s0) + c];
        truth[3 * s + c] = clamp ? displayed(v, false) : v;
      }
  });
}

void measure_against(const BakedSurface& surf, const SurfaceErrorOptions& opt, const SurfaceSamples& samples,
                     const float* truth, SurfaceError& out, std::vector<float>* triangle_rms) {
  const std::size_t n = samples.triangle.size();
  if (triangle_rms) triangle_rms->assign(surf.triangle_count, 0.0f);
  std::vector<double> triangle_sq(surf.triangle_count, 0.0), triangle_w(surf.triangle_count, 0.0);
  std::vector<float> worst(n);  // per sample: its largest channel error, in steps
  double sum_sq = 0.0, sum_w = 0.0;
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t* tri = surf.triangles + 3 * std::size_t(samples.triangle[s]);
    const float b1 = samples.bary[2 * s], b2 = samples.bary[2 * s + 1], b0 = 1.0f - b1 - b2;
    double sq = 0.0, top = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double bake = double(b0) * displayed(surf.baked[4 * std::size_t(tri[0]) + c], opt.quantized) +
                          double(b1) * displayed(surf.baked[4 * std::size_t(tri[1]) + c], opt.quantized) +
                          double(b2) * displayed(surf.baked[4 * std::size_t(tri[2]) + c], opt.quantized);
      // The display clamps the truth too (a no-op unless it is HDR).
      const double e = 255.0 * (double(displayed(truth[3 * s + c], false)) - bake);
      sq += e * e;
      top = std::max(top, std::fabs(e));
    }
    sum_sq += samples.weight[s] * sq / 3.0;
    sum_w += samples.weight[s];
    worst[s] = float(top);
    if (triangle_rms) {
      triangle_sq[samples.triangle[s]] += samples.weight[s] * sq / 3.0;
      triangle_w[samples.triangle[s]] += samples.weight[s];
    }
  }
  if (triangle_rms)
    for (std::size_t t = 0; t < surf.triangle_count; ++t)
      (*triangle_rms)[t] = triangle_w[t] > 0.0 ? float(std::sqrt(triangle_sq[t] / triangle_w[t])) : 0.0f;
  out.samples = n;
  out.area = sum_w;
  out.rms = sum_w > 0.0 ? std::sqrt(sum_sq / sum_w) : 0.0;
  // Area-weighted 99th percentile: the smallest error e such that the samples
  // with error <= e stand for at least 99% of the area.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return worst[a] < worst[b] || (worst[a] == worst[b] && a < b);
  });
  double acc = 0.0;
  for (std::uint32_t i : order) {
    acc += samples.weight[i];
    out.p99 = worst[i];
    if (acc >= 0.99 * sum_w) break;
  }
  out.max = n ? worst[order.back()] : 0.0;
}

Status measure_surface_error(const BakedSurface& surf, const Scene& scene, const SurfaceErrorOptions& opt,
                             SurfaceError& out) {
  const auto t0 = detail::Clock::now();
  out = SurfaceError{};
  if (!(opt.density > 0.0) || !std::isfinite(opt.density)) return Status::error("error density must be a positive number");
  if (!(opt.unit_area >= 0.0) || !std::isfinite(opt.unit_area))
    return Status::error("error unit area must be 0 (the mean triangle area) or a positive number");
  if (surf.triangle_count > 0 && (!surf.positions || !surf.normals || !surf.baked || !surf.triangles))
    return Status::error("surface error: surface without arrays");
  PreparedLighting lighting;
  if (Status s = prepare_lighting(scene, lighting); !s) return s;
  const SurfaceSamples samples =
      surface_samples(surf.positions, surf.triangles, surf.triangle_count, opt.density, opt.unit_area);
  std::vector<float> truth;
  if (Status s = surface_truth(surf, lighting, opt, samples, truth); !s) return s;
  measure_against(surf, opt, samples, truth.data(), out);
  out.seconds = detail::seconds_since(t0);
  return Status::success();
}

}  // namespace litbake
