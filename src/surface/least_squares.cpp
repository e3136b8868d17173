// surface/least_squares.cpp: least-squares vertex colours (least_squares.h;
// Kavan, Bargteil and Sloan, "Least Squares Vertex Baking", EGSR 2011):
// assemble the linear-FEM mass matrix and the projections of the truth onto
// the hat functions, then solve by Jacobi-preconditioned conjugate gradients,
// the three channels in parallel.
#include "surface/least_squares.h"

#include "base/timing.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <glm/glm.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

namespace litbake {
namespace {

double area_of(const float* positions, const std::uint32_t* tri) {
  const auto p = [&](int c) {
    const std::size_t v = 3 * std::size_t(tri[c]);
    return glm::dvec3(positions[v], positions[v + 1], positions[v + 2]);
  };
  const double a = 0.5 * glm::length(glm::cross(p(1) - p(0), p(2) - p(0)));
  return std::isfinite(a) ? a : 0.0;
}

using detail::seconds_since;

// The conjugate-gradient stopping rule: |M x - b| <= kTolerance |b| per
// channel. With the Jacobi preconditioner the eigenvalues of D^-1 M lie in
// [1/2, 2] (each triangle's D^-1 M_t has eigenvalues 2, 1/2, 1/2), so the
// condition number is at most 4 and the error shrinks by at least
// (sqrt(4) - 1) / (sqrt(4) + 1) = 1/3 per iteration: 1e-10 takes about 21
// iterations, whatever the mesh size, and leaves the colours within about
// 1e-9 of the exact solve (docs/surface-error.md gives measured figures).
constexpr double kTolerance = 1e-10;
constexpr int kMaxIterations = 1000;

// The bounded solve's rounds (hold_in_box): at most this many, after which
// the values still outside [0, 1] are clamped.
constexpr int kMaxRounds = 64;

// One channel's conjugate-gradient solve of A x = rhs from the guess in x;
// false if it did not converge.
bool solve_channel(const Eigen::SparseMatrix<double>& a, const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(kTolerance);
  cg.setMaxIterations(kMaxIterations);
  cg.compute(a);
  x = cg.solveWithGuess(rhs, x);
  return cg.info() == Eigen::Success;
}

// Per vertex: 0 free, -1 held at 0, +1 held at 1 (the bounded solve).
using Held = std::vector<signed char>;

// M x = b with the held values fixed at their bounds: their rows and
// columns of M become the identity's and their bounds move to the
// right-hand side of the free rows.
bool solve_free(const Eigen::SparseMatrix<double>& mass, const Eigen::VectorXd& b, const Held& held,
                Eigen::VectorXd& x) {
  Eigen::SparseMatrix<double> a = mass;
  Eigen::VectorXd rhs = b;
  for (Eigen::Index v = 0; v < x.size(); ++v)
    if (held[std::size_t(v)]) x(v) = held[std::size_t(v)] > 0 ? 1.0 : 0.0;
  for (Eigen::Index col = 0; col < mass.outerSize(); ++col) {
    if (!held[std::size_t(col)]) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(mass, col); it; ++it)
      if (!held[std::size_t(it.row())]) rhs(it.row()) -= it.value() * x(col);
    rhs(col) = x(col);
  }
  a.prune([&](Eigen::Index r, Eigen::Index c, double) { return r == c || (!held[std::size_t(r)] && !held[std::size_t(c)]); });
  for (Eigen::Index v = 0; v < x.size(); ++v)
    if (held[std::size_t(v)]) a.coeffRef(v, v) = 1.0;
  return solve_channel(a, rhs, x);
}

// Holds the free values of the vertices with area (diagonal > 0) that x
// puts outside [0, 1] at the bound they cross; true if there was one.
bool hold_outside(const Eigen::VectorXd& x, const std::vector<double>& diagonal, Held& held) {
  bool any = false;
  for (std::size_t v = 0; v < diagonal.size(); ++v) {
    if (held[v] || !(diagonal[v] > 0.0)) continue;
    const double value = x(Eigen::Index(v));
    if (value < 0.0 || value > 1.0) {
      held[v] = value < 0.0 ? -1 : 1;
      any = true;
    }
  }
  return any;
}

// Frees the held values whose bound is not optimal: g = M x - b is the
// gradient of the objective 1/2 x'Mx - b'x; at 0 it must be >= 0, at 1 <= 0
// (the KKT conditions of a box). A value is freed where it is past that by
// more than 1e-6 M_vv, the gradient of a move of 1e-6: a move no display
// shows. True if one was freed.
bool free_misheld(const Eigen::SparseMatrix<double>& mass, const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                  const std::vector<double>& diagonal, Held& held) {
  const Eigen::VectorXd g = mass * x - b;
  bool any = false;
  for (std::size_t v = 0; v < held.size(); ++v) {
    const double tol = 1e-6 * diagonal[v];
    if ((held[v] < 0 && g(Eigen::Index(v)) < -tol) || (held[v] > 0 && g(Eigen::Index(v)) > tol)) {
      held[v] = 0;
      any = true;
    }
  }
  return any;
}

// The minimum of 1/2 x'Mx - b'x over the box [0, 1] for the vertices with
// area, from x, the unconstrained minimum: an active-set solve. Each round
// holds the free values outside the box at their bounds and solves the rest
// again; when none is outside, the held values whose bound fails the KKT
// conditions are freed and solved again, and when none is, x is the box's
// minimum (M is positive definite: the minimum is unique and the KKT
// conditions suffice). Rounds that only hold values are at most one per
// vertex, as each holds one more; with frees, kMaxRounds bounds them.
// `held_count` gets the values held at the end; false if a solve did not converge.
bool hold_in_box(const Eigen::SparseMatrix<double>& mass, const Eigen::VectorXd& b,
                 const std::vector<double>& diagonal, Eigen::VectorXd& x, std::size_t& held_count) {
  Held held(diagonal.size(), 0);
  for (int round = 0; round < kMaxRounds; ++round) {
    if (!hold_outside(x, diagonal, held) && !free_misheld(mass, b, x, diagonal, held)) break;
    if (!solve_free(mass, b, held, x)) return false;
  }
  held_count = 0;
  for (std::size_t v = 0; v < held.size(); ++v)
    if (held[v]) {
      x(Eigen::Index(v)) = held[v] > 0 ? 1.0 : 0.0;  // the bound itself, not the solve's rounding of it
      ++held_count;
    }
  return true;
}

// Solves M x = b column by column, the columns in parallel, each held in
// [0, 1] with `bounded` (hold_in_box); false if a column did not converge.
// `solved` hears of each column done; `held` gets the values held.
bool solve_columns(const Eigen::SparseMatrix<double>& mass, const Eigen::MatrixXd& b, bool bounded,
                   const std::vector<double>& diagonal, Eigen::MatrixXd& x, std::size_t& held,
                   const ChannelsSolved& solved) {
  x.resize(b.rows(), b.cols());
  bool ok[3] = {true, true, true};
  std::size_t held_in[3] = {0, 0, 0};
  std::uint64_t done = 0;
  std::mutex report;
  tbb::parallel_for(0, int(b.cols()), [&](int c) {
    Eigen::VectorXd col = Eigen::VectorXd::Zero(b.rows());
    const Eigen::VectorXd rhs = b.col(c);
    ok[c] = solve_channel(mass, rhs, col);
    if (ok[c] && bounded) ok[c] = hold_in_box(mass, rhs, diagonal, col, held_in[c]);
    x.col(c) = col;
    const std::lock_guard<std::mutex> lock(report);
    if (solved) solved(++done);
  });
  held = held_in[0] + held_in[1] + held_in[2];
  return ok[0] && ok[1] && ok[2];
}

// The gradients of triangle tri's hat functions (grad phi_i = n x e_i / 2A,
// e_i the edge opposite corner i, n the unit normal); false without area.
bool hat_gradients(const float* positions, const std::uint32_t* tri, glm::dvec3 out[3]) {
  glm::dvec3 p[3];
  for (int c = 0; c < 3; ++c) {
    const std::size_t v = 3 * std::size_t(tri[c]);
    p[c] = glm::dvec3(positions[v], positions[v + 1], positions[v + 2]);
  }
  const glm::dvec3 cross = glm::cross(p[1] - p[0], p[2] - p[0]);  // n * 2A
  const double twice_area = glm::length(cross);
  if (!(twice_area > 0.0) || !std::isfinite(twice_area)) return false;
  const glm::dvec3 n = cross / twice_area;
  for (int i = 0; i < 3; ++i) out[i] = glm::cross(n, p[(i + 2) % 3] - p[(i + 1) % 3]) / twice_area;
  return true;
}

// W R's entries (surface_error.h): for each edge two triangles with area
// share, w_e (G1_u - G2_u) . (G1_v - G2_v) over the four vertices u, v of
// the pair, G_k the triangle's gradient of phi_k (0 where k is not a corner).
void add_gradient_jumps(const float* positions, const std::uint32_t* triangles, std::size_t nt, double weight,
                        std::vector<Eigen::Triplet<double>>& entries) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;  // (edge key, triangle)
  edges.reserve(3 * nt);
  double length_sum = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* tri = triangles + 3 * t;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = std::min(tri[c], tri[(c + 1) % 3]), b = std::max(tri[c], tri[(c + 1) % 3]);
      edges.emplace_back((std::uint64_t(a) << 32) | b, std::uint32_t(t));
      const glm::dvec3 pa(positions[3 * std::size_t(a)], positions[3 * std::size_t(a) + 1], positions[3 * std::size_t(a) + 2]);
      const glm::dvec3 pb(positions[3 * std::size_t(b)], positions[3 * std::size_t(b) + 1], positions[3 * std::size_t(b) + 2]);
      length_sum += glm::length(pb - pa);
    }
  }
  if (edges.empty()) return;
  const double h = length_sum / double(edges.size());
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    if (edges[i].first != edges[i + 1].first) continue;
    if (i + 2 < edges.size() && edges[i + 2].first == edges[i].first) {  // non-manifold: not one jump
      while (i + 1 < edges.size() && edges[i + 1].first == edges[i].first) ++i;
      continue;
    }
    const std::uint32_t* t1 = triangles + 3 * std::size_t(edges[i].second);
    const std::uint32_t* t2 = triangles + 3 * std::size_t(edges[i + 1].second);
    glm::dvec3 g1[3], g2[3];
    if (!hat_gradients(positions, t1, g1) || !hat_gradients(positions, t2, g2)) continue;
    // The four vertices and each one's jump G1 - G2.
    std::uint32_t verts[6];
    glm::dvec3 jump[6];
    int n = 0;
    const auto add = [&](std::uint32_t v, const glm::dvec3& g) {
      for (int k = 0; k < n; ++k)
        if (verts[k] == v) {
          jump[k] += g;
          return;
        }
      verts[n] = v;
      jump[n++] = g;
    };
    for (int c = 0; c < 3; ++c) add(t1[c], g1[c]);
    for (int c = 0; c < 3; ++c) add(t2[c], -g2[c]);
    const double w = weight * h * h * (area_of(positions, t1) + area_of(positions, t2)) / 3.0;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) entries.emplace_back(Eigen::Index(verts[a]), Eigen::Index(verts[b]), w * glm::dot(jump[a], jump[b]));
    ++i;
  }
}

}  // namespace

