// Test-only oracle: OpenGL fixed-function lighting computed by Mesa (OSMesa),
// read back with feedback mode. See mesa_oracle.h.
//
// DRAW_USE_LLVM. For feedback, Mesa (22.3, llvmpipe) runs the fixed-function
// vertex program in its draw module, which either JIT-compiles it with LLVM
// (DRAW_USE_LLVM unset or 1) or interprets it (DRAW_USE_LLVM=0). Measured on
// the project's 2-core machine (Release):
//   - micro: 32 distinct lighting states (1-8 lights x 4 light kinds), then
//     the same 32 again with 4000 vertices each:
//       LLVM:        first pass 2.16 s (~67 ms of JIT per new state), second
//                    pass 0.005 s (programs cached; ~40 ns per vertex);
//       interpreter: first pass 0.09 s (~3 ms per state), second 0.33 s
//                    (~2.6 us per vertex with 4.5 lights on average).
//   - the conformance suite, where nearly every scene is a new state: group
//     "directional" (100 scenes x 5000 vertices) 18.2 s with LLVM (17.1 s in
//     Mesa) against 2.4 s (1.9 s in Mesa) interpreted; "positional+attenuation"
//     26.3 s against 3.7 s; the whole suite 272 s against ~35 s. Accuracy is
//     the same to within 1e-7 (max K-M 6.2e-6 vs 6.1e-6 in "directional";
//     the same max error ratios); the interpreter's POW is powf, LLVM's is
//     gallivm's exp2(log2()) approximation.
// So the oracle defaults to the interpreter: many states with a few thousand
// vertices each is exactly the case where JIT time dominates (7-8x slower),
// and an exact pow keeps Mesa's own approximation out of the comparison.
// LLVM would only pay off for millions of vertices per state.
#include "oracle/mesa_oracle.h"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace litbake::oracle {

namespace {

// Viewport used for the feedback window coordinates (any size works; the
// buffer itself is 1x1). Window positions are checked against the expected
// ones to make sure feedback vertex k is input vertex k.
constexpr int kViewport = 1024;
constexpr double kWindowTolerancePx = 0.05;
constexpr std::size_t kPointsPerChunk = 4096;
constexpr std::size_t kTrianglesPerChunk = 1024;
constexpr int kFloatsPerVertex = 7;  // GL_3D_COLOR in RGBA mode: x y z r g b a

const char* gl_error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    default: return "unknown GL error";
  }
}

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    std::ostringstream os;
    os << "mesa oracle: " << gl_error_name(e) << " (0x" << std::hex << e << ") after " << where;
    throw std::runtime_error(os.str());
  }
}

void set_material(GLenum face, const Material& m) {
  glMaterialfv(face, GL_EMISSION, glm::value_ptr(m.emission));
  glMaterialfv(face, GL_AMBIENT, glm::value_ptr(m.ambient));
  glMaterialfv(face, GL_DIFFUSE, glm::value_ptr(m.diffuse));
  glMaterialfv(face, GL_SPECULAR, glm::value_ptr(m.specular));
  glMaterialf(face, GL_SHININESS, m.shininess);
}

// Eye-space box of a set of points, and the orthographic projection around it.
struct Box {
  glm::dvec3 lo{1e300}, hi{-1e300};
  void add(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
};

struct Ortho {
  double l, r, b, t, n, f;
  explicit Ortho(const Box& box) {
    const glm::dvec3 ext = box.hi - box.lo;
    const double m = 0.1 * std::max({ext.x, ext.y, ext.z}) + 1.0;
    l = box.lo.x - m;
    r = box.hi.x + m;
    b = box.lo.y - m;
    t = box.hi.y + m;
    // Visible eye z is [-f, -n].
    n = -box.hi.z - m;
    f = -box.lo.z + m;
  }
  void load() const {
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(l, r, b, t, n, f);
    glMatrixMode(GL_MODELVIEW);
  }
  // Expected feedback (window) coordinates of an eye-space point.
  glm::dvec3 window(const glm::dvec3& e) const {
    return {(e.x - l) / (r - l) * kViewport, (e.y - b) / (t - b) * kViewport,
            (-e.z - n) / (f - n)};
  }
};

bool window_matches(const Ortho& o, const glm::dvec3& eye, const GLfloat* fb) {
  const glm::dvec3 w = o.window(eye);
  return std::abs(fb[0] - w.x) <= kWindowTolerancePx && std::abs(fb[1] - w.y) <= kWindowTolerancePx &&
         std::abs(fb[2] - w.z) <= 1e-4;
}

}  // namespace

