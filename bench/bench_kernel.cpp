// bench_kernel: litbake's lighting kernel against Mesa's llvmpipe (real
// OpenGL fixed-function lighting on the CPU, through OSMesa), on the same
// vertices and lights, in one run; and (--variants) every kernel variant's
// run time against its error from the double reference.
//
//   litbake_bench_kernel [--sizes 1000000,10000000] [--runs 7] [--json FILE]
//                        [--target AVX2] [--no-mesa] [--workloads a,b,c,...]
//   litbake_bench_kernel --variants [--csv FILE] [--png FILE] [--sizes 1000000]
//   litbake_bench_kernel --cli [--sizes 2000000] [--runs 7] [--workloads a,b] [--keep]
//
// Peer: llvmpipe draws the vertex arrays from a buffer object as GL_POINTS
// under a projection that clips every point, so only vertex work (fetch,
// the fixed-function lighting program JIT-compiled by LLVM, clip test) is
// timed; glFinish after each draw. The first draw of each state (the JIT
// compile) is not timed. llvmpipe's vertex stage runs on one thread, so the
// ratio compares it with one litbake thread; the two-thread figure is listed
// on its own.
//
// --cli: the shade stage of `litbake bake --stats` (the CLI, as a user runs
// it: a fresh process, its output arrays new) against the kernel alone on the
// same vertices and scene, warm (its output written before), both on all
// cores: a generated torus of about --sizes vertices, written as binary PLY
// with normals, baked once per workload.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <litbake/export.h>
#include <litbake/generate.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include "shade/simd_targets.h"
#include <litbake/scene.h>

#include "reference/reference_lighting.h"

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

using namespace litbake;

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Median wall and process-CPU seconds of `runs` calls. On a shared machine the
// CPU time of a one-thread run is what the work costs; the wall time also
// counts the time other processes held the core.
struct Timing {
  double wall = 0, cpu = 0;
};
Timing last_timing;

