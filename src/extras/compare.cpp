// extras/compare.cpp: `litbake compare`: bakes one mesh with every kind of
// normals and measures and pictures the differences (compare.h).
#include <litbake/compare.h>
#include <litbake/options.h>
#include <litbake/lighting.h>

#include "base/atomic_file.h"
#include "base/warning_json.h"
#include "normals/normals_internal.h"
#include "base/timing.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

namespace litbake {
namespace {

// The angle between two normals, in degrees.
double angle_deg(const float* a, const float* b) {
  const glm::dvec3 u(a[0], a[1], a[2]), v(b[0], b[1], b[2]);
  return corner_angle(u, v) * 180.0 / std::numbers::pi;
}

using detail::seconds_since;

AngleStats stats_of(std::vector<double> v) {
  AngleStats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  s.max = v.back();
  // Nearest rank: the smallest value with at least 95% of the values <= it.
  const std::size_t rank = std::size_t(std::ceil(0.95 * double(v.size())));
  s.p95 = v[std::max<std::size_t>(rank, 1) - 1];
  return s;
}

// Angles between each output vertex's normal and `ref` (3 per mesh vertex) at
// its mesh vertex. Output corner k is mesh corner k; with faces written twice
// only the front copies are judged (the back copies' normals are their
// negation), and a vertex showing the back is judged by its normal turned
// back to the front.
AngleStats angles_against(const Mesh& mesh, const BakedMesh& out, const std::vector<float>& ref) {
  std::vector<std::uint32_t> source(out.vertex_count(), 0xffffffffu);
  const std::size_t corners = out.faces_per_side ? out.triangles.size() / 2 : out.triangles.size();
  for (std::size_t k = 0; k < corners; ++k) source[out.triangles[k]] = mesh.triangles[k];
  std::vector<double> a;
  a.reserve(source.size());
  for (std::size_t o = 0; o < source.size(); ++o) {
    if (source[o] == 0xffffffffu) continue;  // unused vertex: no face, no normal to judge
    const bool back = !out.back.empty() && out.back[o];
    const float* n = &out.normals[3 * o];
    const float front[3] = {back ? -n[0] : n[0], back ? -n[1] : n[1], back ? -n[2] : n[2]};
    a.push_back(angle_deg(front, &ref[3 * std::size_t(source[o])]));
  }
  return stats_of(std::move(a));
}

ColorDiff color_diff(const CompareResult& r, std::size_t ia, std::size_t ib) {
  ColorDiff d;
  d.a = ia;
  d.b = ib;
  const BakedMesh& A = r.variants[ia].mesh;
  const BakedMesh& B = r.variants[ib].mesh;
  const std::size_t n = std::min(A.triangles.size(), B.triangles.size());
  std::size_t differ = 0;
  double sum[3] = {0, 0, 0};
  for (std::size_t k = 0; k < n; ++k) {
    const float* ca = &A.colors[4 * std::size_t(A.triangles[k])];
    const float* cb = &B.colors[4 * std::size_t(B.triangles[k])];
    for (int c = 0; c < 3; ++c) {
      const int diff = std::abs(int(quantize_unorm8(ca[c])) - int(quantize_unorm8(cb[c])));
      sum[c] += diff;
      d.max[c] = std::max(d.max[c], double(diff));
      differ += diff != 0;
    }
  }
  d.corners = n;
  for (int c = 0; c < 3; ++c) d.mean[c] = n ? sum[c] / double(n) : 0.0;
  d.share_differ = n ? double(differ) / double(3 * n) : 0.0;
  return d;
}

Image diff_image(const Image& a, const Image& b, int gain) {
  Image d(a.width, a.height, 0x000000ffu);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c)
        d.at(x, y)[c] = std::uint8_t(std::min(255, gain * std::abs(int(a.at(x, y)[c]) - int(b.at(x, y)[c]))));
  return d;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Pictures in a grid with two label lines above each and a title on top.
Image make_sheet(const std::vector<const Image*>& pics, const std::vector<std::pair<std::string, std::string>>& labels,
                 const std::string& title) {
  const int n = int(pics.size()), cols = std::min(4, std::max(1, n)), rows = (n + cols - 1) / cols;
  const int w = pics.empty() ? 1 : pics[0]->width, h = pics.empty() ? 1 : pics[0]->height;
  const int pad = 8, label_h = 2 * 7 * 2 + 3 * 4, title_h = title.empty() ? pad : 7 * 3 + 2 * pad;
  Image sheet(pad + cols * (w + pad), title_h + rows * (label_h + h + pad), 0xffffffffu);
  draw_text(sheet, pad, pad, title, 3, 0x202020ffu);
  for (int i = 0; i < n; ++i) {
    const int x = pad + (i % cols) * (w + pad), y = title_h + (i / cols) * (label_h + h + pad);
    draw_text(sheet, x, y + 4, labels[std::size_t(i)].first, 2, 0x202020ffu);
    draw_text(sheet, x, y + 4 + 14 + 4, labels[std::size_t(i)].second, 2, 0x606060ffu);
    blit(*pics[std::size_t(i)], sheet, x, y + label_h);
  }
  return sheet;
}

}  // namespace

namespace {

// One variant: how it is baked and its label on the sheet.
struct VariantSpec {
  std::string name;
  std::string label;
  Shading shading;
  NormalSource normals;
  NormalWeighting weighting = NormalWeighting::angle;
};

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// The variants compare_mesh bakes, in the order of the report: flat, smooth
// with every weighting of the option vocabulary (options.h), the file's
// normals where there are some, crease.
std::vector<VariantSpec> variant_specs(const Mesh& mesh, const CompareOptions& opt) {
  std::vector<VariantSpec> specs = {{"flat", "FLAT", Shading::flat, NormalSource::computed}};
  for (const OptionValue<NormalWeighting>& w : option_values<NormalWeighting>())
    specs.push_back({w.name, "SMOOTH " + upper(w.name), Shading::smooth, NormalSource::computed, w.value});
  if (mesh.has_normals())
    specs.push_back({"file", opt.analytic ? "FILE (ANALYTIC)" : "FILE NORMALS", Shading::smooth, NormalSource::file});
  char crease_label[64];
  std::snprintf(crease_label, sizeof crease_label, "CREASE %g", opt.bake.crease_angle);
  specs.push_back({"crease", crease_label, Shading::crease, NormalSource::computed});
  return specs;
}

// What every variant is measured against: the angle-weighted normals, and
// the exact ones when they are known.
struct References {
  std::vector<float> angle;  // 3 per mesh vertex
  bool analytic = false;     // mesh.normals are exact
};

// Bakes, measures and pictures one variant; its bake warnings go to `warnings`.
Status bake_variant(const Mesh& mesh, const Scene& scene, const VariantSpec& spec, const CompareOptions& opt,
                    const References& ref, const View& view, const RenderOptions& ro, CompareVariant& v,
                    Warnings& warnings) {
  v.name = spec.name;
  v.label = spec.label;
  v.options = opt.bake;
  v.options.shading = spec.shading;
  v.options.normals = spec.normals;
  v.options.weighting = spec.weighting;
  // `scene` is lit already (compare_mesh: scene_for_bake).
  v.options.lights = LightSource::scene;
  v.options.camera.reset();
  v.options.up.reset();
  v.options.progress = nullptr;
  BakeResult br;
  if (Status s = bake_mesh(mesh, scene, v.options, br); !s) return Status::error(v.name + ": " + s.message);
  v.mesh = std::move(br.mesh);
  v.report = std::move(br.report);
  for (const Warning& w : v.report.warnings) warnings.emplace_back(w.file, v.name + ": " + w.message);
  v.vs_angle = angles_against(mesh, v.mesh, ref.angle);
  if (ref.analytic) v.vs_true = angles_against(mesh, v.mesh, mesh.normals);
  if (Status s = render_mesh(v.mesh, view, ro, v.image); !s) return Status::error(v.name + ": " + s.message);
  return Status::success();
}

// The difference images and both sheets: every picture with its counts, and
// every difference from the reference with the share of values that differ.
void make_sheets(const CompareOptions& opt, CompareResult& out) {
  std::vector<const Image*> pics, dpics;
  std::vector<std::pair<std::string, std::string>> labels, dlabels;
  const Image& ref_img = out.variants[out.reference].image;
  for (const CompareVariant& v : out.variants) out.diff_images.push_back(diff_image(v.image, ref_img, opt.diff_gain));
  for (std::size_t i = 0; i < out.variants.size(); ++i) {
    const CompareVariant& v = out.variants[i];
    pics.push_back(&v.image);
    std::string second = std::to_string(v.mesh.vertex_count()) + " VERTS";
    if (v.vs_true) second += "  TRUE " + fmt("%.2f", v.vs_true->mean) + " DEG";
    else second += "  VS ANGLE " + fmt("%.2f", v.vs_angle.mean) + " DEG";
    labels.emplace_back(v.label, second);
    if (i == out.reference) continue;
    const ColorDiff* d = nullptr;
    for (const ColorDiff& c : out.diffs)
      if ((c.a == i && c.b == out.reference) || (c.b == i && c.a == out.reference)) d = &c;
    dpics.push_back(&out.diff_images[i]);
    dlabels.emplace_back(v.label + " - ANGLE",
                         "X" + std::to_string(opt.diff_gain) + "  " + fmt("%.1f", d ? 100.0 * d->share_differ : 0.0) +
                             "% VALUES DIFFER");
  }
  out.sheet = make_sheet(pics, labels, opt.title);
  out.diff_sheet = make_sheet(dpics, dlabels, opt.title + (opt.title.empty() ? "" : ": ") + "DIFFERENCES FROM SMOOTH ANGLE");
}

// The options checked and the scene every variant is lit with.
Status lit_scene(const Mesh& mesh, const Scene& scene, const BakeOptions& bake, Scene& lit) {
  if (OptionError e = validate(bake)) return Status::error(option_text(e, bake.option_style));
  if (bake.max_error != 0.0)
    return Status::error("max_error: compare does not refine (the variants are compared triangle by triangle)");
  return scene_for_bake(scene, bake, mesh.positions, lit);
}

}  // namespace

Status compare_mesh(const Mesh& mesh, const Scene& scene, const CompareOptions& opt, CompareResult& out) {
  const auto start = detail::Clock::now();
  out = CompareResult{};
  if (mesh.triangle_count() == 0) return Status::error("the mesh has no triangles to compare");
  const std::vector<VariantSpec> specs = variant_specs(mesh, opt);

  References ref;
  NormalStats ns;
  ref.angle = compute_vertex_normals(mesh.positions, mesh.triangles, NormalWeighting::angle, ns);
  ref.analytic = opt.analytic && mesh.normals.size() == 3 * mesh.vertex_count() && mesh.corner_normals.empty();
  if (opt.analytic && !ref.analytic)
    out.warnings.push_back("--analytic needs one normal per vertex in the file: not measured against true normals");

  Scene lit;
  if (Status s = lit_scene(mesh, scene, opt.bake, lit); !s) return s;
  RenderOptions ro = opt.render;
  ro.threads = opt.bake.threads;
  if (Status s = fit_view(mesh.positions, lit.modelview, ro, out.view); !s) return s;

  const auto report = [&](std::size_t done) {
    if (opt.progress) opt.progress(CompareProgress{done, specs.size(), seconds_since(start)});
  };
  report(0);
  // The variants bake the lit scene, its rig applied: the AO mode is the one a bake of `scene` takes.
  CompareOptions variant_opt = opt;
  variant_opt.bake.ao_mode = ao_mode_for(opt.bake, scene);
  for (const VariantSpec& spec : specs) {
    CompareVariant v;
    if (Status s = bake_variant(mesh, lit, spec, variant_opt, ref, out.view, ro, v, out.warnings); !s) return s;
    if (v.name == "angle") out.reference = out.variants.size();
    out.variants.push_back(std::move(v));
    report(out.variants.size());
  }
  for (std::size_t a = 0; a < out.variants.size(); ++a)
    for (std::size_t b = a + 1; b < out.variants.size(); ++b) out.diffs.push_back(color_diff(out, a, b));
  make_sheets(opt, out);
  return Status::success();
}

std::string compare_to_json(const CompareResult& r, const CompareOptions& opt, const std::string& title) {
  using nlohmann::json;
  json j;
  j["input"] = title;
  j["crease_angle"] = opt.bake.crease_angle;
  j["image"] = {{"width", opt.render.width}, {"height", opt.render.height}, {"samples", opt.render.samples},
                {"projection", r.view.perspective ? "perspective" : "orthographic"}};
  j["reference"] = r.variants.empty() ? "" : r.variants[r.reference].name;
  auto angles = [](const AngleStats& s) {
    return json{{"mean_deg", s.mean}, {"p95_deg", s.p95}, {"max_deg", s.max}, {"vertices", s.count}};
  };
  j["variants"] = json::array();
  for (const CompareVariant& v : r.variants) {
    json e;
    e["name"] = v.name;
    e["label"] = v.label;
    e["vertices"] = v.mesh.vertex_count();
    e["faces"] = v.mesh.triangle_count();
    e["normals_vs_angle"] = angles(v.vs_angle);
    if (v.vs_true) e["normals_vs_true"] = angles(*v.vs_true);
    if (v.report.error)
      e["surface_error"] = json{{"rms", v.report.error->rms}, {"p99", v.report.error->p99},
                                {"max", v.report.error->max}, {"samples", v.report.error->samples}};
    e["image"] = v.name + ".png";
    e["diff_image"] = "diff-" + v.name + ".png";
    j["variants"].push_back(e);
  }
  j["color_diffs"] = json::array();
  for (const ColorDiff& d : r.diffs) {
    j["color_diffs"].push_back({{"a", r.variants[d.a].name},
                                {"b", r.variants[d.b].name},
                                {"mean", {d.mean[0], d.mean[1], d.mean[2]}},
                                {"max", {d.max[0], d.max[1], d.max[2]}},
                                {"share_differ", d.share_differ},
                                {"corners", d.corners}});
  }
  j["warnings"] = r.warnings;
  return j.dump(2);
}

namespace {

// report.md: what was compared, the counts and normal angles, the colour
// differences and the pictures.
std::string report_markdown(const CompareResult& r, const CompareOptions& opt, const std::string& title) {
  std::ostringstream md;
  const std::string refname = r.variants[r.reference].name;
  md << "# litbake compare: " << title << "\n\n";
  md << "Flat normals, smooth normals with each weighting"
     << (std::any_of(r.variants.begin(), r.variants.end(), [](const CompareVariant& v) { return v.name == "file"; })
             ? ", the file's normals"
             : "")
     << " and crease-angle smoothing at " << opt.bake.crease_angle << " degrees, baked with the same scene. Pictures: "
     << opt.render.width << "x" << opt.render.height << ", " << (r.view.perspective ? "perspective" : "orthographic")
     << " view from the scene's camera, " << opt.render.samples << "x" << opt.render.samples
     << " samples per pixel, vertex colours unlit.\n\n";
  md << "![all variants](sheet.png)\n\n";
  md << "## Counts and normals\n\n";
  md << "Angle (degrees) between each output vertex's normal and the angle-weighted normal of its vertex";
  const bool analytic = !r.variants.empty() && r.variants[0].vs_true.has_value();
  if (analytic) md << ", and the exact (analytic) normal";
  md << ": mean / 95th percentile / max.\n\n";
  const bool errors = !r.variants.empty() && r.variants[0].report.error.has_value();
  if (errors)
    md << "Surface error: the bake against per-pixel lighting at " << r.variants[0].report.error->samples
       << " sample points (density " << opt.bake.error_density
       << "), in 8-bit steps: RMS / 99th percentile / max.\n\n";
  md << "| variant | vertices | faces | vs angle-weighted |" << (analytic ? " vs true normals |" : "")
     << (errors ? " surface error |" : "") << "\n";
  md << "|---|---:|---:|---|" << (analytic ? "---|" : "") << (errors ? "---|" : "") << "\n";
  auto a3 = [](const AngleStats& s) { return fmt("%.3f", s.mean) + " / " + fmt("%.3f", s.p95) + " / " + fmt("%.3f", s.max); };
  for (const CompareVariant& v : r.variants) {
    md << "| " << v.name << " | " << v.mesh.vertex_count() << " | " << v.mesh.triangle_count() << " | "
       << a3(v.vs_angle) << " |";
    if (analytic) md << " " << (v.vs_true ? a3(*v.vs_true) : "") << " |";
    if (errors && v.report.error)
      md << " " << fmt("%.3f", v.report.error->rms) << " / " << fmt("%.3f", v.report.error->p99) << " / "
         << fmt("%.3f", v.report.error->max) << " |";
    else if (errors) md << " |";
    md << "\n";
  }
  md << "\n## Colour differences\n\n";
  md << "Per triangle corner, 8-bit display values: mean / max of |a - b| per channel (R, G, B, in 8-bit steps), "
        "and the share of R, G, B values that differ.\n\n";
  md << "| a | b | mean R G B | max R G B | values that differ |\n|---|---|---|---|---:|\n";
  for (const ColorDiff& d : r.diffs) {
    md << "| " << r.variants[d.a].name << " | " << r.variants[d.b].name << " | " << fmt("%.2f", d.mean[0]) << " "
       << fmt("%.2f", d.mean[1]) << " " << fmt("%.2f", d.mean[2]) << " | " << fmt("%.0f", d.max[0]) << " "
       << fmt("%.0f", d.max[1]) << " " << fmt("%.0f", d.max[2]) << " | " << fmt("%.1f", 100.0 * d.share_differ)
       << "% |\n";
  }
  md << "\n## Pictures\n\n";
  md << "Differences from `" << refname << "`, |a - b| x " << opt.diff_gain << " per channel:\n\n";
  md << "![differences](diff-sheet.png)\n\n";
  md << "| variant | picture | difference from " << refname << " |\n|---|---|---|\n";
  for (const CompareVariant& v : r.variants)
    md << "| " << v.name << " | ![" << v.name << "](" << v.name << ".png) | ![diff " << v.name << "](diff-" << v.name
       << ".png) |\n";
  if (!r.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const Warning& w : r.warnings) md << "- " << warning_text(w) << "\n";
  }
  return md.str();
}

Status write_text(const std::string& path, const std::string& text) {
  return detail::write_atomically(path, [&](std::FILE* f) { return std::fwrite(text.data(), 1, text.size(), f) == text.size(); });
}

}  // namespace

Status write_compare_report(const CompareResult& r, const CompareOptions& opt, const std::string& dir,
                            const std::string& title) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::error("cannot create the report directory: " + ec.message());
  auto path = [&](const std::string& f) { return (fs::path(dir) / f).string(); };
  for (std::size_t i = 0; i < r.variants.size(); ++i) {
    if (Status s = write_png(path(r.variants[i].name + ".png"), r.variants[i].image); !s) return s;
    if (Status s = write_png(path("diff-" + r.variants[i].name + ".png"), r.diff_images[i]); !s) return s;
  }
  if (Status s = write_png(path("sheet.png"), r.sheet); !s) return s;
  if (Status s = write_png(path("diff-sheet.png"), r.diff_sheet); !s) return s;
  const std::string mdtext = report_markdown(r, opt, title), json = compare_to_json(r, opt, title) + "\n";
  if (Status s = write_text(path("report.md"), mdtext); !s) return s;
  return write_text(path("report.json"), json);
}

}  // namespace litbake
