// bench_rays: litbake's shadow and AO passes against raw Embree on the same
// mesh and the same rays.
//
//   litbake_bench_rays [MESH] [--reps N] [--samples N] [--convergence FILE.csv]
//   litbake_bench_rays MESH --ao-stage [--reps N] [--samples N]
//   litbake_bench_rays MESH --ao-queries [--samples N]
//
// For each pass (soft shadows from a sphere light, ambient occlusion), the
// rays litbake traces are generated once (generate_rays). "raw Embree" is
// rtcOccluded1 in a plain loop over those pre-generated rays on one thread,
// on a scene built the same way (same geometry, default build quality, no
// filter). "litbake" is compute_visibility for that pass alone (ray
// generation, batching, the occlusion filter, accumulation; the BVH build is
// not counted, as it is not for raw Embree) on 1 and 2 TBB threads. Every
// figure is the median of --reps runs; rays/s and the ratio to raw Embree on 1
// thread are printed.
//
// --ao-stage: the AO pass alone with every vertex a receiver (as `litbake
// bake MESH --ao N` traces it), on 1 and 2 threads: compute_visibility's
// wall time split into its preparation (welding, normals, ordering), the
// BVH build and the tracing, against raw Embree tracing the same rays with
// rtcOccluded1M in streams of 256 (incoherent, no filter) on as many
// threads, with the process CPU seconds of each.
//
// --ao-queries: the AO rays of every 8th vertex (--samples each) through
// each of Embree's occlusion queries on one thread (rtcOccluded1 per ray,
// rtcOccluded1M streams incoherent and coherent, rtcOccluded8/16 packets in
// litbake's order and with each receiver's rays sorted by direction), raw
// (no filter), rays/s from the process CPU seconds.
//
// --convergence FILE: run time against error for AO and soft shadows with
// 1, 4, 16, 64, 256 samples, against a 4096-sample reference (every 8th
// vertex as receiver), written as CSV (see docs/rays-convergence.gp).
#include <litbake/generate.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/normals.h>
#include <litbake/rays.h>

#include "rays/ray_generation.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <ctime>
#include <utility>
#include <vector>

using namespace litbake;
using Clock = std::chrono::steady_clock;

namespace {

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Setup {
  Mesh mesh;
  std::vector<float> normals;
  std::vector<std::uint32_t> source;
  Scene scene;
  PreparedLighting lighting;
  RayGeometry geo;
  RayReceivers rec;
  float diag = 0.0f;
};

bool make_setup(const std::string& path, Setup& s) {
  if (path.empty()) {
    s.mesh = make_torus(400, 200);
    Mesh p = make_plane(300, 6.0f);
    const auto base = std::uint32_t(s.mesh.vertex_count());
    for (std::size_t i = 0; i < p.positions.size(); ++i) s.mesh.positions.push_back(p.positions[i] - (i % 3 == 2 ? 0.5f : 0.0f));
    for (std::uint32_t i : p.triangles) s.mesh.triangles.push_back(base + i);
  } else {
    Warnings w;
    if (Status st = load_mesh(path, s.mesh, w); !st) {
      std::fprintf(stderr, "bench_rays: %s: %s\n", path.c_str(), st.message.c_str());
      return false;
    }
  }
  NormalStats ns;
  s.normals = compute_vertex_normals(s.mesh.positions, s.mesh.triangles, NormalWeighting::angle, ns);
  s.source.resize(s.mesh.vertex_count());
  for (std::size_t v = 0; v < s.source.size(); ++v) s.source[v] = std::uint32_t(v);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::size_t v = 0; v < s.mesh.vertex_count(); ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], s.mesh.positions[3 * v + k]);
      hi[k] = std::max(hi[k], s.mesh.positions[3 * v + k]);
    }
  s.diag = glm::length(hi - lo);
  // A sphere light in the upper middle of the bounding box (a room's ceiling
  // light with y up, or above the generated scene with z up).
  const glm::vec3 c = 0.5f * (lo + hi), e = hi - lo;
  Light l = Light::light0();
  const glm::vec3 up = path.empty() ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  l.position = glm::vec4(c + up * (0.35f * glm::dot(e, up)) + glm::vec3(0.05f * e.x, 0, 0), 1.0f);
  l.area.shape = LightShape::sphere;
  l.area.radius = 0.01f * s.diag;
  s.scene.lights = {l};
  s.scene.light_model.two_side = true;  // rooms are seen from inside: trace both sides
  if (Status st = prepare_lighting(s.scene, s.lighting); !st) {
    std::fprintf(stderr, "bench_rays: %s\n", st.message.c_str());
    return false;
  }
  s.geo = RayGeometry{s.mesh.positions.data(), s.mesh.vertex_count(), s.mesh.triangles.data(), s.mesh.triangle_count()};
  s.rec = RayReceivers{s.source.data(), s.normals.data(), s.source.size()};
  return true;
}