template <class F>
double time_median(int runs, F&& f) {
  std::vector<double> t, c;
  for (int r = 0; r < runs; ++r) {
    const double c0 = process_cpu_seconds();
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    c.push_back(process_cpu_seconds() - c0);
  }
  last_timing = {median(t), median(c)};
  return last_timing.wall;
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

// --- workloads ------------------------------------------------------------

struct Workload {
  std::string key, name;
  Scene scene;
  bool colors = false;  // per-vertex colour array (colour material)
  Side side = Side::facing;
};

Material shiny() {
  Material m;
  m.ambient = {0.2f, 0.2f, 0.2f, 1};
  m.diffuse = {0.8f, 0.6f, 0.4f, 1};
  m.specular = {0.5f, 0.5f, 0.5f, 1};
  m.shininess = 32;
  return m;
}

Scene base_scene() {
  Scene s;
  s.modelview = look_at({1.5f, 2.0f, 5.0f}, {0, 0, 0}, {0, 1, 0});
  Light l = Light::light0();
  l.position = {0.4f, 0.8f, 0.6f, 0.0f};
  l.specular = {0, 0, 0, 1};
  s.lights = {l};
  Material m = shiny();
  m.specular = {0, 0, 0, 1};
  s.material = m;
  return s;
}

std::vector<Workload> make_workloads() {
  std::vector<Workload> w;
  {
    Scene s = base_scene();
    s.material = shiny();
    s.lights[0].specular = {1, 1, 1, 1};
    w.push_back({"a", "(a) 1 directional, diffuse+specular, infinite viewer", s});
  }
  {
    Scene s = w.back().scene;
    s.material.shininess = 128;
    w.push_back({"a-128", "(a) with shininess 128", s});
    s.material.shininess = 100;
    w.push_back({"a-100", "(a) with shininess 100", s});
  }
  {
    Scene s = base_scene();
    s.material = shiny();
    s.light_model.local_viewer = true;
    s.lights.clear();
    for (int i = 0; i < 8; ++i) {
      Light l;
      const float a = float(i) * 0.785398f;
      l.position = {3.0f * std::cos(a), 2.0f + 0.25f * float(i % 3), 3.0f * std::sin(a), 1.0f};
      l.spot_direction = -glm::vec3(l.position);
      l.spot_cutoff = 50.0f;
      l.spot_exponent = 8.0f;
      l.constant_attenuation = 1.0f;
      l.linear_attenuation = 0.1f;
      l.quadratic_attenuation = 0.02f;
      l.ambient = {0.02f, 0.02f, 0.02f, 1};
      l.diffuse = {0.4f, 0.35f, 0.3f, 1};
      l.specular = {0.5f, 0.5f, 0.5f, 1};
      s.lights.push_back(l);
    }
    w.push_back({"b", "(b) 8 positional spotlights, attenuation, local viewer, specular", s});
  }
  // (b) with one feature off at a time: what each costs of (b)'s time.
  {
    const Scene b = w.back().scene;
    Scene s = b;
    s.material.shininess = 128;
    for (Light& l : s.lights) l.spot_exponent = 100;
    w.push_back({"b-high", "(b) with shininess 128, spot exponent 100", s});
    s = b;
    for (Light& l : s.lights) l.specular = {0, 0, 0, 1};
    w.push_back({"b-spec", "(b) - specular", s});
    s = b;
    s.material.shininess = 0;
    w.push_back({"b-pow", "(b) - shininess (0: no power)", s});
    s = b;
    for (Light& l : s.lights) l.spot_cutoff = 180;
    w.push_back({"b-spot", "(b) - spotlight", s});
    s = b;
    for (Light& l : s.lights) l.linear_attenuation = l.quadratic_attenuation = 0;
    w.push_back({"b-att", "(b) - attenuation", s});
    s = b;
    for (Light& l : s.lights) {
      l.specular = {0, 0, 0, 1};
      l.spot_cutoff = 180;
      l.linear_attenuation = l.quadratic_attenuation = 0;
    }
    w.push_back({"b-all", "(b) - specular, spotlight, attenuation", s});
  }
  {
    Scene s = base_scene();
    s.lights.clear();
    s.material.emission = {0.1f, 0.05f, 0.0f, 1};
    w.push_back({"c", "(c) emission + ambient only", s});
  }
  // (d) one feature at a time on top of d0 (1 directional light, diffuse only).
  w.push_back({"d0", "(d) base: 1 directional, diffuse only", base_scene()});
  {
    Scene s = base_scene();
    s.material.specular = {0.5f, 0.5f, 0.5f, 1};
    s.lights[0].specular = {1, 1, 1, 1};
    w.push_back({"d-spec", "(d) + specular", s});
  }
  {
    Scene s = base_scene();
    s.lights[0].position = {2, 3, 4, 1};
    w.push_back({"d-pos", "(d) + positional light", s});
  }
  {
    Scene s = base_scene();
    s.lights[0].position = {2, 3, 4, 1};
    s.lights[0].linear_attenuation = 0.1f;
    s.lights[0].quadratic_attenuation = 0.02f;
    w.push_back({"d-atten", "(d) + positional, attenuation", s});
  }
  {
    Scene s = base_scene();
    s.lights[0].position = {2, 3, 4, 1};
    s.lights[0].spot_direction = {-2, -3, -4};
    s.lights[0].spot_cutoff = 40;
    s.lights[0].spot_exponent = 4;
    w.push_back({"d-spot", "(d) + positional spotlight", s});
  }
  {
    Scene s = base_scene();
    s.light_model.local_viewer = true;
    w.push_back({"d-local", "(d) + local viewer", s});
  }
  {
    Scene s = base_scene();
    s.light_model.two_side = true;
    Material b = s.material;
    b.diffuse = {0.2f, 0.4f, 0.9f, 1};
    s.back_material = b;
    w.push_back({"d-2side", "(d) + two-sided, back material", s});
  }
  {
    Scene s = base_scene();
    s.color_material = ColorMaterial::ambient_and_diffuse;
    Workload x{"d-cm", "(d) + colour material (per-vertex colours)", s};
    x.colors = true;
    w.push_back(x);
  }
  {
    Scene s = base_scene();
    s.normalize = true;
    w.push_back({"d-norm", "(d) + GL_NORMALIZE", s});
  }
  {
    Scene s = base_scene();
    for (int i = 1; i < 8; ++i) {
      Light l = s.lights[0];
      l.position = {std::cos(float(i)), 0.5f, std::sin(float(i)), 0.0f};
      l.diffuse = {0.12f, 0.12f, 0.12f, 1};
      s.lights.push_back(l);
    }
    w.push_back({"d-8dir", "(d) + 8 directional lights", s});
  }
  return w;
}

struct Arrays {
  std::size_t n = 0;
  std::vector<float> P, N, C;
};

Arrays make_arrays(std::size_t n) {
  Arrays a;
  a.n = n;
  a.P.resize(3 * n);
  a.N.resize(3 * n);
  a.C.resize(4 * n);
  // Points on and in a unit sphere, outward unit normals (every side lit).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
    std::mt19937 g(unsigned(r.begin() * 2654435761u + 17));
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      glm::vec3 v;
      do v = {u(g), u(g), u(g)};
      while (glm::dot(v, v) < 0.01f || glm::dot(v, v) > 1.0f);
      const glm::vec3 nn = glm::normalize(v);
      for (int c = 0; c < 3; ++c) {
        a.P[3 * i + c] = v[c];
        a.N[3 * i + c] = nn[c];
      }
      for (int c = 0; c < 4; ++c) a.C[4 * i + c] = 0.5f + 0.5f * u(g);
    }
  });
  return a;
}

