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

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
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
  // Bounded to [0, 1]: the negative corners are held at 0 (6 values) and
  // the middle one solved again alone, c_1 = r_1 / M_11 = (A/10) / (A/6) =
  // 0.6; the bound is optimal as the gradient at the held corners,
  // M_01 c_1 - r_0 = 0.6 A/12 - A/30 = A/60, is >= 0. (Clamping the
  // unbounded solve would leave c_1 at 0.7.)
  LeastSquaresStats stats;
  ASSERT_TRUE(solve_least_squares(positions, triangles, 1, 3, samples, truth.data(), fallback, true, rgba, &stats));
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(rgba[c], 0.0f);
    EXPECT_NEAR(rgba[4 + c], 0.6, 2e-4);
    EXPECT_EQ(rgba[8 + c], 0.0f);
  }
  EXPECT_EQ(stats.clamped, 6u);
}

namespace {

// The least-squares objective sum_s w_s (truth_s - interpolation_s)^2 of
// one channel as a quadratic in the vertex values: 1/2 x'Hx - g'x + const,
// H = 2 M, g = 2 b, assembled here from the samples alone.
struct Quadratic {
  std::vector<std::vector<double>> h;
  std::vector<double> g;
};

Quadratic quadratic_of(const Mesh& mesh, const SurfaceSamples& samples, const std::vector<float>& truth, int channel) {
  const std::size_t n = mesh.vertex_count();
  Quadratic q{std::vector<std::vector<double>>(n, std::vector<double>(n, 0.0)), std::vector<double>(n, 0.0)};
  for (std::size_t s = 0; s < samples.triangle.size(); ++s) {
    const std::uint32_t* tri = &mesh.triangles[3 * samples.triangle[s]];
    const double b1 = samples.bary[2 * s], b2 = samples.bary[2 * s + 1];
    const double phi[3] = {1.0 - b1 - b2, b1, b2};
    for (int i = 0; i < 3; ++i) {
      q.g[tri[i]] += 2.0 * samples.weight[s] * phi[i] * truth[3 * s + channel];
      for (int j = 0; j < 3; ++j) q.h[tri[i]][tri[j]] += 2.0 * samples.weight[s] * phi[i] * phi[j];
    }
  }
  return q;
}

double objective(const Quadratic& q, const std::vector<double>& x) {
  double f = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    f -= q.g[i] * x[i];
    for (std::size_t j = 0; j < x.size(); ++j) f += 0.5 * x[i] * q.h[i][j] * x[j];
  }
  return f;
}

// Solves the dense system a x = r by Gaussian elimination with partial pivoting.
std::vector<double> gauss(std::vector<std::vector<double>> a, std::vector<double> r) {
  const std::size_t n = r.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t i = c + 1; i < n; ++i)
      if (std::fabs(a[i][c]) > std::fabs(a[p][c])) p = i;
    std::swap(a[c], a[p]);
    std::swap(r[c], r[p]);
    for (std::size_t i = c + 1; i < n; ++i) {
      const double f = a[i][c] / a[c][c];
      for (std::size_t j = c; j < n; ++j) a[i][j] -= f * a[c][j];
      r[i] -= f * r[c];
    }
  }
  std::vector<double> x(n);
  for (std::size_t c = n; c-- > 0;) {
    double v = r[c];
    for (std::size_t j = c + 1; j < n; ++j) v -= a[c][j] * x[j];
    x[c] = v / a[c][c];
  }
  return x;
}

