// base/float_env.h: the floating-point environment litbake's hot loops run
// in. One guard, used by the lighting kernels and the ray tracer.
#pragma once

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace litbake::detail {

// Denormal numbers flushed to zero (FTZ) and read as zero (DAZ) while the
// guard lives, and the caller's MXCSR restored afterwards. The setting is per
// thread, so each parallel task makes its own guard.
//
// Why: a specular or spot factor x^k of a small x, attenuations and products
// of small colours underflow into the denormal range, and on CPUs with a
// denormal penalty (AMD Zen 5 among them) every vector instruction that
// produces one is slow: measured 1.6x the run time of kernel workload (a),
// 1.5x of (b) (docs/speed.md). Mesa's draw module does the same for every draw
// (util_fpstate_set_denorms_to_zero in src/gallium/auxiliary/draw/draw_pt.c:
// "OpenGL doesn't care"), OpenGL 2.1 section 2.1.1 does not require
// denormals, and Embree asks for the same while tracing. Values this small
// are 2^-126 and below: no output colour can tell (the kernel tests'
// tolerances are 3e-5).
class FlushDenormals {
 public:
#if defined(__SSE__) || defined(__x86_64__)
  FlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFtz | kDaz); }
  ~FlushDenormals() { _mm_setcsr(saved_); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  static constexpr unsigned kFtz = 0x8000u;  // MXCSR bit 15: flush to zero
  static constexpr unsigned kDaz = 0x0040u;  // MXCSR bit 6: denormals are zero
  unsigned saved_;
#else
  FlushDenormals() = default;
#endif
};

}  // namespace litbake::detail