struct MesaOracle::Impl {
  OSMesaContext ctx = nullptr;
  unsigned char pixel[4] = {0, 0, 0, 0};
  std::vector<GLfloat> feedback;
  std::string renderer, version, llvm;
  int max_lights = 0;
  MesaOracleStats stats;

  void make_current() {
    if (!OSMesaMakeCurrent(ctx, pixel, GL_UNSIGNED_BYTE, 1, 1))
      throw std::runtime_error("mesa oracle: OSMesaMakeCurrent failed");
  }

  void validate(const Scene& s) const {
    if (static_cast<int>(s.lights.size()) > max_lights)
      throw std::invalid_argument("mesa oracle: " + std::to_string(s.lights.size()) +
                                  " lights, OpenGL has " + std::to_string(max_lights));
    if (s.color_material != ColorMaterial::none)
      throw std::invalid_argument("mesa oracle: GL_COLOR_MATERIAL is not supported");
    if (s.light_model.color_control != ColorControl::single_color)
      throw std::invalid_argument("mesa oracle: GL_SEPARATE_SPECULAR_COLOR is not supported");
  }

  // The whole lighting state, set as an OpenGL program would. back_pass: the
  // back material is bound as GL_FRONT (for the negated-normal pass).
  void set_state(const Scene& s, bool back_pass) {
    validate(s);
    make_current();
    glViewport(0, 0, kViewport, kViewport);
    glDisable(GL_CULL_FACE);
    glFrontFace(GL_CCW);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glShadeModel(GL_SMOOTH);
    glDisable(GL_COLOR_MATERIAL);
    glDisable(GL_RESCALE_NORMAL);
    glDisable(GL_TEXTURE_2D);
    glDisable(GL_FOG);
    glEnable(GL_LIGHTING);
    glMatrixMode(GL_MODELVIEW);
    for (int i = 0; i < max_lights; ++i) glDisable(GL_LIGHT0 + i);
    for (std::size_t i = 0; i < s.lights.size(); ++i) {
      const Light& L = s.lights[i];
      const GLenum id = GL_LIGHT0 + static_cast<GLenum>(i);
      // GL_POSITION and GL_SPOT_DIRECTION are transformed by the modelview
      // current when they are set.
      glLoadMatrixf(glm::value_ptr(L.modelview ? *L.modelview : s.modelview));
      glLightfv(id, GL_POSITION, glm::value_ptr(L.position));
      glLightfv(id, GL_SPOT_DIRECTION, glm::value_ptr(L.spot_direction));
      glLightfv(id, GL_AMBIENT, glm::value_ptr(L.ambient));
      glLightfv(id, GL_DIFFUSE, glm::value_ptr(L.diffuse));
      glLightfv(id, GL_SPECULAR, glm::value_ptr(L.specular));
      glLightf(id, GL_SPOT_EXPONENT, L.spot_exponent);
      glLightf(id, GL_SPOT_CUTOFF, L.spot_cutoff);
      glLightf(id, GL_CONSTANT_ATTENUATION, L.constant_attenuation);
      glLightf(id, GL_LINEAR_ATTENUATION, L.linear_attenuation);
      glLightf(id, GL_QUADRATIC_ATTENUATION, L.quadratic_attenuation);
      glEnable(id);
    }
    glLoadMatrixf(glm::value_ptr(s.modelview));
    set_material(GL_FRONT, back_pass ? s.back() : s.material);
    set_material(GL_BACK, s.back());
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, glm::value_ptr(s.light_model.ambient));
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, s.light_model.local_viewer ? GL_TRUE : GL_FALSE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE,
                  (s.light_model.two_side && !back_pass) ? GL_TRUE : GL_FALSE);
    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SINGLE_COLOR);
    if (s.normalize)
      glEnable(GL_NORMALIZE);
    else
      glDisable(GL_NORMALIZE);
    check_gl("setting the lighting state");
    ++stats.states;
  }

  // Draws `count` vertices as GL_POINTS or GL_TRIANGLES in feedback mode and
  // returns the number of floats written.
  GLint draw_feedback(GLenum mode, const float* positions, const float* normals, std::size_t count,
                      std::size_t capacity) {
    if (feedback.size() < capacity) feedback.resize(capacity);
    glFeedbackBuffer(static_cast<GLsizei>(capacity), GL_3D_COLOR, feedback.data());
    glRenderMode(GL_FEEDBACK);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, positions);
    glNormalPointer(GL_FLOAT, 0, normals);
    glDrawArrays(mode, 0, static_cast<GLsizei>(count));
    const GLint written = glRenderMode(GL_RENDER);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    check_gl("drawing in feedback mode");
    if (written < 0) throw std::runtime_error("mesa oracle: feedback buffer overflow");
    return written;
  }
};