// The minimum over [0, 1]^n by brute force: every assignment of each value
// to 0, 1 or free, the free ones solved with the others fixed, the best
// feasible one kept (the minimum of a convex quadratic over a box is the
// unconstrained minimum over one face of it).
std::vector<double> box_minimum(const Quadratic& q) {
  const std::size_t n = q.g.size();
  std::size_t states = 1;
  for (std::size_t i = 0; i < n; ++i) states *= 3;
  std::vector<double> best;
  double best_f = INFINITY;
  for (std::size_t code = 0; code < states; ++code) {
    std::vector<int> state(n);
    std::vector<double> x(n, 0.0);
    std::vector<std::size_t> free;
    for (std::size_t i = 0, c = code; i < n; ++i, c /= 3) {
      state[i] = int(c % 3);
      if (state[i] == 1) x[i] = 1.0;
      if (state[i] == 2) free.push_back(i);
    }
    std::vector<std::vector<double>> a(free.size(), std::vector<double>(free.size()));
    std::vector<double> r(free.size());
    for (std::size_t i = 0; i < free.size(); ++i) {
      r[i] = q.g[free[i]];
      for (std::size_t j = 0; j < n; ++j)
        if (state[j] != 2) r[i] -= q.h[free[i]][j] * x[j];
      for (std::size_t j = 0; j < free.size(); ++j) a[i][j] = q.h[free[i]][free[j]];
    }
    const std::vector<double> y = gauss(a, r);
    bool inside = true;
    for (std::size_t i = 0; i < free.size(); ++i) {
      x[free[i]] = y[i];
      inside = inside && y[i] >= 0.0 && y[i] <= 1.0;
    }
    if (!inside) continue;
    const double f = objective(q, x);
    if (f < best_f) {
      best_f = f;
      best = x;
    }
  }
  return best;
}

}  // namespace

// A peak that overshoots 1 in the middle of a 3x3-vertex plane and a dip
// below 0 at one corner, per channel at other heights: the bounded solve
// gives the box's minimum that a brute-force search over its 3^9 faces
// finds, which clamping the unbounded solve misses.
TEST(LeastSquares, BoundedSolveIsTheBoxMinimum) {
  const Mesh mesh = make_plane(2);
  ASSERT_EQ(mesh.vertex_count(), 9u);
  const SurfaceSamples samples = surface_samples(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), 64.0);
  std::vector<float> truth(3 * samples.triangle.size());
  for (std::size_t s = 0; s < samples.triangle.size(); ++s) {
    const std::uint32_t* tri = &mesh.triangles[3 * samples.triangle[s]];
    const float b1 = samples.bary[2 * s], b2 = samples.bary[2 * s + 1], b0 = 1.0f - b1 - b2;
    float p[2];
    for (int k = 0; k < 2; ++k)
      p[k] = b0 * mesh.positions[3 * tri[0] + k] + b1 * mesh.positions[3 * tri[1] + k] + b2 * mesh.positions[3 * tri[2] + k];
    const float r2 = p[0] * p[0] + p[1] * p[1];
    const float dip = (p[0] + 1.0f) * (p[0] + 1.0f) + (p[1] + 1.0f) * (p[1] + 1.0f);
    for (int c = 0; c < 3; ++c) truth[3 * s + c] = (1.2f + 0.5f * c) * std::exp(-4.0f * r2) + 0.4f - 0.9f * std::exp(-3.0f * dip);
  }
  std::vector<float> fallback(4 * 9, 0.5f), bounded, unbounded;
  LeastSquaresStats stats;
  ASSERT_TRUE(solve_least_squares(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), 9, samples,
                                  truth.data(), fallback.data(), true, bounded, &stats));
  ASSERT_TRUE(solve_least_squares(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), 9, samples,
                                  truth.data(), fallback.data(), false, unbounded));
  std::size_t outside = 0, at_bound = 0;
  for (int c = 0; c < 3; ++c) {
    SCOPED_TRACE("channel " + std::to_string(c));
    const Quadratic q = quadratic_of(mesh, samples, truth, c);
    const std::vector<double> expect = box_minimum(q);
    ASSERT_EQ(expect.size(), 9u);
    std::vector<double> got(9), clamped(9);
    for (std::size_t v = 0; v < 9; ++v) {
      got[v] = bounded[4 * v + c];
      EXPECT_NEAR(got[v], expect[v], 1e-6) << v;
      at_bound += expect[v] == 0.0 || expect[v] == 1.0;
      const double u = unbounded[4 * v + c];
      outside += u < 0.0 || u > 1.0;
      clamped[v] = std::clamp(u, 0.0, 1.0);
    }
    // Clamping after the solve is worse (the case needs the bounded solve).
    EXPECT_LT(objective(q, got), objective(q, clamped) - 1e-6);
  }
  EXPECT_GT(outside, 3u);
  EXPECT_EQ(stats.clamped, at_bound);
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