// --- Mesa llvmpipe ----------------------------------------------------------

struct Mesa {
  OSMesaContext ctx = nullptr;
  unsigned char pixel[4 * 4 * 4] = {};
  GLuint vbo = 0;
  std::size_t uploaded = 0;
  bool has_colors = false;
  std::string renderer;

  bool init() {
    ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!ctx) return false;
    if (!OSMesaMakeCurrent(ctx, pixel, GL_UNSIGNED_BYTE, 4, 4)) return false;
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    renderer = r ? r : "";
    glGenBuffers(1, &vbo);
    return true;
  }
  ~Mesa() {
    if (vbo) glDeleteBuffers(1, &vbo);
    if (ctx) OSMesaDestroyContext(ctx);
  }

  // Positions, normals, colours as three blocks of one buffer object.
  void upload(const Arrays& a) {
    if (uploaded == a.n) return;
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    const std::size_t bp = a.P.size() * 4, bn = a.N.size() * 4, bc = a.C.size() * 4;
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bp + bn + bc), nullptr, GL_STATIC_DRAW);
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(bp), a.P.data());
    glBufferSubData(GL_ARRAY_BUFFER, GLintptr(bp), GLsizeiptr(bn), a.N.data());
    glBufferSubData(GL_ARRAY_BUFFER, GLintptr(bp + bn), GLsizeiptr(bc), a.C.data());
    glVertexPointer(3, GL_FLOAT, 0, nullptr);
    glNormalPointer(GL_FLOAT, 0, reinterpret_cast<const void*>(bp));
    glColorPointer(4, GL_FLOAT, 0, reinterpret_cast<const void*>(bp + bn));
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    uploaded = a.n;
  }

  void set_state(const Workload& w) {
    const Scene& s = w.scene;
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    // Every point lands far outside the clip volume: only vertex work remains.
    glOrtho(1000.0, 1001.0, 1000.0, 1001.0, -1.0, 1.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(glm::value_ptr(s.modelview));
    glEnable(GL_LIGHTING);
    GLint max_lights = 8;
    glGetIntegerv(GL_MAX_LIGHTS, &max_lights);
    for (int i = 0; i < max_lights; ++i) glDisable(GLenum(GL_LIGHT0 + i));
    for (std::size_t i = 0; i < s.lights.size() && int(i) < max_lights; ++i) {
      const Light& l = s.lights[i];
      const GLenum L = GLenum(GL_LIGHT0 + i);
      glEnable(L);
      glLightfv(L, GL_POSITION, glm::value_ptr(l.position));
      glLightfv(L, GL_AMBIENT, glm::value_ptr(l.ambient));
      glLightfv(L, GL_DIFFUSE, glm::value_ptr(l.diffuse));
      glLightfv(L, GL_SPECULAR, glm::value_ptr(l.specular));
      glLightfv(L, GL_SPOT_DIRECTION, glm::value_ptr(l.spot_direction));
      glLightf(L, GL_SPOT_EXPONENT, l.spot_exponent);
      glLightf(L, GL_SPOT_CUTOFF, l.spot_cutoff);
      glLightf(L, GL_CONSTANT_ATTENUATION, l.constant_attenuation);
      glLightf(L, GL_LINEAR_ATTENUATION, l.linear_attenuation);
      glLightf(L, GL_QUADRATIC_ATTENUATION, l.quadratic_attenuation);
    }
    auto mat = [](GLenum face, const Material& m) {
      glMaterialfv(face, GL_EMISSION, glm::value_ptr(m.emission));
      glMaterialfv(face, GL_AMBIENT, glm::value_ptr(m.ambient));
      glMaterialfv(face, GL_DIFFUSE, glm::value_ptr(m.diffuse));
      glMaterialfv(face, GL_SPECULAR, glm::value_ptr(m.specular));
      glMaterialf(face, GL_SHININESS, m.shininess);
    };
    mat(GL_FRONT, s.material);
    mat(GL_BACK, s.back());
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, glm::value_ptr(s.light_model.ambient));
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, s.light_model.local_viewer ? 1 : 0);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, s.light_model.two_side ? 1 : 0);
    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, s.light_model.color_control == ColorControl::separate_specular_color
                                                    ? GL_SEPARATE_SPECULAR_COLOR
                                                    : GL_SINGLE_COLOR);
    if (s.normalize) glEnable(GL_NORMALIZE);
    else glDisable(GL_NORMALIZE);
    if (w.colors) {
      glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
      glEnable(GL_COLOR_MATERIAL);
      glEnableClientState(GL_COLOR_ARRAY);
    } else {
      glDisable(GL_COLOR_MATERIAL);
      glDisableClientState(GL_COLOR_ARRAY);
    }
  }

  void draw(std::size_t n) {
    glDrawArrays(GL_POINTS, 0, GLsizei(n));
    glFinish();
  }
};

