// bake/engine.h: the bake engine, the one pipeline every driver runs:
// bake_mesh and bake_file (bake/bake.cpp), the refinement driver
// (surface/refine.h) and the OpenMesh adapter's polygon bake
// (openmesh/bake_polygons.cpp). Internal.
//
// The stages, in order (docs/pipeline.md):
//   setup    validate(options), the scene as scene_for_bake gives it, its
//            lighting prepared once for the whole bake (light_scene), the
//            thread limit;
//   normals  the output vertices with their normals (the layout: flat,
//            identity or split; bake/layout.h) and, with two-sided lighting,
//            the side each shows;
//   rays     shadows and AO per output vertex (with shadows or AO);
//   shade    the kernel per output vertex, by material and side;
//   outputs  the output arrays and the counts;
//   fit      the least-squares colours (ColorFit::least_squares);
//   error    the surface error (measure_error, and every refinement pass);
// bake_pass runs normals to error; with BakeOptions::max_error the
// refinement driver runs bake_pass on each refined mesh.
#pragma once

#include <litbake/bake.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/options.h>
#include <litbake/scene.h>
#include <litbake/status.h>

#include "base/progress.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace litbake {
class TruthCache;  // surface/truth_cache.h
}

namespace litbake::detail {

// The triangles a bake lights, on borrowed arrays: a Mesh's (input_of), or
// a polygon mesh's triangulation (bake_polygons). The arrays must stay valid
// during the bake.
struct BakeInput {
  BakeInput(const float* positions_, std::size_t vertex_count_, const std::vector<std::uint32_t>& triangles_)
      : positions(positions_), vertex_count(vertex_count_), triangles(triangles_) {}

  const float* positions;                          // 3 per vertex
  std::size_t vertex_count;
  const std::vector<std::uint32_t>& triangles;     // 3 per triangle, counter-clockwise = front
  // The file's normals, as Mesh::normals and Mesh::corner_normals (empty
  // corner_normals: normal record i is vertex i's).
  std::span<const float> normals;
  std::span<const std::uint32_t> corner_normals;
  const float* colors = nullptr;                   // null, or 4 per vertex (RGBA)
  std::span<const std::int32_t> triangle_material; // as Mesh::triangle_material
  std::span<const NamedMaterial> materials;
  LoadCounts counts;
  // Flat shading's faces: per triangle, the face it belongs to, a face's
  // triangles consecutive; the triangles of a face share its normal, its
  // output vertices (one per vertex of the face) and, with two-sided
  // lighting, the side its first triangle shows. Empty: every triangle is
  // a face of its own.
  std::span<const std::uint32_t> triangle_face;
  std::size_t face_count = 0;
  // Flat shading's normal per face, 3 floats each, used where usable_normal;
  // empty: every face's normal is computed (layout.h).
  std::span<const float> face_normals;
  // Texture coordinates, as Mesh::texcoords and Mesh::corner_texcoords: the
  // outputs carry them per output vertex (the layout splits a vertex whose
  // corners name different records).
  std::span<const float> texcoords;
  std::span<const std::uint32_t> corner_texcoords;
  // What the outputs hand on to the writer: the file's asset.
  std::shared_ptr<const SourceAsset> asset;
  // The Mesh these arrays are, where they are one: refinement starts from it.
  const Mesh* mesh = nullptr;
  // The Mesh whose arrays the outputs may take instead of copying them
  // (bake_mesh(Mesh&&)); null: they are copied.
  Mesh* owned = nullptr;