// Raw Embree: the same geometry, rtcOccluded1 over the rays, one thread.
struct RawEmbree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<float> v;
  std::vector<std::uint32_t> i;
  explicit RawEmbree(const Setup& s) {
    device = rtcNewDevice("verbose=0");
    scene = rtcNewScene(device);
    v.assign(s.mesh.positions.begin(), s.mesh.positions.end());
    v.push_back(0.0f);  // Embree's padding rule: one float after a float3 buffer
    i.assign(s.mesh.triangles.begin(), s.mesh.triangles.end());
    i.push_back(0);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, v.data(), 0, 12, s.mesh.vertex_count());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, i.data(), 0, 12, s.mesh.triangle_count());
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  }
  // Seconds for `rays` traced by rtcOccluded1M in streams of 256 over
  // `threads` TBB threads (each stream copied from `rays`, which stays as it
  // is); returns the occluded count.
  double run_streams(const std::vector<RTCRay>& rays, int threads, std::size_t& occluded) {
    constexpr std::size_t kStream = 256;
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    std::atomic<std::size_t> occ{0};
    const auto t0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, (rays.size() + kStream - 1) / kStream, 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
      const unsigned csr = _mm_getcsr();
      _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
      _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      std::vector<RTCRay> work(kStream);
      std::size_t n_occ = 0;
      for (std::size_t b = r.begin(); b != r.end(); ++b) {
        const std::size_t i0 = b * kStream, n = std::min(kStream, rays.size() - i0);
        std::copy(rays.begin() + std::ptrdiff_t(i0), rays.begin() + std::ptrdiff_t(i0 + n), work.begin());
        rtcOccluded1M(scene, &ctx, work.data(), unsigned(n), sizeof(RTCRay));
        for (std::size_t k = 0; k < n; ++k) n_occ += work[k].tfar < 0.0f;
      }
      occ += n_occ;
      _mm_setcsr(csr);
    });
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    occluded = occ;
    return s;
  }
  ~RawEmbree() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  // Seconds for one pass over `rays` (already in Embree's layout); returns occluded count.
  double run(std::vector<RTCRay>& rays, const std::vector<RTCRay>& fresh, std::size_t& occluded) {
    rays = fresh;
    const unsigned csr = _mm_getcsr();
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    const auto t0 = Clock::now();
    for (RTCRay& r : rays) rtcOccluded1(scene, &ctx, &r);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    _mm_setcsr(csr);
    occluded = 0;
    for (const RTCRay& r : rays) occluded += r.tfar < 0.0f;
    return s;
  }
};