void triangle_mass_matrix(double area, double out[3][3]) {
  // The integral of phi_i phi_j over a triangle of area A is A/6 for i == j
  // and A/12 otherwise (barycentric monomials: the integral of
  // b0^a b1^b b2^c is 2A a! b! c! / (a + b + c + 2)!).
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i][j] = area / (i == j ? 6.0 : 12.0);
}

Status solve_least_squares(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count,
                           std::size_t vertex_count, const SurfaceSamples& samples, const float* truth,
                           const float* fallback, bool clamp, std::vector<float>& rgba, LeastSquaresStats* stats,
                           double smoothing, const ChannelsSolved& solved) {
  if (!(smoothing >= 0.0) || !std::isfinite(smoothing))
    return Status::error("least squares: the smoothing weight must be a finite number >= 0");
  const auto t0 = detail::Clock::now();
  const std::size_t nv = vertex_count, nt = triangle_count;
  rgba.assign(fallback, fallback + 4 * nv);
  // The right-hand sides, one column per channel: b_i = sum_s w_s phi_i(s) truth(s).
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(Eigen::Index(nv), 3);
  for (std::size_t s = 0; s < samples.triangle.size(); ++s) {
    const std::uint32_t* tri = triangles + 3 * std::size_t(samples.triangle[s]);
    const double b1 = samples.bary[2 * s], b2 = samples.bary[2 * s + 1];
    const double phi[3] = {1.0 - b1 - b2, b1, b2};
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) b(Eigen::Index(tri[k]), c) += samples.weight[s] * phi[k] * double(truth[3 * s + c]);
  }
  // The mass matrix; a vertex without area keeps its fallback colour (row = identity).
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(9 * nt + nv);
  std::vector<double> diagonal(nv, 0.0);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* tri = triangles + 3 * t;
    double m[3][3];
    triangle_mass_matrix(area_of(positions, tri), m);
    if (m[0][0] == 0.0) continue;
    for (int i = 0; i < 3; ++i) {
      diagonal[tri[i]] += m[i][i];
      for (int j = 0; j < 3; ++j) entries.emplace_back(Eigen::Index(tri[i]), Eigen::Index(tri[j]), m[i][j]);
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (diagonal[v] > 0.0) continue;
    entries.emplace_back(Eigen::Index(v), Eigen::Index(v), 1.0);
    for (int c = 0; c < 3; ++c) b(Eigen::Index(v), c) = fallback[4 * v + c];
  }
  if (smoothing > 0.0) add_gradient_jumps(positions, triangles, nt, smoothing, entries);
  Eigen::SparseMatrix<double> mass(static_cast<Eigen::Index>(nv), static_cast<Eigen::Index>(nv));
  mass.setFromTriplets(entries.begin(), entries.end());
  Eigen::MatrixXd x;
  std::size_t clamped = 0;
  if (!solve_columns(mass, b, clamp, diagonal, x, clamped, solved))
    return Status::error("least squares: the solve did not converge");
  for (std::size_t v = 0; v < nv; ++v) {
    for (int c = 0; c < 3; ++c) {
      double value = x(Eigen::Index(v), c);
      if (!std::isfinite(value)) value = fallback[4 * v + c];
      if (clamp && (value < 0.0 || value > 1.0)) {
        value = std::clamp(value, 0.0, 1.0);
        ++clamped;
      }
      rgba[4 * v + c] = float(value);
    }
  }
  if (stats) {
    stats->clamped = clamped;
    stats->samples = samples.triangle.size();
    stats->solve_s = seconds_since(t0);
  }
  return Status::success();
}

}  // namespace litbake