MesaOracle::MesaOracle(const MesaOracleOptions& options) : impl_(std::make_unique<Impl>()) {
  // Read by Mesa's draw module when the context is created.
  setenv("DRAW_USE_LLVM", options.draw_use_llvm ? "1" : "0", /*overwrite=*/0);
  const char* v = std::getenv("DRAW_USE_LLVM");
  impl_->llvm = v ? v : "";
  const int attribs[] = {OSMESA_FORMAT,       OSMESA_RGBA, OSMESA_DEPTH_BITS,        0,
                         OSMESA_STENCIL_BITS, 0,           OSMESA_ACCUM_BITS,        0,
                         OSMESA_PROFILE,      OSMESA_COMPAT_PROFILE, 0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
  if (!impl_->ctx) throw std::runtime_error("mesa oracle: cannot create an OSMesa context");
  impl_->make_current();
  const auto str = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
  };
  impl_->renderer = str(GL_RENDERER);
  impl_->version = str(GL_VERSION);
  glGetIntegerv(GL_MAX_LIGHTS, &impl_->max_lights);
  check_gl("creating the context");
}

MesaOracle::~MesaOracle() {
  if (impl_ && impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

const std::string& MesaOracle::renderer() const { return impl_->renderer; }
const std::string& MesaOracle::version() const { return impl_->version; }
const std::string& MesaOracle::draw_use_llvm() const { return impl_->llvm; }
int MesaOracle::max_lights() const { return impl_->max_lights; }
const MesaOracleStats& MesaOracle::stats() const { return impl_->stats; }

std::vector<float> MesaOracle::light(const Scene& scene, const float* positions,
                                     const float* normals, std::size_t n, bool back_side) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& I = *impl_;
  I.set_state(scene, back_side);
  const glm::dmat4 mv(scene.modelview);
  std::vector<float> out(4 * n);
  std::vector<float> negated;
  for (std::size_t start = 0; start < n; start += kPointsPerChunk) {
    const std::size_t count = std::min(kPointsPerChunk, n - start);
    const float* p = positions + 3 * start;
    const float* nrm = normals + 3 * start;
    if (back_side) {
      negated.assign(nrm, nrm + 3 * count);
      for (float& c : negated) c = -c;
      nrm = negated.data();
    }
    std::vector<glm::dvec3> eye(count);
    Box box;
    for (std::size_t i = 0; i < count; ++i) {
      eye[i] = glm::dvec3(mv * glm::dvec4(p[3 * i], p[3 * i + 1], p[3 * i + 2], 1.0));
      box.add(eye[i]);
    }
    const Ortho ortho(box);
    ortho.load();
    const std::size_t per = 1 + kFloatsPerVertex;
    const GLint written = I.draw_feedback(GL_POINTS, p, nrm, count, per * count + 64);
    if (static_cast<std::size_t>(written) != per * count) {
      std::ostringstream os;
      os << "mesa oracle: feedback has " << written << " floats for " << count
         << " points, expected " << per * count << " (a point was clipped?)";
      throw std::runtime_error(os.str());
    }
    for (std::size_t i = 0; i < count; ++i) {
      const GLfloat* fb = I.feedback.data() + per * i;
      if (static_cast<GLenum>(fb[0]) != GL_POINT_TOKEN)
        throw std::runtime_error("mesa oracle: expected GL_POINT_TOKEN in feedback");
      if (!window_matches(ortho, eye[i], fb + 1)) {
        std::ostringstream os;
        os << "mesa oracle: feedback point " << start + i << " at (" << fb[1] << ", " << fb[2]
           << ", " << fb[3] << ") is not where vertex " << start + i << " projects";
        throw std::runtime_error(os.str());
      }
      std::copy(fb + 4, fb + 8, out.begin() + 4 * (start + i));
    }
  }
  I.stats.vertices += n;
  I.stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<float> MesaOracle::light_triangles(const Scene& scene, const float* positions,
                                               const float* normals, std::size_t n,
                                               bool back_facing) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& I = *impl_;
  I.set_state(scene, false);
  const glm::dmat4 mv(scene.modelview);
  const glm::dmat3 inv_upper = glm::inverse(glm::dmat3(mv));
  std::vector<float> out(4 * n);
  std::vector<float> tri_pos, tri_nrm;
  for (std::size_t start = 0; start < n; start += kTrianglesPerChunk) {
    const std::size_t count = std::min(kTrianglesPerChunk, n - start);
    std::vector<glm::dvec3> eye(count);
    Box box;
    for (std::size_t i = 0; i < count; ++i) {
      const float* p = positions + 3 * (start + i);
      eye[i] = glm::dvec3(mv * glm::dvec4(p[0], p[1], p[2], 1.0));
      box.add(eye[i]);
    }
    // Helper vertices a step `s` away along eye x and eye y (mapped back to
    // mesh space), so the winding on screen does not depend on the modelview.
    const glm::dvec3 ext = box.hi - box.lo;
    const double s = 0.01 * (std::max({ext.x, ext.y, ext.z}) + 1.0);
    const glm::dvec3 dx = inv_upper * glm::dvec3(s, 0, 0);
    const glm::dvec3 dy = inv_upper * glm::dvec3(0, s, 0);
    tri_pos.resize(9 * count);
    tri_nrm.resize(9 * count);
    Box tri_box = box;
    for (std::size_t i = 0; i < count; ++i) {
      const float* p = positions + 3 * (start + i);
      const glm::dvec3 v(p[0], p[1], p[2]);
      // (v, v+dx, v+dy) is counter-clockwise in eye xy, hence on screen.
      const glm::dvec3 a = back_facing ? v + dy : v + dx;
      const glm::dvec3 b = back_facing ? v + dx : v + dy;
      const glm::dvec3 corner[3] = {v, a, b};
      for (int k = 0; k < 3; ++k) {
        for (int c = 0; c < 3; ++c) {
          tri_pos[9 * i + 3 * k + c] = k == 0 ? p[c] : static_cast<float>(corner[k][c]);
          tri_nrm[9 * i + 3 * k + c] = normals[3 * (start + i) + c];
        }
        if (k) tri_box.add(glm::dvec3(mv * glm::dvec4(corner[k], 1.0)));
      }
    }
    const Ortho ortho(tri_box);
    ortho.load();
    const std::size_t per = 2 + 3 * kFloatsPerVertex;
    const GLint written =
        I.draw_feedback(GL_TRIANGLES, tri_pos.data(), tri_nrm.data(), 3 * count, per * count + 64);
    if (static_cast<std::size_t>(written) != per * count) {
      std::ostringstream os;
      os << "mesa oracle: feedback has " << written << " floats for " << count
         << " triangles, expected " << per * count;
      throw std::runtime_error(os.str());
    }
    for (std::size_t i = 0; i < count; ++i) {
      const GLfloat* fb = I.feedback.data() + per * i;
      if (static_cast<GLenum>(fb[0]) != GL_POLYGON_TOKEN || fb[1] != 3.0f)
        throw std::runtime_error("mesa oracle: expected a 3-vertex GL_POLYGON_TOKEN in feedback");
      // Find v_i among the three corners (the order may be rotated).
      int found = -1;
      for (int k = 0; k < 3; ++k)
        if (window_matches(ortho, eye[i], fb + 2 + kFloatsPerVertex * k)) found = k;
      if (found < 0) {
        std::ostringstream os;
        os << "mesa oracle: vertex " << start + i << " is missing from its triangle's feedback";
        throw std::runtime_error(os.str());
      }
      const GLfloat* col = fb + 2 + kFloatsPerVertex * found + 3;
      std::copy(col, col + 4, out.begin() + 4 * (start + i));
    }
  }
  I.stats.vertices += n;
  I.stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

MesaOracle& shared_oracle() {
  static MesaOracle oracle;
  return oracle;
}

std::vector<float> mesa_light(const Scene& scene, const float* positions, const float* normals,
                              std::size_t n, bool back_side) {
  return shared_oracle().light(scene, positions, normals, n, back_side);
}

}  // namespace litbake::oracle