std::vector<RTCRay> to_embree(const std::vector<Ray>& rays) {
  std::vector<RTCRay> out(rays.size());
  for (std::size_t k = 0; k < rays.size(); ++k) {
    const Ray& r = rays[k];
    RTCRay& e = out[k];
    e.org_x = r.org[0];
    e.org_y = r.org[1];
    e.org_z = r.org[2];
    e.tnear = r.tnear;
    e.dir_x = r.dir[0];
    e.dir_y = r.dir[1];
    e.dir_z = r.dir[2];
    e.time = 0.0f;
    e.tfar = r.tfar;
    e.mask = 0xffffffffu;
    e.id = r.vertex;
    e.flags = 0;
  }
  return out;
}

// litbake's pass alone: seconds of tracing and rays traced (median of reps).
double litbake_pass(const Setup& s, RayOptions o, RayPass pass, int threads, int reps, std::uint64_t& rays) {
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    std::vector<float> vis, ao;
    RayStats st;
    if (Status e = compute_visibility(s.geo, s.rec, s.lighting, o, vis, ao, &st); !e) {
      std::fprintf(stderr, "bench_rays: %s\n", e.message.c_str());
      std::exit(1);
    }
    t.push_back(pass == RayPass::shadows ? st.shadow_s : st.ao_s);
    rays = pass == RayPass::shadows ? st.shadow_rays : st.ao_rays;
  }
  return median(t);
}

// The AO pass of compute_visibility on `threads` threads, timed by parts.
struct StageTimes {
  double total = 0, build = 0, trace = 0, cpu = 0;
  std::uint64_t rays = 0;
};
StageTimes ao_stage_once(const Setup& s, const RayOptions& o, int threads) {
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  std::vector<float> vis, ao;
  RayStats st;
  const double c0 = cpu_seconds();
  const auto t0 = Clock::now();
  if (Status e = compute_visibility(s.geo, s.rec, s.lighting, o, vis, ao, &st); !e) {
    std::fprintf(stderr, "bench_rays: %s\n", e.message.c_str());
    std::exit(1);
  }
  StageTimes t;
  t.total = std::chrono::duration<double>(Clock::now() - t0).count();
  t.cpu = cpu_seconds() - c0;
  t.build = st.build_s;
  t.trace = st.ao_s;
  t.rays = st.ao_rays;
  return t;
}

// --ao-stage: litbake's AO pass by parts against raw Embree streams, on 1
// and 2 threads, interleaved reps, medians.
int ao_stage(const Setup& s, int samples, int reps) {
  RayOptions o;
  o.ao_samples = samples;
  std::vector<RTCRay> rays;
  {
    std::vector<Ray> generated;
    if (Status e = generate_rays(s.geo, s.rec, s.lighting, o, RayPass::ao, generated); !e) {
      std::fprintf(stderr, "bench_rays: %s\n", e.message.c_str());
      return 1;
    }
    rays = to_embree(generated);
  }
  RawEmbree raw(s);
  std::printf("AO, %d samples, %zu receivers, %zu rays\n", samples, s.rec.count, rays.size());
  std::printf("%-8s %9s %9s %9s %9s %9s %11s %10s %9s %9s\n", "threads", "stage s", "prep s", "build s", "trace s",
              "CPU s", "trace M/s", "raw s", "raw M/s", "raw CPU s");
  for (int threads : {1, 2}) {
    std::vector<double> total, prep, build, trace, cpu, raw_s, raw_cpu;
    std::uint64_t traced = 0;
    std::size_t occluded = 0;
    for (int r = 0; r < reps; ++r) {
      const StageTimes t = ao_stage_once(s, o, threads);
      total.push_back(t.total);
      prep.push_back(t.total - t.build - t.trace);
      build.push_back(t.build);
      trace.push_back(t.trace);
      cpu.push_back(t.cpu);
      traced = t.rays;
      const double c0 = cpu_seconds();
      raw_s.push_back(raw.run_streams(rays, threads, occluded));
      raw_cpu.push_back(cpu_seconds() - c0);
    }
    std::printf("%-8d %9.3f %9.3f %9.3f %9.3f %9.3f %11.2f %10.3f %9.2f %9.3f\n", threads, median(total), median(prep),
                median(build), median(trace), median(cpu), double(traced) / median(trace) * 1e-6, median(raw_s),
                double(rays.size()) / median(raw_s) * 1e-6, median(raw_cpu));
    if (traced != rays.size()) std::printf("  warning: litbake traced %llu rays, generate_rays gave %zu\n",
                                           (unsigned long long)traced, rays.size());
  }
  return 0;
}

