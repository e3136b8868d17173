// surface/least_squares.h: least-squares vertex colours (Kavan, Bargteil and
// Sloan, "Least Squares Vertex Baking", EGSR 2011, section 3), the bake's
// ColorFit::least_squares (its fit stage, src/bake/engine.cpp): the vertex
// colours c whose linear interpolation minimizes the integral of
// |truth - interpolation|^2 over the surface, the truth of
// surface/surface_truth.h. Internal; docs/surface-error.md has the figures.
//
// With the linear (hat) basis phi_i this is M c = b, M the linear-FEM mass
// matrix (per triangle of area A: A/6 on the diagonal, A/12 off it;
// triangle_mass_matrix) and b_i = integral of phi_i * truth, by the
// surface-error samples (b_i = sum_s w_s phi_i(s) truth(s)). M is symmetric
// positive definite on the vertices with area and well conditioned (with its
// diagonal D, the eigenvalues of D^-1 M lie in [1/2, 2]): Eigen's
// ConjugateGradient with the Jacobi preconditioner solves it to a relative
// residual of 1e-10 in about 20 iterations, the three channels (one matrix,
// three right-hand sides) in parallel. Split output vertices (flat faces,
// creases, materials) are separate unknowns, so a colour may jump there as
// the point bake's does.
//
// The paper's regularization against Mach bands (section 4), with weight
// W = `smoothing` (0: none, the default): (M + W R) c = b, where R adds, for
// every edge two triangles T1, T2 share, w_e |grad c|T1 - grad c|T2|^2 with
// w_e = h^2 (A1 + A2) / 3 (h: the mean edge length, so that W has no unit;
// grad on a triangle of the hat functions: n x e_i / (2 A), e_i the edge
// opposite corner i). A field linear over a flat region has no jump there,
// so it is still reproduced exactly; R is positive semidefinite, so the
// system stays symmetric positive definite (more iterations as W grows).
// The solution may leave [0, 1], which the display clamps. With `clamp` the
// solve is bounded instead, per channel: the c minimizing the same integral
// with every value in [0, 1] (an active-set solve: values the solve puts
// outside are held at the bound they cross and the others solved again,
// held values whose bound the KKT conditions reject freed again, until none
// changes), so a highlight's overshoot past 1 does not pull its neighbours
// as clamping after the solve would (LeastSquaresStats::clamped counts the
// values held at a bound). Vertices no
// triangle with an area uses keep their point colour; alpha stays the point
// bake's.
#pragma once

#include <litbake/status.h>

#include "surface/surface_truth.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace litbake {

// M's entries for one triangle of area `area`, corners in order.
void triangle_mass_matrix(double area, double out[3][3]);

struct LeastSquaresStats {
  std::size_t clamped = 0;   // R, G, B values at a bound of [0, 1] the solve held them at (with `clamp`)
  std::size_t samples = 0;   // quadrature samples
  double solve_s = 0.0;      // wall seconds assembling and solving
};

// How many of the three colour channels are solved; called from worker
// threads, never two calls at once.
using ChannelsSolved = std::function<void(std::uint64_t done)>;

// The solve for truth values given at the samples: `truth` holds R, G, B per
// sample, `fallback` RGBA per vertex (the alpha, and the colour of vertices
// without area); `rgba` gets 4 floats per vertex, in [0, 1] if `clamp`.
[[nodiscard]] Status solve_least_squares(const float* positions, const std::uint32_t* triangles,
                                         std::size_t triangle_count, std::size_t vertex_count,
                                         const SurfaceSamples& samples, const float* truth, const float* fallback,
                                         bool clamp, std::vector<float>& rgba, LeastSquaresStats* stats = nullptr,
                                         double smoothing = 0.0, const ChannelsSolved& solved = {});

}  // namespace litbake
