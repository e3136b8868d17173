// Test-only oracle: the vertex colours real OpenGL (Mesa, through OSMesa)
// computes for a litbake Scene.
//
// The oracle sets the fixed-function state from the Scene exactly as an OpenGL
// program would (each light's GL_POSITION / GL_SPOT_DIRECTION under the light's
// own modelview, or the scene's; materials with glMaterialfv; glLightModel*;
// GL_NORMALIZE; then the scene's modelview for the mesh) and reads the lit
// colours back with feedback mode (glRenderMode(GL_FEEDBACK), GL_3D_COLOR):
// every vertex is drawn as a GL_POINTS point from vertex and normal arrays, in
// chunks that fit the feedback buffer, under an orthographic projection chosen
// per chunk so that every point lies inside the clip volume (lighting does not
// depend on the projection). Feedback colours are the clamped, unquantized
// floats the pipeline computed.
//
// Back colours of two-sided lighting: feedback points always carry the front
// colour, so light(..., back_side = true) binds the back material as GL_FRONT
// and negates the normals (the specification's definition of the back
// colour). light_triangles() gets the colours the other way, from real
// triangles (one per vertex) wound to face front or back, so a test can check
// that both ways agree.
//
// Not supported (throws std::invalid_argument): more lights than
// GL_MAX_LIGHTS, GL_COLOR_MATERIAL, GL_SEPARATE_SPECULAR_COLOR (feedback
// returns only the primary colour). Failures of OpenGL itself (context
// creation, GL errors, a vertex missing from feedback) throw
// std::runtime_error.
//
// One OpenGL context per process: OSMesa makes it current on the calling
// thread, so use the oracle from one thread.
#pragma once

#include <litbake/scene.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace litbake::oracle {

struct MesaOracleOptions {
  // Mesa's draw module (which runs the vertex program for feedback) either JIT
  // compiles every new lighting program with LLVM or interprets it. The value
  // is put into the DRAW_USE_LLVM environment variable before the context is
  // created unless that variable is already set (the environment wins).
  // See mesa_oracle.cpp for the measurements behind the default.
  bool draw_use_llvm = false;
};

struct MesaOracleStats {
  std::size_t states = 0;    // lighting states set (each one a new vertex program in Mesa)
  std::size_t vertices = 0;  // vertices lit
  double seconds = 0.0;      // wall time spent in OpenGL calls
};

class MesaOracle {
 public:
  explicit MesaOracle(const MesaOracleOptions& options = {});
  ~MesaOracle();
  MesaOracle(const MesaOracle&) = delete;
  MesaOracle& operator=(const MesaOracle&) = delete;

  // GL_RENDERER / GL_VERSION of the context, and the DRAW_USE_LLVM value in force.
  const std::string& renderer() const;
  const std::string& version() const;
  const std::string& draw_use_llvm() const;
  int max_lights() const;
  const MesaOracleStats& stats() const;

  // RGBA (4 floats per vertex) of `n` vertices given in mesh space
  // (positions and normals, 3 floats each). back_side = false: the front
  // colour; true: the back colour of two-sided lighting (back material,
  // negated normal), obtained with points as described above.
  std::vector<float> light(const Scene& scene, const float* positions, const float* normals,
                           std::size_t n, bool back_side);

  // The same colours from real triangles: for vertex i a triangle (v_i and two
  // helper vertices a small eye-space step away, with v_i's normal) wound
  // counter-clockwise (front-facing) or clockwise (back-facing) on screen, with
  // the scene's two-sided setting; v_i's feedback colour is returned. With
  // two-sided lighting and back_facing = true this is OpenGL's own back colour.
  std::vector<float> light_triangles(const Scene& scene, const float* positions,
                                     const float* normals, std::size_t n, bool back_facing);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A process-wide oracle with default options, created on first use.
MesaOracle& shared_oracle();

// shared_oracle().light(...).
std::vector<float> mesa_light(const Scene& scene, const float* positions, const float* normals,
                              std::size_t n, bool back_side);

}  // namespace litbake::oracle
