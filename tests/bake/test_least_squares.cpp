// bake/test_least_squares.cpp: least-squares vertex colours (internals:
// surface/least_squares.h; Kavan, Bargteil and Sloan 2011): the mass matrix, exact reproduction of a
// linear field, the optimum for a quadratic on one triangle, a lower error
// than the point bake on a sphere with a tight highlight, and the smoothing
// penalty's trade between data error and gradient jumps.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/surface_error.h>

#include "surface/least_squares.h"

#include "support/surface_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

namespace {

using namespace litbake;
using litbake::test::emission_scene;
using litbake::test::plane_with_scattered_colors;

}  // namespace

// The integral of phi_i phi_j over a triangle of area A: A/6 and A/12.
TEST(LeastSquares, MassMatrixOfOneTriangle) {
  double m[3][3];
  triangle_mass_matrix(2.4, m);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(m[i][j], i == j ? 0.4 : 0.2);
}

// A field linear over every triangle lies in the space of interpolated vertex
// colours, so the fit returns the vertex values themselves.
TEST(LeastSquares, ReproducesLinearField) {
  const Mesh mesh = plane_with_scattered_colors(4);
  BakeOptions opt;
  opt.fit = ColorFit::least_squares;
  opt.write.colors = ColorType::float32;
  opt.measure_error = true;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, emission_scene(), opt, r));
  ASSERT_EQ(r.mesh.colors.size(), mesh.colors.size());
  for (std::size_t i = 0; i < mesh.colors.size(); ++i) EXPECT_NEAR(r.mesh.colors[i], mesh.colors[i], 1e-5) << i;
  EXPECT_LT(r.report.error->rms, 1e-3);
  ASSERT_TRUE(r.report.counts.fit_clamped.has_value());
  EXPECT_EQ(*r.report.counts.fit_clamped, 0u);
}

// f = b1^2 on one triangle of area A. The optimum solves M c = r with
// M = A/12 [[2,1,1],[1,2,1],[1,1,2]] and r_i = integral of b_i b1^2, by
// the integral of b0^a b1^b b2^c = 2A a! b! c! / (a+b+c+2)!:
// r = (A/30, A/10, A/30). M^-1 = (12/A)(I - J/4) (J all ones: (I+J)^-1 =
// I - J/4), and sum r = A/6, so c_i = 12 (r_i/A - 1/24):
// c = (-0.1, 0.7, -0.1). (The point bake would give (0, 1, 0).)
TEST(LeastSquares, QuadraticOnOneTriangle) {
  const float positions[] = {0, 0, 0, 3, 0, 0, 0, 2, 0};  // A = 3
  const std::uint32_t triangles[] = {0, 1, 2};
  // One triangle: k = ceil(sqrt(density)) = 16. The rule is exact to degree
  // 2 and phi_i f is cubic: the quadrature error is O(1/k^2) of the values.
  const SurfaceSamples samples = surface_samples(positions, triangles, 1, 256.0);
  ASSERT_EQ(samples.k[0], 16u);
  std::vector<float> truth(3 * samples.triangle.size());
  for (std::size_t s = 0; s < samples.triangle.size(); ++s)
    for (int c = 0; c < 3; ++c) truth[3 * s + c] = samples.bary[2 * s] * samples.bary[2 * s];
  const float fallback[12] = {0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 1};
  std::vector<float> rgba;
  ASSERT_TRUE(solve_least_squares(positions, triangles, 1, 3, samples, truth.data(), fallback, false, rgba));
  const double expect[3] = {-0.1, 0.7, -0.1};
  for (int v = 0; v < 3; ++v)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgba[4 * v + c], expect[v], 2e-4) << v << " " << c;
  EXPECT_EQ(rgba[3], 1.0f);  // alpha from the fallback
  // Clamped: the negative corners go to 0 and are counted.
  LeastSquaresStats stats;
  ASSERT_TRUE(solve_least_squares(positions, triangles, 1, 3, samples, truth.data(), fallback, true, rgba, &stats));
  EXPECT_EQ(rgba[0], 0.0f);
  EXPECT_EQ(stats.clamped, 6u);
}

// A coarse sphere under a close light with a tight highlight: the fit has a
// lower RMS error than lighting the vertices.
TEST(LeastSquares, LowerRmsThanPointOnHighlight) {
  const Mesh mesh = make_uv_sphere(16, 32);
  Scene scene = default_scene();
  scene.lights[0].position = glm::vec4(0.6f, 0.8f, 2.5f, 1.0f);
  scene.material.specular = glm::vec4(1.0f);
  scene.material.shininess = 64.0f;
  double rms[2];
  for (int i = 0; i < 2; ++i) {
    BakeOptions opt;
    opt.measure_error = true;
    opt.fit = i == 0 ? ColorFit::point : ColorFit::least_squares;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(mesh, scene, opt, r));
    rms[i] = r.report.error->rms;
  }
  EXPECT_LT(rms[1], rms[0]) << "point " << rms[0] << " least squares " << rms[1];
}

