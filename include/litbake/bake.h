// litbake/bake.h: the whole pipeline, top to bottom:
//   load -> normals -> rays (shadows, AO; optional) -> shade -> fit, error
//   (optional) -> write,
// with refinement (BakeOptions::max_error) repeating normals to error on a
// refined mesh. bake_mesh bakes a mesh in memory, bake_file a file (or a mesh
// in memory) to a file; OpenMesh meshes have bake_openmesh (openmesh.h). All
// run the one engine (src/bake/engine.h; docs/pipeline.md). The CLI's `bake`
// is bake_file plus argument parsing and printing.
#pragma once

#include <litbake/export.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/normals.h>
#include <litbake/rays.h>
#include <litbake/scene.h>
#include <litbake/status.h>
#include <litbake/surface_error.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// smooth: shared vertices; flat: a colour per face; crease: smooth except
// along edges sharper than BakeOptions::crease_angle, where vertices split
// (compute_crease_normals in normals.h; Blender's auto smooth).
enum class Shading { smooth, flat, crease };

// Where smooth-shading normals come from. `automatic`: the file's normals when
// it has them, else computed. `file`: the file's normals (corners the file
// gives none get computed normals, with a warning). `computed`: computed,
// whatever the file has. Computed normals (and crease fans) are weighted by
// BakeOptions::weighting. The `normals` option names both at once
// (parse_normals in options.h).
enum class NormalSource { automatic, file, computed };

// Where the lights come from: the scene's, or `automatic`, the light rig
// (rig.h) that frames the mesh in place of the scene's lights.
enum class LightSource { scene, automatic };

// How the vertex colours are chosen: `point` lights each vertex (OpenGL's
// per-vertex lighting); `least_squares` fits them to per-pixel lighting over
// the surface (surface_error.h; docs/surface-error.md).
enum class ColorFit { point, least_squares };

// The stages of a bake, in pipeline order.
enum class Stage { load, normals, rays, shade, fit, fit_solve, error, refine, write };

// How far a stage is. `pass`: the refinement pass (1, 2, ...; 0 without
// refinement); `done` of `total` work items: rays traced (Stage::rays),
// surface samples lit (Stage::fit; Stage::error when no fit lit them),
// colour channels solved of 3 (Stage::fit_solve), triangles within
// max_error of the pass's triangles (Stage::refine, reported once the pass
// has measured them; the pass's end then reports done == total).
struct BakeProgress {
  Stage stage = Stage::rays;
  std::size_t pass = 0;
  std::uint64_t done = 0, total = 0;
  double elapsed_s = 0.0;  // since the stage started
};

// How messages name options: OptionStyle::cli, "--ao-to-alpha: needs --ao >
// 0"; OptionStyle::keyword, for the library's Status and Python,
// "ao_to_alpha: needs ao > 0" (every "--name" becomes its keyword;
// option_text in options.h).
enum class OptionStyle { cli, keyword };

struct BakeOptions {
  Shading shading = Shading::smooth;
  double crease_angle = 30.0;    // degrees, for Shading::crease (normals: the weighting; file normals unused)
  NormalSource normals = NormalSource::automatic;
  NormalWeighting weighting = NormalWeighting::angle;  // computed normals and crease fans
  WriteOptions write;            // colours uchar/float, ascii, normals
  bool clamp = true;             // false keeps HDR values (only useful with float colours)
  bool file_materials = true;    // use MTL materials where the mesh has them; else the scene's material
  int threads = 0;               // 0 = all cores; bake_file limits its load and write too
  KernelVariant kernel = KernelVariant::exact_float;  // lighting kernel variant (--kernel, see lighting.h)
  bool force = false;            // allow the output to overwrite the input (or a file the input's load read)
  LoadLimits load;               // what bake_file's load may read (mesh.h: where side files may be)
  // How a failure the options cause names them (validate's, the memory
  // estimate's); a front end asks for its own spelling (the CLI: cli).
  OptionStyle option_style = OptionStyle::keyword;
  RayOptions rays;               // shadows and ambient occlusion (rays.h); off by default
  // What the AO factor scales (lighting.h): the ambient terms (OpenGL's
  // ambient times the occlusion) or the whole lit colour; automatic (the
  // default): the whole colour under a light rig, whose lights have no
  // ambient, else the ambient terms (ao_mode_for, options.h).
  AoMode ao_mode = AoMode::automatic;
  // Also write the AO factor per vertex: PLY `float ao`, glTF `_AO` (FLOAT
  // SCALAR); OBJ cannot carry it. Needs rays.ao_samples > 0.
  bool write_ao = false;
  // Write the AO factor as each vertex's alpha (PLY alpha, glTF COLOR_0's;
  // OBJ colours have none) instead of the material's diffuse alpha. Needs
  // rays.ao_samples > 0 (bake_mesh fails without it).
  bool ao_to_alpha = false;
  // Measure the bake against per-pixel lighting (surface_error.h) into
  // BakeReport::error; error_density: about the sub-triangles of an average triangle (3 samples each;
  // with max_error, an average triangle of the input, in every pass).
  bool measure_error = false;
  double error_density = 4.0;   // also the least-squares fit's quadrature
  ColorFit fit = ColorFit::point;
  // The least-squares fit's penalty on gradient jumps across edges (Mach
  // bands), weight W >= 0 (docs/surface-error.md, "Regularization"); 0: none.
  double fit_smoothing = 0.0;
  // Adaptive refinement (docs/surface-error.md): with max_error > 0, split
  // triangles whose error (the RMS over the triangle's surface-error
  // samples, 8-bit steps) exceeds max_error, conforming, and bake again, until every
  // triangle is within it or the mesh would pass max_vertices vertices (mesh
  // vertices, before the layout splits them at flat faces, creases and
  // material seams); then the triangles with the largest errors are split
  // first. 0 = off.
  double max_error = 0.0;
  std::size_t max_vertices = 1000000;
  // The scene as the bake lights it (scene_for_bake): `camera`, when set,
  // is its modelview and places a viewer (as the scene's "camera");
  // LightSource::automatic replaces its lights by the rig, placed from that
  // camera, else the scene's camera or modelview where it is not the
  // identity, else a camera that frames the mesh; `up` is the rig's up axis
  // (for a rig the scene asks for too).
  LightSource lights = LightSource::scene;
  std::optional<Camera> camera;
  std::optional<glm::vec3> up;
  // Progress of the stages that can take long: rays (RayOptions::progress's
  // reports; rays.progress is still called too), fit (the samples lit),
  // fit_solve, error (the samples lit, where no fit lit them, then the
  // comparison) and refine (after each pass's measurement); with refinement
  // each pass's stages report with their pass. Called from worker threads,
  // never two calls at once, about 10 times a second at most and once when a
  // stage ends (done == total; 0 of 0 where there was no work, as rays
  // without a ray to trace).
  std::function<void(const BakeProgress&)> progress;
};