// `full` with every 8th vertex as a receiver (all triangles still occlude):
// `s` gets the setup, `src` and `nrm` the receivers' arrays it points to.
void every_8th_vertex(const Setup& full, Setup& s, std::vector<std::uint32_t>& src, std::vector<float>& nrm) {
  s = full;
  for (std::size_t v = 0; v < full.source.size(); v += 8) {
    src.push_back(std::uint32_t(v));
    nrm.insert(nrm.end(), &full.normals[3 * v], &full.normals[3 * v] + 3);
  }
  s.geo = RayGeometry{full.mesh.positions.data(), full.mesh.vertex_count(), full.mesh.triangles.data(),
                      full.mesh.triangle_count()};
  s.rec = RayReceivers{src.data(), nrm.data(), src.size()};
}

// --ao-queries: one thread, the AO rays of every 8th vertex through each
// of Embree's occlusion queries. Each receiver's rays sorted into packets of
// nearby directions: by (ring of 1 - cos^2 in quarters, azimuth in eighths
// around the vertex normal, eighth of the ring), so a packet of 8 or 16
// holds neighbours of one elementary interval of the Hammersley set.
std::vector<RTCRay> sorted_by_direction(const Setup& s, const std::vector<RTCRay>& rays) {
  std::vector<std::uint32_t> rank(s.mesh.vertex_count(), ~0u);
  std::uint32_t next = 0;
  std::vector<std::pair<std::uint64_t, std::size_t>> key(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const RTCRay& r = rays[i];
    if (rank[r.id] == ~0u) rank[r.id] = next++;
    const glm::vec3 n = glm::normalize(glm::vec3(s.normals[3 * r.id], s.normals[3 * r.id + 1], s.normals[3 * r.id + 2]));
    const glm::vec3 a = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 b1 = glm::normalize(glm::cross(a, n)), b2 = glm::cross(n, b1), d(r.dir_x, r.dir_y, r.dir_z);
    const float z = glm::dot(d, n), u = std::clamp(1.0f - z * z, 0.0f, 0x1.fffffep-1f);
    const float az = std::atan2(glm::dot(d, b2), glm::dot(d, b1)) / 6.2831853f + 0.5f;
    const auto bin = std::uint64_t(int(u * 4.0f)) << 6 | std::uint64_t(std::min(7, int(az * 8.0f))) << 3 |
                     std::uint64_t(int(std::fmod(u * 4.0f, 1.0f) * 8.0f));
    key[i] = {std::uint64_t(rank[r.id]) << 8 | bin, i};
  }
  std::sort(key.begin(), key.end());
  std::vector<RTCRay> out(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) out[i] = rays[key[i].second];
  return out;
}

// Seconds (process CPU) to trace `rays` in packets of K (RTCRayK, occluded
// one of rtcOccluded4/8/16); `occluded` gets the count.
template <int K, class Packet, class Occluded>
double trace_packets(RTCScene scene, const std::vector<RTCRay>& rays, Occluded occluded, std::size_t& n_occ) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) Packet p;
  alignas(64) int valid[K];
  n_occ = 0;
  const double c0 = cpu_seconds();
  for (std::size_t b = 0; b < rays.size(); b += K) {
    const std::size_t n = std::min<std::size_t>(K, rays.size() - b);
    for (std::size_t j = 0; j < std::size_t(K); ++j) {
      const RTCRay& r = rays[b + std::min(j, n - 1)];
      valid[j] = j < n ? -1 : 0;
      p.org_x[j] = r.org_x, p.org_y[j] = r.org_y, p.org_z[j] = r.org_z, p.tnear[j] = r.tnear;
      p.dir_x[j] = r.dir_x, p.dir_y[j] = r.dir_y, p.dir_z[j] = r.dir_z, p.time[j] = 0.0f, p.tfar[j] = r.tfar;
      p.mask[j] = r.mask, p.id[j] = r.id, p.flags[j] = 0;
    }
    occluded(valid, scene, &ctx, &p);
    for (std::size_t j = 0; j < n; ++j) n_occ += p.tfar[j] < 0.0f;
  }
  return cpu_seconds() - c0;
}