namespace {

// The documented penalty (surface_error.h), computed here on its own: per
// triangle the gradient of the interpolated channel from its two edge
// equations, and for every edge two triangles share
// h^2 (A1 + A2) / 3 |g1 - g2|^2, h the mean edge length over all corners'
// edges; plus the data term sum_s w_s (truth_s - interpolation_s)^2.
struct Energies {
  double jump = 0.0, data = 0.0;
};

Energies energies(const Mesh& mesh, const SurfaceSamples& samples, const std::vector<float>& truth,
                  const std::vector<float>& rgba) {
  const std::size_t nt = mesh.triangle_count();
  const auto p = [&](std::uint32_t v) {
    return glm::dvec3(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]);
  };
  std::vector<glm::dvec3> grad(nt);
  std::vector<double> area(nt);
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> edge_faces;
  double length_sum = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* tri = &mesh.triangles[3 * t];
    const glm::dvec3 e1 = p(tri[1]) - p(tri[0]), e2 = p(tri[2]) - p(tri[0]);
    const double d1 = rgba[4 * tri[1]] - rgba[4 * tri[0]], d2 = rgba[4 * tri[2]] - rgba[4 * tri[0]];
    // g = a e1 + b e2 with g . e1 = d1, g . e2 = d2 (the gradient in the plane).
    const double g11 = glm::dot(e1, e1), g12 = glm::dot(e1, e2), g22 = glm::dot(e2, e2), det = g11 * g22 - g12 * g12;
    const double a = (d1 * g22 - d2 * g12) / det, b = (d2 * g11 - d1 * g12) / det;
    grad[t] = a * e1 + b * e2;
    area[t] = 0.5 * std::sqrt(det);
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t u = tri[c], v = tri[(c + 1) % 3];
      edge_faces[{std::min(u, v), std::max(u, v)}].push_back(t);
      length_sum += glm::length(p(v) - p(u));
    }
  }
  const double h = length_sum / double(3 * nt);
  Energies e;
  for (const auto& [edge, faces] : edge_faces)
    if (faces.size() == 2) {
      const glm::dvec3 d = grad[faces[0]] - grad[faces[1]];
      e.jump += h * h * (area[faces[0]] + area[faces[1]]) / 3.0 * glm::dot(d, d);
    }
  for (std::size_t s = 0; s < samples.triangle.size(); ++s) {
    const std::uint32_t* tri = &mesh.triangles[3 * samples.triangle[s]];
    const double b1 = samples.bary[2 * s], b2 = samples.bary[2 * s + 1];
    const double f = (1 - b1 - b2) * rgba[4 * tri[0]] + b1 * rgba[4 * tri[1]] + b2 * rgba[4 * tri[2]];
    e.data += samples.weight[s] * (truth[3 * s] - f) * (truth[3 * s] - f);
  }
  return e;
}

}  // namespace

// The regularized fit minimizes data + W * jump. For W1 < W2 the optimum of
// each beats the other's on its own objective, which gives (adding the two
// inequalities) jump(W2) <= jump(W1) and data(W2) >= data(W1): checked on a
// planar grid with the truth x^2 (whose interpolation has gradient jumps).
// A field linear over the plane has no jump and no data error, so it is
// reproduced whatever W. And as a constant field has neither jump nor more
// data error than the best constant, jump(W) <= data(1/3) / W.
TEST(LeastSquares, SmoothingTradesDataErrorForGradientJumps) {
  const Mesh mesh = make_plane(6);
  const SurfaceSamples samples = surface_samples(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), 16.0);
  const std::size_t nv = mesh.vertex_count();
  std::vector<float> quadratic(3 * samples.triangle.size()), linear(quadratic.size());
  for (std::size_t s = 0; s < samples.triangle.size(); ++s) {
    const std::uint32_t* tri = &mesh.triangles[3 * samples.triangle[s]];
    const double b1 = samples.bary[2 * s], b2 = samples.bary[2 * s + 1];
    const double x = (1 - b1 - b2) * mesh.positions[3 * tri[0]] + b1 * mesh.positions[3 * tri[1]] + b2 * mesh.positions[3 * tri[2]];
    const double y = (1 - b1 - b2) * mesh.positions[3 * tri[0] + 1] + b1 * mesh.positions[3 * tri[1] + 1] +
                     b2 * mesh.positions[3 * tri[2] + 1];
    for (int c = 0; c < 3; ++c) {
      quadratic[3 * s + c] = float(x * x);
      linear[3 * s + c] = float(0.5 + 0.2 * x - 0.1 * y);
    }
  }
  const std::vector<float> fallback(4 * nv, 0.5f);
  // A constant field has no jump, so data(W) + W jump(W) <= data(constant):
  // jump(W) <= data(constant) / W for the best constant, the mean 1/3 of x^2.
  const Energies constant = energies(mesh, samples, quadratic, std::vector<float>(4 * nv, 1.0f / 3.0f));
  Energies previous;
  for (double w : {0.0, 0.01, 0.1, 1.0, 10.0}) {
    SCOPED_TRACE(w);
    std::vector<float> rgba;
    ASSERT_TRUE(solve_least_squares(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), nv, samples,
                                    quadratic.data(), fallback.data(), false, rgba, nullptr, w));
    const Energies e = energies(mesh, samples, quadratic, rgba);
    if (w > 0.0) {
      EXPECT_LE(e.jump, constant.data / w * (1 + 1e-6));
      EXPECT_LT(e.jump, previous.jump * (1 + 1e-6));
      EXPECT_GT(e.data, previous.data * (1 - 1e-6));
    } else {
      EXPECT_GT(e.jump, 1e-4);  // the unregularized fit of x^2 has jumps to remove
    }
    previous = e;
    ASSERT_TRUE(solve_least_squares(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), nv, samples,
                                    linear.data(), fallback.data(), false, rgba, nullptr, w));
    for (std::size_t v = 0; v < nv; ++v)
      EXPECT_NEAR(rgba[4 * v], 0.5 + 0.2 * mesh.positions[3 * v] - 0.1 * mesh.positions[3 * v + 1], 1e-5) << v;
  }
  std::vector<float> rgba;
  EXPECT_FALSE(solve_least_squares(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), nv, samples,
                                   quadratic.data(), fallback.data(), false, rgba, nullptr, -1.0));
}