// What one bake counted. Written as JSON by BakeReport::to_json.
struct BakeCounts {
  std::size_t input_faces = 0;            // face records in the file (LoadCounts::file_faces)
  std::size_t input_vertices = 0;
  std::size_t input_triangles = 0;
  std::size_t output_faces = 0;           // triangles written
  std::size_t output_vertices = 0;
  std::size_t degenerate_faces = 0;       // zero-area triangles (NormalStats)
  std::size_t repeated_index_faces = 0;   // LoadCounts
  std::size_t polygons_triangulated = 0;  // LoadCounts
  std::size_t skipped_points_lines = 0;   // LoadCounts::skipped_elements
  std::size_t unused_vertices = 0;        // vertices no face uses (NormalStats)
  // Vertices the output has beyond the mesh's own, from splitting at flat
  // faces, normal seams and material boundaries.
  std::size_t duplicated_vertices = 0;
  std::size_t fallback_normals = 0;       // NormalStats::fallback_vertices
  std::size_t invalid_file_normals = 0;   // LoadCounts::invalid_normals
  std::size_t lights = 0;                 // the scene's lights
  std::size_t materials = 0;              // the mesh's materials where the bake uses them, else 0
  bool file_normals_used = false;
  // Rays traced (RayStats); set only when the rays stage ran.
  std::optional<std::uint64_t> shadow_rays, ao_rays;
  std::optional<std::uint64_t> bounce_rays;  // the bounce-gather rays traced, with bounces
  // R, G, B values the bounded least-squares fit held at 0 or 1; set only with ColorFit::least_squares.
  std::optional<std::uint64_t> fit_clamped;

  bool operator==(const BakeCounts&) const = default;
};

// Wall seconds per stage; empty where the stage did not run (bake_mesh runs
// normals, rays only with shadows or AO, shade, and fit, error and refine
// where asked for; bake_file adds load and write).
struct BakeStages {
  std::optional<double> load, normals, rays, shade, write;
  std::optional<double> fit;    // the least-squares fit (ColorFit::least_squares)
  std::optional<double> fit_solve;  // of `fit`: assembling and solving the system (the rest lights the samples)
  std::optional<double> error;  // the surface-error measurement (BakeOptions::measure_error)
  // Refinement (BakeOptions::max_error): the passes before the last bake and
  // the splitting; the other stages are the last bake's.
  std::optional<double> refine;
};

// The one list of the stages: the summary, --stats, progress and the docs
// take their names and order from it.
struct StageInfo {
  Stage stage;
  const char* name;                          // "fit_solve": the JSON key and progress's name
  const char* label;                         // "fit solve": the summary's words
  std::optional<double> BakeStages::*seconds;
};
std::span<const StageInfo> bake_stages();
const StageInfo& stage_info(Stage stage);