// --- litbake ----------------------------------------------------------------

struct Shader {
  PreparedLighting L;
  const Workload& w;
  const Arrays& a;
  std::vector<float>& out;
  KernelVariant variant = KernelVariant::exact_float;
  void run() const {
    ShadeOptions o;
    o.side = w.side;
    o.variant = variant;
    shade_vertices(L, w.scene.material, w.scene.back(),
                   VertexArrays{a.P.data(), a.N.data(), w.colors ? a.C.data() : nullptr, a.n}, o, out.data());
  }
};

Timing time_litbake(const Workload& w, const Arrays& a, std::vector<float>& out, int threads, int runs,
                    KernelVariant v = KernelVariant::exact_float) {
  Shader s{{}, w, a, out, v};
  if (!prepare_lighting(w.scene, s.L).ok) return {};
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  s.run();  // warm-up (pages, TBB workers)
  time_median(runs, [&] { s.run(); });
  return last_timing;
}

// --- the comparison table ------------------------------------------------------

struct Args {
  std::vector<std::size_t> sizes{1000000, 10000000};
  int runs = 7;
  std::string json, csv = "kernel-variants.csv", png, target, workloads;
  bool mesa = true, variants = false, cli = false, keep = false, sizes_given = false;
};

int run_speed(const Args& args) {
  std::vector<Workload> all = make_workloads();
  std::vector<Workload> ws;
  for (const Workload& w : all) {
    if (args.workloads.empty()) ws.push_back(w);
    else {
      std::stringstream ss(args.workloads);
      std::string k;
      while (std::getline(ss, k, ','))
        if (k == w.key) ws.push_back(w);
    }
  }
  Mesa mesa;
  if (args.mesa) {
    if (!mesa.init()) {
      std::fprintf(stderr, "bench_kernel: OSMesa context creation failed\n");
      return 1;
    }
    if (mesa.renderer.find("llvmpipe") == std::string::npos) {
      std::fprintf(stderr, "bench_kernel: GL_RENDERER is \"%s\", not llvmpipe\n", mesa.renderer.c_str());
      return 1;
    }
  }
  const char* dul = std::getenv("DRAW_USE_LLVM");
  nlohmann::json J;
  J["cpu"] = cpu_model();
  J["simd_target"] = lighting_simd_target();
  J["simd_targets_available"] = lighting_simd_targets();
  J["gl_renderer"] = mesa.renderer;
  J["draw_use_llvm"] = dul ? dul : "(unset: LLVM)";
  J["runs"] = args.runs;
  J["load_average_at_start"] = load_average();
  std::printf("CPU: %s\nSIMD target: %s (available:", cpu_model().c_str(), lighting_simd_target());
  for (const std::string& t : lighting_simd_targets()) std::printf(" %s", t.c_str());
  std::printf(")\nPeer: %s, DRAW_USE_LLVM=%s\nMedian of %d runs; vertex-lights/s = vertices/s x enabled lights; load average %s\n\n",
              args.mesa ? mesa.renderer.c_str() : "(none)", dul ? dul : "(unset)", args.runs, load_average().c_str());

  for (std::size_t n : args.sizes) {
    const Arrays a = make_arrays(n);
    std::vector<float> out(4 * n);
    std::fill(out.begin(), out.end(), 0.0f);
    // Plain copy of the same bytes the kernel writes (16 per vertex).
    std::vector<float> src(4 * n, 0.5f);
    std::memcpy(out.data(), src.data(), out.size() * 4);
    time_median(args.runs, [&] { std::memcpy(out.data(), src.data(), out.size() * 4); });
    const Timing copy = last_timing;
    const double t_copy = copy.cpu;
    std::printf("%zu vertices: plain copy of the %zu output bytes: %.2f ms CPU, %.2f ms wall (%.0f M vertices/s)\n", n,
                out.size() * 4, copy.cpu * 1e3, copy.wall * 1e3, double(n) / t_copy * 1e-6);
    std::printf("1 thread and Mesa: vertices/s from CPU time; 2 threads: from wall time (lb2/lb1: wall over wall).\n");
    std::printf("%-66s %9s %9s %9s %10s %10s %8s %8s\n", "workload", "lb1 Mv/s", "lb2 Mv/s", "mesa Mv/s", "lb1 Mvl/s",
                "mesa Mvl/s", "lb1/mesa", "lb2/lb1");
    nlohmann::json JS;
    JS["vertices"] = n;
    JS["plain_copy_s"] = t_copy;
    if (args.mesa) mesa.upload(a);
    for (const Workload& w : ws) {
      const Timing T1 = time_litbake(w, a, out, 1, args.runs);
      const Timing T2 = time_litbake(w, a, out, 2, args.runs);
      Timing TM;
      if (args.mesa) {
        mesa.set_state(w);
        mesa.draw(std::min<std::size_t>(n, 4096));  // JIT compile of this state
        mesa.draw(n);
        time_median(args.runs, [&] { mesa.draw(n); });
        TM = last_timing;
      }
      const double t1 = T1.cpu, t2 = T2.wall, tm = TM.cpu;
      const double nl = double(std::max<std::size_t>(w.scene.lights.size(), 1));
      const double v1 = double(n) / t1, v2 = double(n) / t2, vm = tm > 0 ? double(n) / tm : 0;
      std::printf("%-66s %9.1f %9.1f %9.1f %10.1f %10.1f %8.2f %8.2f", w.name.c_str(), v1 * 1e-6, v2 * 1e-6, vm * 1e-6,
                  v1 * nl * 1e-6, vm * nl * 1e-6, vm > 0 ? v1 / vm : 0.0, T1.wall / T2.wall);
      if (w.key == "c") std::printf("  (%.2fx the plain copy)", t1 / t_copy);
      std::printf("\n");
      nlohmann::json jw;
      jw["key"] = w.key;
      jw["name"] = w.name;
      jw["lights"] = w.scene.lights.size();
      jw["litbake_1t_cpu_s"] = T1.cpu;
      jw["litbake_1t_wall_s"] = T1.wall;
      jw["litbake_2t_wall_s"] = T2.wall;
      jw["litbake_2t_cpu_s"] = T2.cpu;
      jw["llvmpipe_cpu_s"] = TM.cpu;
      jw["llvmpipe_wall_s"] = TM.wall;
      jw["ratio_litbake_1t_over_llvmpipe_wall"] = TM.wall > 0 ? TM.wall / T1.wall : 0.0;
      jw["litbake_1t_vertices_per_s"] = v1;
      jw["litbake_2t_vertices_per_s"] = v2;
      jw["llvmpipe_vertices_per_s"] = vm;
      jw["litbake_1t_vertex_lights_per_s"] = v1 * double(w.scene.lights.size());
      jw["llvmpipe_vertex_lights_per_s"] = vm * double(w.scene.lights.size());
      jw["ratio_litbake_1t_over_llvmpipe"] = vm > 0 ? v1 / vm : 0.0;
      jw["ratio_litbake_2t_over_1t"] = T1.wall / T2.wall;
      if (w.key == "c") jw["ratio_over_plain_copy"] = t1 / t_copy;
      JS["workloads"].push_back(jw);
    }
    J["sizes"].push_back(JS);
    std::printf("\n");
  }
  if (!args.json.empty()) {
    std::ofstream f(args.json);
    f << J.dump(2) << "\n";
    std::printf("wrote %s\n", args.json.c_str());
  }
  return 0;
}

