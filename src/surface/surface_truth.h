// surface/surface_truth.h: the per-pixel truth at the surface-error samples,
// shared by the error measurement and the least-squares fit (surface_error.h).
#pragma once

#include <litbake/surface_error.h>

#include <cstddef>
#include <functional>
#include <vector>

namespace litbake {

// Lights the samples in blocks (bounded memory) and calls fn(s0, s1, truth)
// for samples [s0, s1) in order, truth holding 4 floats (RGBA, as the kernel
// returns them) per sample.
Status for_each_truth_block(const BakedSurface& surface, const Scene& scene, const SurfaceErrorOptions& options,
                            const SurfaceSamples& samples,
                            const std::function<void(std::size_t, std::size_t, const float*)>& fn);

// The truth as displayed, R, G, B per sample: clamped to [0, 1] unless
// options.shade.clamp is off (HDR), then as the kernel returns it.
Status surface_truth(const BakedSurface& surface, const Scene& scene, const SurfaceErrorOptions& options,
                     const SurfaceSamples& samples, std::vector<float>& truth);

// measure_surface_error with the samples and their truth given (the
// surface's baked colours are compared with `truth`). With `triangle_rms`:
// per triangle, the RMS error over its samples (area-weighted, R, G and B),
// in steps.
void measure_against(const BakedSurface& surface, const SurfaceErrorOptions& options, const SurfaceSamples& samples,
                     const float* truth, SurfaceError& out, std::vector<float>* triangle_rms = nullptr);

// What the display shows for colour value c: clamped to [0, 1] and, if
// `quantized`, rounded to 8 bits as the writers do (quantize_unorm8).
float displayed(float c, bool quantized);

}  // namespace litbake