// What refinement did (BakeOptions::max_error).
struct RefineReport {
  std::size_t passes = 0;            // bakes whose errors were measured (the last one is the output)
  std::size_t vertices_added = 0;    // mesh vertices beyond the input's
  std::size_t triangles_added = 0;   // triangles beyond the input's
  std::size_t triangles_over = 0;    // output triangles still over max_error
  double max_triangle_error = 0.0;   // the largest triangle error (RMS over the triangle) of the output, steps
  bool budget_hit = false;           // max_vertices stopped it with triangles over max_error
  // Surface samples over all passes whose truth was lit, and those kept from
  // the pass before (the triangles a pass left as they were; not with bounces).
  std::uint64_t samples_lit = 0, samples_kept = 0;
};

// Counts and timings of one bake; the CLI prints them and writes them as JSON (--stats).
struct BakeReport {
  BakeCounts counts;
  BakeStages stages;
  Warnings warnings;
  std::optional<SurfaceError> error;  // with BakeOptions::measure_error
  double error_density = 0.0;         // the density it was measured with
  double error_unit_area = 0.0;       // and the unit (SurfaceErrorOptions::unit_area): with max_error, the input's
  std::optional<RefineReport> refine; // with BakeOptions::max_error
  // With BakeOptions::max_error: each pass's stages (normals to error), the
  // last pass's as `stages` has them; `stages.refine` is the others' time.
  std::vector<BakeStages> pass_stages;
  std::optional<NoiseStats> ao_noise; // with RayOptions::noise: the standard errors the AO put in the colours
  std::optional<NoiseStats> shadow_noise; // with RayOptions::noise: those the soft shadows put in the colours
  std::optional<NoiseStats> gather_noise; // with RayOptions::noise and bounces: those the first bounce's gathering reached

  // {"counts": {...}, "stages": {...}, "warnings": [...]}, keys in
  // alphabetical order, counts as integers (file_normals_used as 0 or 1), the
  // ray counts and the stages only where they ran; with a measured error also
  // "error": {"area", "density", "max", "p99", "rms", "samples", "unit_area"} (steps of 1/255);
  // with refinement also "refine": {"budget_hit" (0 or 1), "max_triangle_error",
  // "passes", "samples_kept", "samples_lit", "triangles_added",
  // "triangles_over", "vertices_added"} and "pass_stages": [{...}, ...] (each
  // pass's stages, as "stages"); with
  // adaptive AO also "ao_noise": {"max", "p50", "p90", "p99"} (steps), with
  // adaptive soft shadows "shadow_noise" and adaptive gathering
  // "gather_noise" (the same keys).
  std::string to_json() const;
};

// The lit mesh in memory, before it is written (tests and `compare` use it).
struct BakeResult {
  BakedMesh mesh;
  BakeReport report;
  // With BakeOptions::max_error: per output triangle, the input triangle it
  // lies in (the output triangles of input triangle t tile it); else empty.
  std::vector<std::uint32_t> input_triangle;
};

// The scene a bake lights, the one rule every driver (bake_mesh,
// bake_polygons, bake_file: the engine's setup) applies, so that no path
// drops a key of the scene or an option: `scene` with options.camera as its
// modelview (a viewer, as the scene's "camera"); with LightSource::automatic
// its lights replaced by the rig; options.up as the rig's up axis; and a rig
// (the scene's "rig" or the automatic one) turned into lights that frame the
// mesh at `positions` (3 floats per vertex; apply_light_rig in rig.h).
Status scene_for_bake(const Scene& scene, const BakeOptions& options, std::span<const float> positions, Scene& out);

// Lights an already loaded mesh. `mesh` is in the file's space. The options
// are checked first (validate in options.h) and the scene is
// scene_for_bake's; its lighting is prepared once for the whole bake (every
// stage, every refinement pass). Warnings already in out.report stay first.
Status bake_mesh(const Mesh& mesh, const Scene& scene, const BakeOptions& options, BakeResult& out);
// The same, taking the mesh's arrays where the output can use them as they
// are (positions, triangles and normals of a one-material mesh with shared
// vertices) instead of copying them; `mesh` is left valid but unspecified.
Status bake_mesh(Mesh&& mesh, const Scene& scene, const BakeOptions& options, BakeResult& out);

// load_mesh (with options.load) + bake_mesh + write_mesh, timing each stage.
// Error messages do not repeat the paths; `failed_path` says which file an
// error is about. The output's format (one write_mesh writes: formats.h) and
// validate(options, output) are checked before any work, and no file
// written (written_files: the output and what its writer writes beside it)
// replaces the input or a file its load read (Mesh::read_files: MTL
// libraries, glTF buffers, images), the same file by device and inode,
// unless options.force.
Status bake_file(const std::string& input, const std::string& output, const Scene& scene,
                 const BakeOptions& options, BakeReport& report, std::string& failed_path);

// bake_mesh + write_mesh for a mesh already in memory (a generated one, say):
// bake_file's checks and its steps after the load, with its messages and its
// atomic write. `mesh` is left valid but unspecified.
Status bake_file(Mesh&& mesh, const std::string& output, const Scene& scene, const BakeOptions& options,
                 BakeReport& report, std::string& failed_path);

#pragma GCC visibility pop
}  // namespace litbake