// --- run time against error --------------------------------------------------------

int run_variants(const Args& args) {
  const std::vector<Workload> ws = make_workloads();
  const std::size_t n = args.sizes.front();
  const std::size_t sample = std::min<std::size_t>(n, 200000);  // vertices compared with the reference
  const Arrays a = make_arrays(n);
  std::vector<float> out(4 * n);
  std::ofstream csv(args.csv);
  csv << "variant,workload,vertices,seconds_1t,vertices_per_s_1t,max_abs_r,max_abs_g,max_abs_b,max_abs_a,mean_abs_r,"
         "mean_abs_g,mean_abs_b,mean_abs_a,share_8bit_differ,max_8bit_diff\n";
  std::printf("CPU: %s, SIMD target %s; %zu vertices timed (1 thread, CPU time, median of %d), first %zu compared with the double reference\n",
              cpu_model().c_str(), lighting_simd_target(), n, args.runs, sample);
  std::printf("%-8s %-8s %10s %10s %10s %10s %10s %10s %12s %6s\n", "variant", "workload", "ms", "Mv/s", "max|e| r",
              "max|e| g", "max|e| b", "mean|e|", "8bit differ", "max8");
  // The reference, once per workload.
  for (const Workload& w : ws) {
    std::vector<glm::dvec4> ref(sample);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sample, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const glm::dvec3 p(a.P[3 * i], a.P[3 * i + 1], a.P[3 * i + 2]), nn(a.N[3 * i], a.N[3 * i + 1], a.N[3 * i + 2]);
        const glm::dvec4 col(a.C[4 * i], a.C[4 * i + 1], a.C[4 * i + 2], a.C[4 * i + 3]);
        const bool back = ref::shows_back(w.scene, p, nn);
        ref[i] = ref::final_color(w.scene, ref::light_vertex(w.scene, p, nn, w.colors ? &col : nullptr, back));
      }
    });
    for (KernelVariant v : {KernelVariant::double_precision, KernelVariant::exact_float, KernelVariant::fast_float,
                            KernelVariant::scalar_float}) {
      const double t = time_litbake(w, a, out, 1, args.runs, v).cpu;
      double mx[4] = {0, 0, 0, 0}, sum[4] = {0, 0, 0, 0};
      std::size_t differ = 0;
      int max8 = 0;
      for (std::size_t i = 0; i < sample; ++i) {
        for (int c = 0; c < 4; ++c) {
          const double e = std::fabs(double(out[4 * i + c]) - ref[i][c]);
          mx[c] = std::max(mx[c], e);
          sum[c] += e;
          const int q = quantize_unorm8(out[4 * i + c]);
          const int qr = int(std::clamp(ref[i][c], 0.0, 1.0) * 255.0 + 0.5);
          if (q != qr) {
            ++differ;
            max8 = std::max(max8, std::abs(q - qr));
          }
        }
      }
      const double share = double(differ) / double(4 * sample);
      const double mean = (sum[0] + sum[1] + sum[2] + sum[3]) / double(4 * sample);
      std::printf("%-8s %-8s %10.2f %10.1f %10.2e %10.2e %10.2e %10.2e %11.5f%% %6d\n", kernel_variant_name(v),
                  w.key.c_str(), t * 1e3, double(n) / t * 1e-6, mx[0], mx[1], mx[2], mean, share * 100.0, max8);
      csv << kernel_variant_name(v) << "," << w.key << "," << n << "," << t << "," << double(n) / t;
      for (double m : mx) csv << "," << m;
      for (double s : sum) csv << "," << s / double(sample);
      csv << "," << share << "," << max8 << "\n";
    }
  }
  csv.close();
  std::printf("wrote %s\n", args.csv.c_str());
  if (!args.png.empty()) {
    // Time (ms per million vertices) against the largest channel error, one
    // point per variant and workload.
    const std::string gp = args.png + ".gp";
    std::ofstream g(gp);
    g << "set terminal pngcairo size 1000,700 noenhanced\n"
         "set output '" << args.png << "'\n"
         "set datafile separator ','\n"
         "set logscale xy\n"
         "set grid\n"
         "set key outside right\n"
         "set xlabel 'run time, ms per million vertices (1 thread)'\n"
         "set ylabel 'max abs error vs double reference (any channel, before quantization)'\n"
         "set title 'litbake kernel variants: run time against error'\n"
         "err(r,g,b,a) = (m = r > g ? r : g, m = m > b ? m : b, m = m > a ? m : a, m < 1e-9 ? 1e-9 : m)\n"
         "plot for [v in 'double exact fast scalar'] '" << args.csv << "' using "
         "(strcol(1) eq v ? 1e9*$4/$3 : 1/0):(err($6,$7,$8,$9)) with points pointsize 1.6 title v, \\\n"
         "     '" << args.csv << "' using (1e9*$4/$3):(err($6,$7,$8,$9)):(strcol(1) eq 'exact' ? strcol(2) : '') "
         "with labels offset 0.8,0.8 font ',8' notitle\n";
    g.close();
    const std::string cmd = "gnuplot '" + gp + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "bench_kernel: gnuplot failed (is gnuplot-nox installed?)\n");
    else std::printf("wrote %s\n", args.png.c_str());
  }
  return 0;
}