// Seconds (process CPU) to trace `rays` by rtcOccluded1M in streams of
// `stream` (0: rtcOccluded1 per ray) with context flags `flags`.
double trace_streams(RTCScene scene, const std::vector<RTCRay>& rays, unsigned stream, RTCIntersectContextFlags flags,
                     std::size_t& n_occ) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = flags;
  std::vector<RTCRay> work(std::max(1u, stream));
  n_occ = 0;
  const double c0 = cpu_seconds();
  for (std::size_t b = 0; b < rays.size(); b += work.size()) {
    const std::size_t n = std::min(work.size(), rays.size() - b);
    std::copy(rays.begin() + std::ptrdiff_t(b), rays.begin() + std::ptrdiff_t(b + n), work.begin());
    if (stream == 0) rtcOccluded1(scene, &ctx, work.data());
    else rtcOccluded1M(scene, &ctx, work.data(), unsigned(n), sizeof(RTCRay));
    for (std::size_t k = 0; k < n; ++k) n_occ += work[k].tfar < 0.0f;
  }
  return cpu_seconds() - c0;
}

int ao_queries(const Setup& full, int samples) {
  Setup s;
  std::vector<std::uint32_t> src;
  std::vector<float> nrm;
  every_8th_vertex(full, s, src, nrm);
  RayOptions o;
  o.ao_samples = samples;
  std::vector<Ray> generated;
  if (Status e = generate_rays(s.geo, s.rec, s.lighting, o, RayPass::ao, generated); !e) {
    std::fprintf(stderr, "bench_rays: %s\n", e.message.c_str());
    return 1;
  }
  const std::vector<RTCRay> rays = to_embree(generated), sorted = sorted_by_direction(s, rays);
  RawEmbree raw(s);
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);  // as while litbake traces
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  std::printf("AO, %d samples, %zu receivers (every 8th vertex), %zu rays, one thread, process CPU seconds\n",
              samples, src.size(), rays.size());
  std::size_t occ = 0;
  // One query: its time and its occluded count (every query must agree).
  auto row = [&](const std::string& name, auto&& trace) {
    const double secs = trace();
    std::printf("  %-52s %7.3f s %7.2f M rays/s  (occluded %zu)\n", name.c_str(), secs,
                double(rays.size()) / secs * 1e-6, occ);
  };
  const auto inc = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT, coh = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  row("rtcOccluded1 per ray", [&] { return trace_streams(raw.scene, rays, 0, inc, occ); });
  for (unsigned n : {256u, 2048u})
    row("rtcOccluded1M incoherent, streams of " + std::to_string(n),
        [&] { return trace_streams(raw.scene, rays, n, inc, occ); });
  row("rtcOccluded1M coherent, streams of 256", [&] { return trace_streams(raw.scene, rays, 256, coh, occ); });
  row("rtcOccluded1M coherent, 256, sorted by direction",
      [&] { return trace_streams(raw.scene, sorted, 256, coh, occ); });
  const auto o8 = [](const int* v, RTCScene sc, RTCIntersectContext* c, RTCRay8* p) { rtcOccluded8(v, sc, c, p); };
  const auto o16 = [](const int* v, RTCScene sc, RTCIntersectContext* c, RTCRay16* p) { rtcOccluded16(v, sc, c, p); };
  row("rtcOccluded8 packets, litbake's order", [&] { return trace_packets<8, RTCRay8>(raw.scene, rays, o8, occ); });
  row("rtcOccluded8 packets, sorted by direction",
      [&] { return trace_packets<8, RTCRay8>(raw.scene, sorted, o8, occ); });
  row("rtcOccluded16 packets, sorted by direction",
      [&] { return trace_packets<16, RTCRay16>(raw.scene, sorted, o16, occ); });
  return 0;
}