  std::size_t triangle_count() const { return triangles.size() / 3; }
};

// The arrays of `mesh`; with `owned` (== &mesh) the outputs may take them.
BakeInput input_of(const Mesh& mesh, Mesh* owned = nullptr);

// The end of the warning of an output written as a mesh of its own, without
// the input's asset: "it does not keep what the input's <format> file holds
// beyond the mesh (<SourceAsset::lost_in>)".
std::string asset_not_kept(const SourceAsset& asset);

// What a driver asks of the engine beyond BakeOptions.
struct EngineOptions {
  // Two-sided lighting. true: a vertex whose faces show both sides gets a
  // copy for the other side (with a viewer), and every face is written twice
  // without one (bake_mesh). false: every output vertex keeps one side, the
  // side of the first face that uses it, and without a viewer the front, each
  // with a warning (bake_polygons, whose vertex and face colours hold one).
  bool side_copies = true;
  // false: the outputs are the colours, the AO and the triangles only (the
  // triangles empty where they are the input's): no positions or normals are
  // copied out (bake_polygons maps the colours back itself).
  bool geometry = true;
  // The refinement pass the stages report (BakeProgress::pass; 0 without).
  std::size_t pass = 0;
  // With refinement: the truth kept from the last pass (surface/truth_cache.h),
  // which the fit and error stages light from and leave this pass's truth in.
  TruthCache* truth_cache = nullptr;
  // The area the error density counts per (SurfaceErrorOptions::unit_area);
  // 0: the pass's own mean triangle area. Refinement gives its first pass's
  // (the input's) to the passes after it.
  double sample_unit_area = 0.0;
};

// The scene a bake lights and its lighting, prepared from it once for the
// whole bake: every stage and every refinement pass lights with `lighting`,
// which refers to `scene` (hence neither copied nor moved).
struct LitScene {
  Scene scene;
  PreparedLighting lighting;

  LitScene() = default;
  LitScene(const LitScene&) = delete;
  LitScene& operator=(const LitScene&) = delete;
};

// The memory `options` ask of a bake of `in`, estimated before anything is
// allocated: the bounce-gather hits with bounces, the surface samples of
// the error measurement or the fit (surface_sample_count), and with
// refinement the mesh the vertex budget allows, with its samples. An error
// naming the option (bounce-samples for the hits; max-vertices with
// refinement, else error-density) and the estimate where it exceeds
// `available` bytes (memory_available, base/memory.h); bake() refuses then.
OptionError check_memory(const BakeInput& in, const BakeOptions& options, std::uint64_t available);

// The setup every driver runs first: `options` checked (validate, the
// message worded in options.option_style), the scene as scene_for_bake gives
// it for the mesh at `positions`, and its lighting prepared.
Status light_scene(const Scene& scene, const BakeOptions& options, std::span<const float> positions, LitScene& out);

// One pass of the stages, normals to error, with the lighting prepared. With
// `triangle_error`, the error is measured whatever BakeOptions::measure_error
// says, and it gets each output triangle's RMS error (refinement).
Status bake_pass(const BakeInput& in, const PreparedLighting& lighting, const BakeOptions& options,
                 const EngineOptions& engine, BakeResult& out, std::vector<float>* triangle_error = nullptr);

// The normal each triangle corner of `in` is lit with (3 floats per corner)
// under `options`' shading and normals, the normals stage's; stats, warnings
// and `file_normals_used` as that stage gives them. Refinement carries these.
std::vector<float> lit_corner_normals(const BakeInput& in, const BakeOptions& options, NormalStats& stats,
                                      Warnings& warnings, bool& file_normals_used);

// The whole bake: the AO mode for `scene` (ao_mode_for, options.h),
// light_scene, the thread limit (BakeOptions::threads), then one pass, or
// refinement with BakeOptions::max_error (it needs in.mesh).
// bake_mesh's, and bake_polygons' from litbake_openmesh, so exported by a
// shared litbake (docs/library.md).
[[gnu::visibility("default")]] Status bake(const BakeInput& in, const Scene& scene, const BakeOptions& options,
                                           const EngineOptions& engine, BakeResult& out);

// BakeOptions::progress for one stage: throttled to about 10 calls a second
// (base/progress.h), never two at once, and one call when the stage ends
// (done == total). Nothing is reported without a callback.
class StageProgress {
 public:
  StageProgress(const BakeOptions& options, Stage stage, std::size_t pass, std::uint64_t total);
  // `done` of the total so far (a growing count; from any thread).
  void at(std::uint64_t done);
  // The stage has ended: reports done == total, once.
  void end();

 private:
  ThrottledProgress progress_;
  std::uint64_t total_;
  std::atomic<std::uint64_t> done_{0};
  std::atomic<bool> ended_{false};
};

}  // namespace litbake::detail