// --- the CLI's shade stage against the kernel alone -------------------------------

// The shade stage `litbake bake --stats` reports, one per bake.
std::vector<double> cli_shade_seconds(const std::string& mesh, const std::string& scene, const std::string& dir,
                                      int runs) {
  const std::string stats = dir + "/stats.json";
  const std::string cmd = std::string("'") + LITBAKE_CLI + "' bake '" + mesh + "' --scene '" + scene + "' -o '" + dir +
                          "/out.ply' -q --threads 0 --stats '" + stats + "'";
  std::vector<double> t;
  for (int r = 0; r <= runs; ++r) {  // the first warms the page cache
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "bench_kernel: %s failed\n", cmd.c_str());
      return {};
    }
    std::ifstream f(stats);
    if (r > 0) t.push_back(nlohmann::json::parse(f)["stages"]["shade"].get<double>());
  }
  return t;
}

// "median (min-max)" of seconds, in ms.
std::string spread_ms(const std::vector<double>& t) {
  if (t.empty()) return "failed";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.2f (%.2f-%.2f)", median(t) * 1e3, *std::min_element(t.begin(), t.end()) * 1e3,
                *std::max_element(t.begin(), t.end()) * 1e3);
  return buf;
}

int run_cli(const Args& args) {
  const std::size_t want = args.sizes.front();
  const int nv = std::max(3, int(std::sqrt(double(want) / 2.0)));
  const Mesh torus = make_torus(2 * nv, nv);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("litbake-bench-kernel-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  BakedMesh file;
  file.positions = torus.positions;
  file.normals = torus.normals;
  file.triangles = torus.triangles;
  file.colors.assign(4 * torus.vertex_count(), 1.0f);
  WriteOptions wo;
  wo.normals = true;
  const std::string ply = dir + "/torus.ply";
  if (!write_ply(ply, file, wo).ok) return 1;
  Mesh m;
  Warnings warnings;
  if (!load_mesh(ply, m, warnings).ok) return 1;
  const std::size_t n = m.vertex_count();
  std::printf("CPU: %s, SIMD target %s; torus of %zu vertices (binary PLY with normals); median of %d runs; load "
              "average %s\n", cpu_model().c_str(), lighting_simd_target(), n, args.runs, load_average().c_str());
  std::printf("%-58s %26s %26s %14s\n", "workload (all cores)", "CLI shade ms: median (range)",
              "kernel ms: median (range)", "ratio: median, min");
  std::vector<float> out(4 * n, 0.0f);
  for (const Workload& w : make_workloads()) {
    if (!args.workloads.empty() && ("," + args.workloads + ",").find("," + w.key + ",") == std::string::npos) continue;
    const std::string scene = dir + "/scene-" + w.key + ".json";
    std::ofstream(scene) << scene_to_json(w.scene);
    PreparedLighting L;
    if (!prepare_lighting(w.scene, L).ok) return 1;
    const VertexArrays va{m.positions.data(), m.normals.data(), nullptr, n};
    shade_vertices(L, w.scene.material, w.scene.back(), va, ShadeOptions{}, out.data());  // warm
    std::vector<double> kernel;
    for (int r = 0; r < args.runs; ++r) {
      const auto t0 = Clock::now();
      shade_vertices(L, w.scene.material, w.scene.back(), va, ShadeOptions{}, out.data());
      kernel.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    const std::vector<double> stage = cli_shade_seconds(ply, scene, dir, args.runs);
    if (stage.empty()) return 1;
    std::printf("%-58s %26s %26s %7.2f %6.2f\n", w.name.c_str(), spread_ms(stage).c_str(), spread_ms(kernel).c_str(),
                median(stage) / median(kernel),
                *std::min_element(stage.begin(), stage.end()) / *std::min_element(kernel.begin(), kernel.end()));
  }
  if (args.keep) std::printf("kept %s (torus.ply, scene-*.json)\n", dir.c_str());
  else std::filesystem::remove_all(dir);
  return 0;
}

std::vector<std::size_t> parse_sizes(const std::string& s) {
  std::vector<std::size_t> v;
  std::stringstream ss(s);
  std::string k;
  while (std::getline(ss, k, ',')) v.push_back(std::size_t(std::stod(k)));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_kernel: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--sizes") {
      args.sizes = parse_sizes(next());
      args.sizes_given = true;
    }
    else if (a == "--runs") args.runs = std::max(1, std::stoi(next()));
    else if (a == "--json") args.json = next();
    else if (a == "--csv") args.csv = next();
    else if (a == "--png") args.png = next();
    else if (a == "--target") args.target = next();
    else if (a == "--workloads") args.workloads = next();
    else if (a == "--no-mesa") args.mesa = false;
    else if (a == "--variants") args.variants = true;
    else if (a == "--cli") args.cli = true;
    else if (a == "--keep") args.keep = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--sizes N,N] [--runs R] [--json FILE] [--target NAME] [--workloads a,b,...] [--no-mesa]\n"
                   "       %s --variants [--sizes N] [--csv FILE] [--png FILE]\n"
                   "       %s --cli [--sizes N] [--runs R] [--workloads a,b] [--keep]\n",
                   argv[0], argv[0], argv[0]);
      return 2;
    }
  }
  if (!args.target.empty() && !set_lighting_simd_target(args.target)) {
    std::fprintf(stderr, "bench_kernel: target %s is not available here\n", args.target.c_str());
    return 2;
  }
  if (args.cli) {
    if (!args.sizes_given) args.sizes = {2000000};
    return run_cli(args);
  }
  return args.variants ? run_variants(args) : run_speed(args);
}