int convergence(const Setup& full, const std::string& csv) {
  Setup s;
  std::vector<std::uint32_t> src;
  std::vector<float> nrm;
  every_8th_vertex(full, s, src, nrm);
  std::FILE* f = std::fopen(csv.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "bench_rays: cannot write %s\n", csv.c_str());
    return 1;
  }
  std::fprintf(f, "pass,samples,seconds,rays,max_abs_error,mean_abs_error,mean_abs_error_partial\n");
  std::printf("convergence on %zu receivers (every 8th vertex), reference 4096 samples (seed 1)\n", src.size());
  for (RayPass pass : {RayPass::ao, RayPass::shadows}) {
    auto run = [&](int n, std::uint32_t seed, double& secs, std::uint64_t& rays) {
      RayOptions o;
      o.seed = seed;
      if (pass == RayPass::ao) o.ao_samples = n;
      else {
        o.shadows = true;
        o.shadow_samples = n;
      }
      std::vector<float> vis, ao;
      RayStats st;
      if (Status e = compute_visibility(s.geo, s.rec, s.lighting, o, vis, ao, &st); !e) {
        std::fprintf(stderr, "bench_rays: %s\n", e.message.c_str());
        std::exit(1);
      }
      secs = pass == RayPass::ao ? st.ao_s : st.shadow_s;
      rays = pass == RayPass::ao ? st.ao_rays : st.shadow_rays;
      return pass == RayPass::ao ? ao : vis;
    };
    double secs;
    std::uint64_t rays;
    const std::vector<float> ref = run(4096, 1, secs, rays);
    const char* name = pass == RayPass::ao ? "ao" : "soft_shadows";
    std::printf("  %-12s reference: %.2f s, %llu rays\n", name, secs, (unsigned long long)rays);
    for (int n : {1, 4, 16, 64, 256}) {
      std::vector<double> times;
      std::vector<float> v;
      for (int r = 0; r < 3; ++r) v = run(n, 0, secs, rays), times.push_back(secs);
      // Mean over all receivers, and over those the reference sees partly
      // (0 < ref < 1: the penumbra, or partly occluded AO).
      double mx = 0.0, mean = 0.0, mean_partial = 0.0;
      std::size_t partial = 0;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const double e = std::fabs(double(v[i]) - double(ref[i]));
        mx = std::max(mx, e);
        mean += e;
        if (ref[i] > 0.0f && ref[i] < 1.0f) mean_partial += e, ++partial;
      }
      mean /= double(std::max<std::size_t>(1, v.size()));
      mean_partial /= double(std::max<std::size_t>(1, partial));
      std::fprintf(f, "%s,%d,%.6f,%llu,%.6f,%.6f,%.6f\n", name, n, median(times), (unsigned long long)rays, mx, mean,
                   mean_partial);
      std::printf("  %-12s %4d samples: %8.4f s  max err %.4f  mean err %.5f  (partly visible: %zu, mean err %.5f)\n",
                  name, n, median(times), mx, mean, partial, mean_partial);
    }
  }
  std::fclose(f);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path, csv;
  int reps = 5, samples = 16;
  bool stage = false, queries = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--samples" && i + 1 < argc) samples = std::max(1, std::atoi(argv[++i]));
    else if (a == "--convergence" && i + 1 < argc) csv = argv[++i];
    else if (a == "--ao-stage") stage = true;
    else if (a == "--ao-queries") queries = true;
    else if (a == "--help" || a == "-h") {
      std::printf("usage: litbake_bench_rays [MESH] [--reps N] [--samples N] [--convergence FILE.csv | --ao-stage | --ao-queries]\n");
      return 0;
    } else path = a;
  }
  Setup s;
  if (!make_setup(path, s)) return 1;
  std::printf("mesh: %s (%zu vertices, %zu triangles); sphere light r = 1%% of the diagonal, %d samples; "
              "AO %d samples, distance 10%% of the diagonal; median of %d runs\n",
              path.empty() ? "generated torus over a plane" : path.c_str(), s.mesh.vertex_count(),
              s.mesh.triangle_count(), samples, samples, reps);
  if (!csv.empty()) return convergence(s, csv);
  if (stage) return ao_stage(s, samples, reps);
  if (queries) return ao_queries(s, samples);

  RawEmbree raw(s);
  std::printf("%-14s %12s %14s %14s %10s %10s %16s\n", "pass", "rays", "raw Embree", "litbake 1T", "ratio 1T",
              "ratio 2T", "litbake 1T unsorted");
  for (RayPass pass : {RayPass::shadows, RayPass::ao}) {
    RayOptions o;
    if (pass == RayPass::shadows) {
      o.shadows = true;
      o.shadow_samples = samples;
    } else {
      o.ao_samples = samples;
    }
    std::vector<Ray> rays;
    if (Status e = generate_rays(s.geo, s.rec, s.lighting, o, pass, rays); !e) {
      std::fprintf(stderr, "bench_rays: %s\n", e.message.c_str());
      return 1;
    }
    const std::vector<RTCRay> fresh = to_embree(rays);
    std::vector<RTCRay> work;
    std::size_t occluded = 0;
    RayOptions ou = o;
    ou.coherent_order = false;
    // Interleaved, so that the load of a shared machine hits every variant alike.
    std::vector<double> tr, t1, t2, tu, cr, c1, c2;
    std::uint64_t n1 = 0, n2 = 0, nu = 0;
    for (int r = 0; r < reps; ++r) {
      double c0 = cpu_seconds();
      tr.push_back(raw.run(work, fresh, occluded));
      cr.push_back(cpu_seconds() - c0);
      c0 = cpu_seconds();
      t1.push_back(litbake_pass(s, o, pass, 1, 1, n1));
      c1.push_back(cpu_seconds() - c0);
      c0 = cpu_seconds();
      t2.push_back(litbake_pass(s, o, pass, 2, 1, n2));
      c2.push_back(cpu_seconds() - c0);
      tu.push_back(litbake_pass(s, ou, pass, 1, 1, nu));
    }
    const double raw_rate = double(rays.size()) / median(tr);
    const double r1 = double(n1) / median(t1), r2 = double(n2) / median(t2), ru = double(nu) / median(tu);
    std::printf("%-14s %12zu %10.2f M/s %10.2f M/s %9.3fx %9.3fx %12.2f M/s   (occluded %.1f%%; 2T %.2f M/s)\n",
                pass == RayPass::shadows ? "soft shadows" : "AO", rays.size(), raw_rate * 1e-6, r1 * 1e-6,
                r1 / raw_rate, r2 / raw_rate, ru * 1e-6, 100.0 * double(occluded) / double(rays.size()), r2 * 1e-6);
    std::printf("%-14s process CPU seconds per run (medians): raw %.3f, litbake 1T %.3f, 2T %.3f "
                "(litbake's include its BVH build)\n", "", median(cr), median(c1), median(c2));
    if (n1 != rays.size()) std::printf("  warning: litbake traced %llu rays, generate_rays gave %zu\n",
                                       (unsigned long long)n1, rays.size());
  }
  return 0;
}
