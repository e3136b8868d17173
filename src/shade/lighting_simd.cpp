// shade/lighting_simd.cpp: the SIMD lighting kernels, OpenGL 2.1 section
// 2.14.1 equation 2.1 on vectors of vertices. Google Highway compiles one copy
// of this file per SIMD target (foreach_target.h) and picks one at run time
// (HWY_DYNAMIC_DISPATCH): AVX-512 ("AVX3") or AVX2 where the CPU has them,
// else SSE4, else Highway's portable baseline ("EMU128", or "SCALAR" with the
// compilers Highway's HWY_BROKEN_EMU128 excludes). No -march flag is
// involved; one binary runs everywhere.
//
// Layout: the arrays are interleaved (xyz xyz ..., rgba rgba ...); each group
// of Lanes(d) vertices is de-interleaved into registers (structure of arrays),
// shaded, and interleaved back. Everything is lane-wise: a vertex's result
// does not depend on which lane, vector, block or thread computes it, so the
// output is bit-identical for any thread count.
//
// The light sum is factored by material: per vertex the kernel accumulates
//   A = sum att*spot * a_cli,  D = sum att*spot*vis*(n.VP) * d_cli,
//   S = sum att*spot*vis*f*(n.h)^s_rm * s_cli
// and forms c = e_cm + a_cm * ao * (a_cs + A) + d_cm * D + s_cm * S at the
// end, so the light loop never touches the (possibly per-vertex, per-side)
// material. Which terms exist is decided in the Plan (shade/lighting_plan.h),
// once per call; the branches below on Plan flags are uniform across the
// whole call.
//
// Variants: kExact uses IEEE sqrt and division and Highway's exp/log
// (<= 4 ulp) for pow; kFast uses the approximate reciprocal square root and
// reciprocal instructions and degree-4 polynomials for log2/exp2. The double
// instantiation is kExact with T = double.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "shade/lighting_simd.cpp"
// SSSE3 adds nothing over SSE4/EMU128 for this kernel: skip it (compile time).
// The scalable targets (SVE, RVV) are off too: their vectors are sizeless
// types, which cannot be members of the structs the kernel's stages pass.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "shade/lighting_plan.h"

#include <algorithm>
#include <cstring>
#include <limits>

HWY_BEFORE_NAMESPACE();
namespace litbake {
namespace detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

enum Mode { kExact = 0, kFast = 1 };

template <class D>
using V = hn::Vec<D>;
template <class D>
using M = hn::Mask<D>;

template <int kMode, class D>
HWY_INLINE V<D> InvSqrt(D d, V<D> x) {
  if constexpr (kMode == kFast) {
#if HWY_TARGET == HWY_SCALAR || HWY_TARGET == HWY_EMU128
    // These targets' estimate is a bit trick with ~3e-3 error: one Newton step.
    const auto y = hn::ApproximateReciprocalSqrt(x);
    const auto hx = hn::Mul(x, hn::Set(d, 0.5f));
    return hn::Mul(y, hn::NegMulAdd(hx, hn::Mul(y, y), hn::Set(d, 1.5f)));
#else
    return hn::ApproximateReciprocalSqrt(x);
#endif
  } else {
    // IEEE square root and division. AVX-512's 14-bit estimate plus a Newton
    // step is not enough: its 1.5 ulp (instead of 1) takes the worst case of
    // tests/shade/test_kernel_vs_reference.cpp, shininess 128, past its 3e-5
    // bound.
    return hn::Div(hn::Set(d, 1), hn::Sqrt(x));
  }
}

template <int kMode, class D>
HWY_INLINE V<D> Recip(D d, V<D> x) {
  if constexpr (kMode == kFast) {
    // 1/0 = +inf as IEEE division gives (x86's rcpps does; Highway's scalar
    // target returns 0). A zero reaches here as an attenuation denominator,
    // e.g. k2 = 1e-45 read as 0 under the kernel's DAZ (base/float_env.h).
    using T = hn::TFromD<D>;
    return hn::IfThenElse(hn::Eq(x, hn::Zero(d)), hn::Set(d, std::numeric_limits<T>::infinity()),
                          hn::ApproximateReciprocal(x));
  } else {
    return hn::Div(hn::Set(d, 1), x);
  }
}

// log2 for normal positive floats: exponent plus a degree-4 polynomial on the
// mantissa reduced to [sqrt(1/2), sqrt(2)) (max abs error 2.6e-5).
template <class D>
HWY_INLINE V<D> FastLog2(D d, V<D> x) {
  const hn::RebindToSigned<D> di;
  const auto bits = hn::Add(hn::BitCast(di, x), hn::Set(di, 0x3F800000 - 0x3F3504F3));
  const auto e = hn::ConvertTo(d, hn::Sub(hn::ShiftRight<23>(bits), hn::Set(di, 127)));
  const auto m = hn::BitCast(d, hn::Add(hn::And(bits, hn::Set(di, 0x7FFFFF)), hn::Set(di, 0x3F3504F3)));
  const auto t = hn::Sub(m, hn::Set(d, 1.0f));
  auto p = hn::Set(d, 0.255666872f);
  p = hn::MulAdd(p, t, hn::Set(d, -0.391123173f));
  p = hn::MulAdd(p, t, hn::Set(d, 0.485214057f));
  p = hn::MulAdd(p, t, hn::Set(d, -0.720541211f));
  p = hn::MulAdd(p, t, hn::Set(d, 1.44264757f));
  return hn::MulAdd(p, t, e);
}

// 2^y: rounding to the nearest integer plus a degree-4 polynomial on
// [-1/2, 1/2] (max rel error 2.7e-6); 0 below 2^-126, +inf above 2^128.
template <class D>
HWY_INLINE V<D> FastExp2(D d, V<D> y) {
  const hn::RebindToSigned<D> di;
  const auto yc = hn::Min(hn::Max(y, hn::Set(d, -126.0f)), hn::Set(d, 127.0f));
  const auto r = hn::Round(yc);
  const auto f = hn::Sub(yc, r);
  auto p = hn::Set(d, 0.00956051021f);
  p = hn::MulAdd(p, f, hn::Set(d, 0.0559170392f));
  p = hn::MulAdd(p, f, hn::Set(d, 0.240249811f));
  p = hn::MulAdd(p, f, hn::Set(d, 0.693121968f));
  p = hn::MulAdd(p, f, hn::Set(d, 0.999999191f));
  const auto scale = hn::BitCast(d, hn::ShiftLeft<23>(hn::Add(hn::ConvertTo(di, r), hn::Set(di, 127))));
  const auto res = hn::Mul(p, scale);
  const auto big = hn::Gt(y, hn::Set(d, 128.0f));
  return hn::IfThenElse(big, hn::Set(d, std::numeric_limits<float>::infinity()),
                        hn::IfThenElseZero(hn::Ge(y, hn::Set(d, -126.0f)), res));
}

// x^s for x >= 0: 0^s = 0 for s > 0 and 0^0 = 1 (docs/lighting-model.md).
template <int kMode, class D>
HWY_INLINE V<D> Pow(D d, V<D> x, V<D> s) {
  using T = hn::TFromD<D>;
  const auto pos = hn::Gt(x, hn::Zero(d));
  const auto zero_case = hn::IfThenElseZero(hn::Eq(s, hn::Zero(d)), hn::Set(d, T(1)));
  V<D> r;
  if constexpr (kMode == kFast) {
    r = FastExp2(d, hn::Mul(s, FastLog2(d, hn::Max(x, hn::Set(d, std::numeric_limits<T>::min())))));
  } else {
    const T max_log = sizeof(T) == 4 ? T(88.7228317) : T(709.782712893);
    const auto y = hn::Mul(s, hn::Log(d, hn::IfThenElse(pos, x, hn::Set(d, T(1)))));
    r = hn::IfThenElse(hn::Gt(y, hn::Set(d, max_log)), hn::Set(d, std::numeric_limits<T>::infinity()),
                       hn::Exp(d, hn::Min(y, hn::Set(d, max_log))));
  }
  return hn::IfThenElse(pos, r, zero_case);
}

// x^k for an integer exponent k in [1, 128] (decided per scene): square and
// multiply, at most 14 products and far cheaper than exp(k log x). Its
// rounding error grows as ~k ulp (x^(2m) = (x^m)^2 doubles the relative error
// of x^m and adds one rounding: up to (k - 1) x 2^-24 in float), so the exact
// float variant multiplies in float up to k = 32 (< 2e-6 relative) and in
// double above (PowIntWide: 127 x 2^-53 at k = 128, then one rounding to
// float, so the power is within 0.5 ulp plus 1.5e-14 of x^k); the double
// variant and the fast variant always in their own precision. 0^k = 0.
constexpr unsigned kMaxExactPowInt = 32;
template <unsigned K, class D>
HWY_INLINE V<D> PowIntK(D d, V<D> x) {
  if constexpr (K == 1) {
    return x;
  } else if constexpr (K % 2 == 0) {
    const auto h = PowIntK<K / 2>(d, x);
    return hn::Mul(h, h);
  } else {
    return hn::Mul(PowIntK<K - 1>(d, x), x);
  }
}
// The exponent is the same for the whole call, so the switch is perfectly
// predicted and each case is straight-line code (a loop over the exponent's
// bits measured 13% of the run time of bench/bench_kernel.cpp's workload (a)).
template <class D>
HWY_INLINE V<D> PowInt(D d, V<D> x, unsigned k) {
  switch (k) {
#define LITBAKE_POW_CASE(K) \
  case K: return PowIntK<K>(d, x);
    LITBAKE_POW_CASE(1) LITBAKE_POW_CASE(2) LITBAKE_POW_CASE(3) LITBAKE_POW_CASE(4) LITBAKE_POW_CASE(5)
    LITBAKE_POW_CASE(6) LITBAKE_POW_CASE(7) LITBAKE_POW_CASE(8) LITBAKE_POW_CASE(10) LITBAKE_POW_CASE(12)
    LITBAKE_POW_CASE(16) LITBAKE_POW_CASE(20) LITBAKE_POW_CASE(24) LITBAKE_POW_CASE(32) LITBAKE_POW_CASE(64)
    LITBAKE_POW_CASE(128)
#undef LITBAKE_POW_CASE
    default: break;
  }
  V<D> result = x, base = x;
  bool have = false;
  for (;;) {
    if (k & 1u) {
      result = have ? hn::Mul(result, base) : base;
      have = true;
    }
    k >>= 1;
    if (!k) break;
    base = hn::Mul(base, base);
  }
  return result;
}

// x^k of floats multiplied in double: each half of the vector promoted, PowInt,
// demoted (one rounding). Highway's single-lane SCALAR target has no halves:
// it takes exp(k log x) (Pow), as accurate but slower.
template <class D>
HWY_INLINE V<D> PowIntWide(D d, V<D> x, unsigned k) {
#if HWY_TARGET == HWY_SCALAR
  return Pow<kExact>(d, x, hn::Set(d, hn::TFromD<D>(k)));
#else
  if constexpr (sizeof(hn::TFromD<D>) == 8) {
    return PowInt(d, x, k);
  } else {
    const hn::Half<D> dh;
    const hn::Rebind<double, decltype(dh)> dd;
    const auto lo = PowInt(dd, hn::PromoteTo(dd, hn::LowerHalf(dh, x)), k);
    const auto hi = PowInt(dd, hn::PromoteTo(dd, hn::UpperHalf(dh, x)), k);
    return hn::Combine(d, hn::DemoteTo(dh, hi), hn::DemoteTo(dh, lo));
  }
#endif
}

// Loads of the caller's float arrays into vectors of T.
template <class D>
HWY_INLINE V<D> LoadF(D d, const float* HWY_RESTRICT p) {
  using T = hn::TFromD<D>;
  if constexpr (sizeof(T) == 4) {
    return hn::LoadU(d, p);
  } else {
    const hn::Rebind<float, D> df;
    return hn::PromoteTo(d, hn::LoadU(df, p));
  }
}

template <class D>
HWY_INLINE void Load3(D d, const float* HWY_RESTRICT p, V<D>& x, V<D>& y, V<D>& z) {
  using T = hn::TFromD<D>;
  if constexpr (sizeof(T) == 4) {
    hn::LoadInterleaved3(d, p, x, y, z);
  } else {
    const size_t lanes = hn::Lanes(d);
    HWY_ALIGN T tmp[3 * HWY_MAX_BYTES / sizeof(T)];
    for (size_t k = 0; k < 3; ++k) hn::Store(LoadF(d, p + k * lanes), d, tmp + k * lanes);
    hn::LoadInterleaved3(d, tmp, x, y, z);
  }
}

template <class D>
HWY_INLINE void Load4(D d, const float* HWY_RESTRICT p, V<D>& x, V<D>& y, V<D>& z, V<D>& w) {
  using T = hn::TFromD<D>;
  if constexpr (sizeof(T) == 4) {
    hn::LoadInterleaved4(d, p, x, y, z, w);
  } else {
    const size_t lanes = hn::Lanes(d);
    HWY_ALIGN T tmp[4 * HWY_MAX_BYTES / sizeof(T)];
    for (size_t k = 0; k < 4; ++k) hn::Store(LoadF(d, p + k * lanes), d, tmp + k * lanes);
    hn::LoadInterleaved4(d, tmp, x, y, z, w);
  }
}

template <class D>
HWY_INLINE void Store4(D d, V<D> x, V<D> y, V<D> z, V<D> w, float* HWY_RESTRICT p) {
  using T = hn::TFromD<D>;
  if constexpr (sizeof(T) == 4) {
    hn::StoreInterleaved4(x, y, z, w, d, p);
  } else {
    const size_t lanes = hn::Lanes(d);
    const hn::Rebind<float, D> df;
    HWY_ALIGN T tmp[4 * HWY_MAX_BYTES / sizeof(T)];
    hn::StoreInterleaved4(x, y, z, w, d, tmp);
    for (size_t k = 0; k < 4; ++k) hn::StoreU(hn::DemoteTo(df, hn::Load(d, tmp + k * lanes)), df, p + k * lanes);
  }
}

// shade_vertices' sanitize() (src/shade/lighting.cpp): NaN -> 0, then [0, 1]
// (clamp) or +-FLT_MAX.
template <class D>
HWY_INLINE V<D> Sanitize(D d, V<D> c, bool clamp) {
  using T = hn::TFromD<D>;
  c = hn::IfThenElseZero(hn::Eq(c, c), c);
  if (clamp) return hn::Min(hn::Max(c, hn::Zero(d)), hn::Set(d, T(1)));
  const T mx = T(std::numeric_limits<float>::max());
  return hn::Min(hn::Max(c, hn::Set(d, -mx)), hn::Set(d, mx));
}

// ---------------------------------------------------------------------------
// The kernel in stages. ShadeVector runs them in order on one vector of
// vertices: eye space (ToEyeSpace, FaceSides, SideNormal) -> light sum
// (LightSum: per light LightDirection, then AddAmbient and AddDirect) ->
// colour sum (MaterialAt, ColourSum, StoreColours). Every stage is lane-wise.
//
// The stages pass vectors in small structs (Vec3 by value, the larger ones
// by reference). Inside the light loop the accumulators are updated one
// component at a time and LightDirection writes VP through a reference: GCC
// 12 keeps a struct of vectors that is returned or assigned whole inside the
// loop in memory, with stack stores and loads for every light.

template <class D>
using PlanOf = Plan<hn::TFromD<D>>;
template <class D>
using LightOf = LightPlan<hn::TFromD<D>>;

// A 3-vector per lane (structure of arrays).
template <class D>
struct Vec3 {
  V<D> x, y, z;
};

template <class D>
HWY_INLINE Vec3<D> Splat3(D d, const hn::TFromD<D>* v) {
  return {hn::Set(d, v[0]), hn::Set(d, v[1]), hn::Set(d, v[2])};
}

// a . b as a.x b.x + (a.y b.y + a.z b.z), with fused multiply-adds.
template <class D>
HWY_INLINE V<D> Dot(const Vec3<D> a, const Vec3<D> b) {
  return hn::MulAdd(a.x, b.x, hn::MulAdd(a.y, b.y, hn::Mul(a.z, b.z)));
}

template <class D>
HWY_INLINE Vec3<D> Scale(const Vec3<D> a, V<D> s) {
  return {hn::Mul(a.x, s), hn::Mul(a.y, s), hn::Mul(a.z, s)};
}

// Lanes whose squared length is zero, denormal, infinite or NaN: the vector
// cannot be normalized in this precision, so the scalar kernel takes them.
template <class D>
HWY_INLINE M<D> OutOfRange(D d, V<D> x) {
  using T = hn::TFromD<D>;
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  // One vfpclass: every class (NaN, +-0, +-infinity, denormal, negative)
  // but a positive normal number, [min, max].
  if constexpr (sizeof(x.raw) == 64) {
    if constexpr (sizeof(T) == 4) return M<D>{_mm512_fpclass_ps_mask(x.raw, 0xFF)};
    else return M<D>{_mm512_fpclass_pd_mask(x.raw, 0xFF)};
  }
#endif
  return hn::Not(hn::And(hn::Ge(x, hn::Set(d, std::numeric_limits<T>::min())),
                         hn::Le(x, hn::Set(d, std::numeric_limits<T>::max()))));
}

// --- eye space ---------------------------------------------------------------

// Eye space stage output: the vertices seen from the eye.
template <class D>
struct EyeVertex {
  Vec3<D> pos;     // eye-space position; 0 where the plan needs none
  Vec3<D> normal;  // eye-space normal (unit with GL_NORMALIZE); 0 without normals
  Vec3<D> to_eye;  // unit vector to the eye: -unit(pos) with a local viewer, else +z
  M<D> bad;        // lanes to hand to the scalar kernel
};

// modelview * (x, y, z, 1), divided by w when the matrix is projective.
template <class D>
HWY_INLINE Vec3<D> EyePosition(D d, const PlanOf<D>& p, const float* HWY_RESTRICT positions) {
  using T = hn::TFromD<D>;
  const auto zero = hn::Zero(d);
  Vec3<D> v{zero, zero, zero};
  if (!positions) return v;
  Load3(d, positions, v.x, v.y, v.z);
  if (!p.transform) return v;
  const T* m = p.mv;
  const auto x = hn::MulAdd(hn::Set(d, m[0]), v.x, hn::MulAdd(hn::Set(d, m[4]), v.y, hn::MulAdd(hn::Set(d, m[8]), v.z, hn::Set(d, m[12]))));
  const auto y = hn::MulAdd(hn::Set(d, m[1]), v.x, hn::MulAdd(hn::Set(d, m[5]), v.y, hn::MulAdd(hn::Set(d, m[9]), v.z, hn::Set(d, m[13]))));
  const auto z = hn::MulAdd(hn::Set(d, m[2]), v.x, hn::MulAdd(hn::Set(d, m[6]), v.y, hn::MulAdd(hn::Set(d, m[10]), v.z, hn::Set(d, m[14]))));
  if (!p.projective) return {x, y, z};
  const auto w = hn::MulAdd(hn::Set(d, m[3]), v.x, hn::MulAdd(hn::Set(d, m[7]), v.y, hn::MulAdd(hn::Set(d, m[11]), v.z, hn::Set(d, m[15]))));
  return {hn::Div(x, w), hn::Div(y, w), hn::Div(z, w)};
}

// normal matrix * n, normalized with GL_NORMALIZE. Adds to `bad` the lanes
// whose normal cannot be normalized (or is not finite).
template <int kMode, class D>
HWY_INLINE Vec3<D> EyeNormal(D d, const PlanOf<D>& p, const float* HWY_RESTRICT normals, M<D>& bad) {
  using T = hn::TFromD<D>;
  const auto zero = hn::Zero(d);
  Vec3<D> n{zero, zero, zero};
  if (!normals) return n;
  Load3(d, normals, n.x, n.y, n.z);
  if (p.transform) {
    const T* m = p.nm;
    const auto x = hn::MulAdd(hn::Set(d, m[0]), n.x, hn::MulAdd(hn::Set(d, m[3]), n.y, hn::Mul(hn::Set(d, m[6]), n.z)));
    const auto y = hn::MulAdd(hn::Set(d, m[1]), n.x, hn::MulAdd(hn::Set(d, m[4]), n.y, hn::Mul(hn::Set(d, m[7]), n.z)));
    const auto z = hn::MulAdd(hn::Set(d, m[2]), n.x, hn::MulAdd(hn::Set(d, m[5]), n.y, hn::Mul(hn::Set(d, m[8]), n.z)));
    n = {x, y, z};
  }
  const auto n2 = Dot(n, n);
  if (!p.normalize) {
    bad = hn::Or(bad, hn::Not(hn::Le(n2, hn::Set(d, std::numeric_limits<T>::max()))));  // non-finite normal
    return n;
  }
  bad = hn::Or(bad, OutOfRange(d, n2));
  return Scale(n, InvSqrt<kMode>(d, n2));
}

template <int kMode, class D>
HWY_INLINE EyeVertex<D> ToEyeSpace(D d, const PlanOf<D>& p, const float* HWY_RESTRICT positions,
                                   const float* HWY_RESTRICT normals) {
  using T = hn::TFromD<D>;
  const auto zero = hn::Zero(d);
  EyeVertex<D> v{EyePosition(d, p, positions), {zero, zero, zero}, {zero, zero, hn::Set(d, T(1))}, hn::Lt(zero, zero)};
  v.normal = EyeNormal<kMode>(d, p, normals, v.bad);
  if (p.local_viewer) {
    const auto e2 = Dot(v.pos, v.pos);
    v.bad = hn::Or(v.bad, OutOfRange(d, e2));
    const Vec3<D> e = Scale(v.pos, InvSqrt<kMode>(d, e2));
    v.to_eye = {hn::Neg(e.x), hn::Neg(e.y), hn::Neg(e.z)};
  }
  return v;
}

// Which side each lane shows. `back` is meaningful only when any_back and
// not all_back (the lanes differ); all_back covers Side::back too.
template <class D>
struct Facing {
  M<D> back;
  bool any_back = false, all_back = false;
};

// Side::facing: back where n . view < 0, view = -pos (local viewer) or +z
// (include/litbake/lighting.h).
template <class D>
HWY_INLINE Facing<D> FaceSides(D d, const PlanOf<D>& p, const EyeVertex<D>& v) {
  const auto zero = hn::Zero(d);
  Facing<D> f{hn::Lt(zero, zero)};
  if (p.side == SideMode::back) {
    f.any_back = f.all_back = true;
  } else if (p.side == SideMode::facing) {
    f.back = p.local_viewer ? hn::Gt(Dot(v.normal, v.pos), zero) : hn::Lt(v.normal.z, zero);
    f.any_back = !hn::AllFalse(d, f.back);
    f.all_back = f.any_back && hn::AllTrue(d, f.back);
  }
  return f;
}

// The normal of the side shown: negated on the back.
template <class D>
HWY_INLINE Vec3<D> SideNormal(const Facing<D>& f, const Vec3<D> n) {
  if (f.all_back) return {hn::Neg(n.x), hn::Neg(n.y), hn::Neg(n.z)};
  if (!f.any_back) return n;
  return {hn::IfThenElse(f.back, hn::Neg(n.x), n.x), hn::IfThenElse(f.back, hn::Neg(n.y), n.y),
          hn::IfThenElse(f.back, hn::Neg(n.z), n.z)};
}

// A material value of the side each lane shows (`front` or `back`).
template <class D>
HWY_INLINE V<D> SideValue(D d, const Facing<D>& f, hn::TFromD<D> front, hn::TFromD<D> back) {
  if (f.all_back) return hn::Set(d, back);
  if (!f.any_back || front == back) return hn::Set(d, front);
  return hn::IfThenElse(f.back, hn::Set(d, back), hn::Set(d, front));
}

// --- light sum -----------------------------------------------------------------

// The light sums of the top of the file, per lane: A (ambient), D (diffuse)
// and S (specular), each an RGB vector.
template <class D>
struct LightSums {
  Vec3<D> ambient, diffuse, specular;
};

// One light as it reaches each lane.
template <class D>
struct LightAtVertex {
  Vec3<D> vp;     // unit VP: from the vertex to the light
  V<D> factor;    // att * spot; 1 where !HasFactor(light)
  // Positional, exact variant: the light's position less the vertex's, its
  // length and 1 / length. Products with VP are taken as products with
  // delta times inv, whose dot products need not wait for the division.
  Vec3<D> delta;
  V<D> dist, inv;
};

// Whether LightDirection sets LightAtVertex::delta, dist and inv.
template <int kMode, typename T>
HWY_INLINE bool HasDelta(const LightPlan<T>& light) {
  return kMode == kExact && !light.directional;
}

// a . VP.
template <int kMode, class D>
HWY_INLINE V<D> DotVp(const LightOf<D>& light, const LightAtVertex<D>& at, const Vec3<D> a) {
  return HasDelta<kMode>(light) ? hn::Mul(Dot(a, at.delta), at.inv) : Dot(a, at.vp);
}

// Whether a light's att * spot can differ from 1 (then the kernel multiplies
// by it): positional and attenuated or spotted. Uniform over the call.
template <typename T>
HWY_INLINE bool HasFactor(const LightPlan<T>& light) {
  return !light.directional && (light.attenuated || light.spot);
}

// x^s with the same s on every lane: square and multiply when s is the
// integer k (PowInt; k = 0: not an integer in [1, 128]), else Pow.
template <int kMode, class D>
HWY_INLINE V<D> PowUniform(D d, V<D> x, unsigned k, V<D> s) {
  if (!k) return Pow<kMode>(d, x, s);
  if (kMode == kFast || sizeof(hn::TFromD<D>) == 8 || k <= kMaxExactPowInt) return PowInt(d, x, k);
  return PowIntWide(d, x, k);
}

// att = 1 / (k0 + k1 dist + k2 dist^2) (OpenGL 2.1 section 2.14.1).
template <int kMode, class D>
HWY_INLINE V<D> Attenuation(D d, const LightOf<D>& light, V<D> dist) {
  using T = hn::TFromD<D>;
  const auto denom = hn::MulAdd(dist, hn::MulAdd(hn::Set(d, light.k2), dist, hn::Set(d, light.k1)), hn::Set(d, light.k0));
  // 1 / denom overflows for a tiny denominator (k2 = 1e-45) and is infinite
  // for denom = 0 (k0 = 0 at dist = 0, undefined in OpenGL): litbake takes the
  // largest finite float, so that a zero colour times the attenuation stays 0
  // instead of becoming NaN.
  return hn::Min(Recip<kMode>(d, denom), hn::Set(d, T(std::numeric_limits<float>::max())));
}

// The spot factor (OpenGL 2.1 section 2.14.1): 0 outside the cone
// (s < cos cutoff), else max(s, 0)^spot_exponent, with
// s = unit(V - P_light) . unit(spot direction) = -(VP . sd). `delta` is the
// unnormalized vertex-to-light vector and d2 its squared length.
template <int kMode, class D>
HWY_INLINE V<D> SpotFactor(D d, const LightOf<D>& light, const LightAtVertex<D>& at, const Vec3<D> delta, V<D> d2) {
  using T = hn::TFromD<D>;
  const Vec3<D> sd = Splat3(d, light.spot_dir);
  const auto s = hn::Neg(DotVp<kMode>(light, at, sd));
  auto inside = hn::Ge(s, hn::Set(d, light.spot_cos_cutoff));
  if constexpr (kMode == kFast) {
    // The approximate rsqrt leaves s off by ~1e-4, enough to put a vertex on
    // the axis of a 0-degree cone (s = 1 = cos 0) outside it. Decide the cone
    // test itself unnormalized and with an exact square root:
    // -(delta . sd) >= cos(cutoff) * |delta|.
    inside = hn::Ge(hn::Neg(Dot(delta, sd)), hn::Mul(hn::Set(d, light.spot_cos_cutoff), hn::Sqrt(d2)));
  }
  V<D> spot = hn::Set(d, T(1));
  if (light.spot_pow)
    spot = PowUniform<kMode>(d, hn::Max(s, hn::Zero(d)), light.spot_int, hn::Set(d, light.spot_exponent));
  return hn::IfThenElseZero(inside, spot);
}

// att * spot of a positional light; `delta` is the unnormalized
// vertex-to-light vector, d2 its squared length and inv = 1 / sqrt(d2). The
// exact variant takes the distance as sqrt(d2) (at.dist), so that the
// attenuation's division does not wait for inv's.
template <int kMode, class D>
HWY_INLINE V<D> AttSpot(D d, const LightOf<D>& light, const LightAtVertex<D>& at, const Vec3<D> delta, V<D> d2,
                        V<D> inv) {
  V<D> att = hn::Set(d, hn::TFromD<D>(1));
  if (light.attenuated) att = Attenuation<kMode>(d, light, HasDelta<kMode>(light) ? at.dist : hn::Mul(d2, inv));
  if (!light.spot) return att;
  const auto spot = SpotFactor<kMode>(d, light, at, delta, d2);
  return light.attenuated ? hn::Mul(att, spot) : spot;
}

// One light at each lane: writes the unit VP to `at.vp` and att * spot to
// `at.factor`, and for a positional light in the exact variant the
// unnormalized vertex-to-light vector `at.delta`, its length `at.dist` and
// 1 / length `at.inv` (for DotVp and NDotH). Adds to `bad` the lanes at the
// light's position (or too near or far to normalize the distance).
template <int kMode, class D>
HWY_INLINE void LightDirection(D d, const LightOf<D>& light, const Vec3<D> pos, LightAtVertex<D>& at, M<D>& bad) {
  using T = hn::TFromD<D>;
  if (light.directional) {
    at.vp = Splat3(d, light.vp);
    at.factor = hn::Set(d, T(1));
    return;
  }
  const Vec3<D> delta{hn::Sub(hn::Set(d, light.pos[0]), pos.x), hn::Sub(hn::Set(d, light.pos[1]), pos.y),
                      hn::Sub(hn::Set(d, light.pos[2]), pos.z)};
  const auto d2 = Dot(delta, delta);
  bad = hn::Or(bad, OutOfRange(d, d2));
  V<D> inv;
  if constexpr (kMode == kExact) {  // InvSqrt's, with the square root kept
    at.delta = delta;
    at.dist = hn::Sqrt(d2);
    inv = at.inv = hn::Div(hn::Set(d, T(1)), at.dist);
  } else {
    inv = InvSqrt<kMode>(d, d2);
  }
  at.vp = Scale(delta, inv);
  at.factor = AttSpot<kMode>(d, light, at, delta, d2, inv);
}

// A += att * spot * a_cli.
template <class D>
HWY_INLINE void AddAmbient(D d, const LightOf<D>& light, const LightAtVertex<D>& at, Vec3<D>& ambient) {
  const Vec3<D> amb = Splat3(d, light.amb);
  if (HasFactor(light)) {
    ambient.x = hn::MulAdd(at.factor, amb.x, ambient.x);
    ambient.y = hn::MulAdd(at.factor, amb.y, ambient.y);
    ambient.z = hn::MulAdd(at.factor, amb.z, ambient.z);
  } else {
    ambient.x = hn::Add(ambient.x, amb.x);
    ambient.y = hn::Add(ambient.y, amb.y);
    ambient.z = hn::Add(ambient.z, amb.z);
  }
}

// The base of the specular power. Where h = unit(VP + to_eye) is a constant
// (a directional light and an infinite viewer), in the fast variant, or for
// an odd shininess: max(n . h, 0). Elsewhere (SquaredHalfVector) its square
// (n . h)^2 for the power (n . h)^s = ((n . h)^2)^(s/2), as
// max(n . h', 0)^2 / (h' . h') with h' a multiple of VP + to_eye: one
// division in place of a square root and a division. For a positional light
// h' = delta + |delta| to_eye (|delta| times VP + to_eye), which needs
// neither VP nor 1 / |delta| and has one rounding less. That is for an even
// integer s, where the square overflows or underflows only where the power
// does too, and for a shininess s >= 1 that is not an integer, with
// GL_NORMALIZE (n . h <= 1: no overflow; a square flushed to 0 below 2^-126
// leaves out a power below 2^-63). Adds to `bad` the lit lanes where VP and
// to_eye cancel, or where h' . h' or (n . h')^2 leave float's range.
template <int kMode, typename T>
HWY_INLINE bool SquaredHalfVector(const Plan<T>& p, const LightPlan<T>& light) {
  if (kMode != kExact || (light.directional && !p.local_viewer)) return false;
  if (p.shininess_int) return p.shininess_int % 2 == 0;
  return p.normalize && std::min(p.mat[0].shininess, p.mat[1].shininess) >= 1;
}

template <int kMode, class D>
HWY_INLINE V<D> NDotH(D d, const PlanOf<D>& p, const LightOf<D>& light, const EyeVertex<D>& v,
                      const LightAtVertex<D>& at, M<D> lit, M<D>& bad) {
  using T = hn::TFromD<D>;
  if (light.directional && !p.local_viewer) return hn::Max(Dot(v.normal, Splat3(d, light.h)), hn::Zero(d));
  if (SquaredHalfVector<kMode>(p, light)) {
    Vec3<D> h;
    if (light.directional) {
      h = {hn::Add(at.vp.x, v.to_eye.x), hn::Add(at.vp.y, v.to_eye.y), hn::Add(at.vp.z, v.to_eye.z)};
    } else {
      h = {hn::MulAdd(at.dist, v.to_eye.x, at.delta.x), hn::MulAdd(at.dist, v.to_eye.y, at.delta.y),
           hn::MulAdd(at.dist, v.to_eye.z, at.delta.z)};
    }
    const auto h2 = Dot(h, h);
    const auto ndoth = hn::Max(Dot(v.normal, h), hn::Zero(d));
    const auto num = hn::Mul(ndoth, ndoth);
    M<D> out = OutOfRange(d, h2);
    if (!p.normalize) out = hn::Or(out, hn::Not(hn::Le(num, hn::Set(d, std::numeric_limits<T>::max()))));
    bad = hn::Or(bad, hn::And(lit, out));
    return hn::Div(num, h2);
  }
  const Vec3<D> vp = at.vp;
  const Vec3<D> h{hn::Add(vp.x, v.to_eye.x), hn::Add(vp.y, v.to_eye.y), hn::Add(vp.z, v.to_eye.z)};
  const auto h2 = Dot(h, h);
  bad = hn::Or(bad, hn::And(lit, hn::Lt(h2, hn::Set(d, std::numeric_limits<T>::min()))));
  return hn::Max(hn::Mul(Dot(v.normal, h), InvSqrt<kMode>(d, h2)), hn::Zero(d));
}

// Where n . VP > 0: D += g (n . VP) d_cli and S += g (n . h)^s_rm s_cli, with
// g = att * spot * visibility (`vis`: this light's row, or null).
template <int kMode, class D>
HWY_INLINE void AddDirect(D d, const PlanOf<D>& p, const LightOf<D>& light, const LightAtVertex<D>& at,
                          const EyeVertex<D>& v, V<D> shininess, const float* HWY_RESTRICT vis, Vec3<D>& diffuse,
                          Vec3<D>& specular, M<D>& bad) {
  using T = hn::TFromD<D>;
  const auto ndotvp = DotVp<kMode>(light, at, v.normal);
  const auto lit = hn::Gt(ndotvp, hn::Zero(d));
  const V<D> w = hn::IfThenElseZero(lit, ndotvp);  // n (.) VP
  V<D> g = at.factor;                              // att * spot * visibility
  bool has_factor = HasFactor(light);
  if (vis) {
    const auto visibility = LoadF(d, vis);
    g = has_factor ? hn::Mul(g, visibility) : visibility;
    has_factor = true;
  }
  if (light.has_dif) {
    const auto wd = has_factor ? hn::Mul(w, g) : w;
    const Vec3<D> dif = Splat3(d, light.dif);
    diffuse.x = hn::MulAdd(wd, dif.x, diffuse.x);
    diffuse.y = hn::MulAdd(wd, dif.y, diffuse.y);
    diffuse.z = hn::MulAdd(wd, dif.z, diffuse.z);
  }
  if (light.has_spec) {
    const auto ndoth = NDotH<kMode>(d, p, light, v, at, lit, bad);
    V<D> sf;
    if (p.shininess_zero)
      sf = hn::Set(d, T(1));
    else if (SquaredHalfVector<kMode>(p, light))  // ndoth is (n . h)^2
      sf = PowUniform<kMode>(d, ndoth, p.shininess_int / 2, hn::Mul(shininess, hn::Set(d, T(0.5))));
    else
      sf = PowUniform<kMode>(d, ndoth, p.shininess_int, shininess);
    sf = hn::IfThenElseZero(lit, sf);  // f_i
    if (has_factor) sf = hn::Mul(sf, g);
    const Vec3<D> spe = Splat3(d, light.spe);
    specular.x = hn::MulAdd(sf, spe.x, specular.x);
    specular.y = hn::MulAdd(sf, spe.y, specular.y);
    specular.z = hn::MulAdd(sf, spe.z, specular.z);
  }
}

// One light's terms, compiled once for directional lights and once for
// positional ones (kDirectional: light.directional, which the compiler may
// then take as known), so that each kind runs its own straight code.
template <int kMode, bool kDirectional, class D>
HWY_INLINE void AddLight(D d, const PlanOf<D>& p, const LightOf<D>& light, const EyeVertex<D>& v, V<D> shininess,
                         const float* HWY_RESTRICT vis, Vec3<D>& ambient, Vec3<D>& diffuse, Vec3<D>& specular,
                         M<D>& bad) {
  if (light.directional != kDirectional) __builtin_unreachable();
  LightAtVertex<D> at;
  LightDirection<kMode>(d, light, v.pos, at, bad);
  if (light.has_amb) AddAmbient(d, light, at, ambient);
  if (!light.has_dif && !light.has_spec) return;
  AddDirect<kMode>(d, p, light, at, v, shininess, vis, diffuse, specular, bad);
}

// Two positional lights, their steps interleaved: the core works on one's
// long chain (square root, divisions, powers) while the other's waits. Two
// positional spotlights at a time are 1.13x one at a time; four spill
// registers and are slower, and directional lights gain nothing from it.
template <int kMode, class D>
HWY_INLINE void AddPositionalPair(D d, const PlanOf<D>& p, const LightOf<D>& la, const LightOf<D>& lb,
                                  const EyeVertex<D>& v, V<D> shininess, const float* HWY_RESTRICT vis_a,
                                  const float* HWY_RESTRICT vis_b, Vec3<D>& ambient, Vec3<D>& diffuse,
                                  Vec3<D>& specular, M<D>& bad) {
  if (la.directional || lb.directional) __builtin_unreachable();
  LightAtVertex<D> a, b;
  LightDirection<kMode>(d, la, v.pos, a, bad);
  LightDirection<kMode>(d, lb, v.pos, b, bad);
  if (la.has_amb) AddAmbient(d, la, a, ambient);
  if (lb.has_amb) AddAmbient(d, lb, b, ambient);
  if (la.has_dif || la.has_spec) AddDirect<kMode>(d, p, la, a, v, shininess, vis_a, diffuse, specular, bad);
  if (lb.has_dif || lb.has_spec) AddDirect<kMode>(d, p, lb, b, v, shininess, vis_b, diffuse, specular, bad);
}

// Light sum stage: A, D and S over the plan's lights, each sum in the
// lights' order. `vis` is the transposed visibility [active light][lane],
// rows vis_row apart. kDirectionalOnly: the plan has no positional light
// (a loop of its own, without the pairs' code: 8 directional lights are
// 1.06x faster for it).
template <int kMode, bool kDirectionalOnly, class D>
HWY_INLINE LightSums<D> LightSum(D d, const PlanOf<D>& p, const EyeVertex<D>& v, V<D> shininess,
                                 const float* HWY_RESTRICT vis, size_t vis_row, M<D>& bad) {
  const auto zero = hn::Zero(d);
  Vec3<D> ambient{zero, zero, zero}, diffuse{zero, zero, zero}, specular{zero, zero, zero};
  if constexpr (kDirectionalOnly) {
    for (size_t li = 0; li < p.lights.size(); ++li)
      AddLight<kMode, true>(d, p, p.lights[li], v, shininess, vis ? vis + li * vis_row : nullptr, ambient, diffuse,
                            specular, bad);
    return {ambient, diffuse, specular};
  }
  for (size_t li = 0; li < p.lights.size(); ++li) {
    const LightOf<D>& light = p.lights[li];
    const float* row = vis ? vis + li * vis_row : nullptr;
    if (li + 1 < p.lights.size() && !light.directional && !p.lights[li + 1].directional) {
      AddPositionalPair<kMode>(d, p, light, p.lights[li + 1], v, shininess, row, vis ? row + vis_row : nullptr,
                               ambient, diffuse, specular, bad);
      ++li;
      continue;
    }
    if (light.directional)
      AddLight<kMode, true>(d, p, light, v, shininess, row, ambient, diffuse, specular, bad);
    else
      AddLight<kMode, false>(d, p, light, v, shininess, row, ambient, diffuse, specular, bad);
  }
  return {ambient, diffuse, specular};
}

// --- colour sum ------------------------------------------------------------------

// The material of the side each lane shows, with GL_COLOR_MATERIAL's colour
// (`colors`, RGBA per vertex, or null) in place of the tracked term(s).
template <class D>
struct MaterialLanes {
  Vec3<D> emission, ambient, diffuse, specular;
  V<D> alpha;  // the diffuse alpha: the output alpha
};

template <class D>
HWY_INLINE MaterialLanes<D> MaterialAt(D d, const PlanOf<D>& p, const Facing<D>& f, const float* HWY_RESTRICT colors) {
  const SidePlan<hn::TFromD<D>>& fm = p.mat[0];
  const SidePlan<hn::TFromD<D>>& bm = p.mat[1];
  auto side3 = [&](const auto* front, const auto* back) -> Vec3<D> {
    return {SideValue(d, f, front[0], back[0]), SideValue(d, f, front[1], back[1]), SideValue(d, f, front[2], back[2])};
  };
  Vec3<D> emission = side3(fm.emission, bm.emission), ambient = side3(fm.ambient, bm.ambient),
          diffuse = side3(fm.diffuse, bm.diffuse), specular = side3(fm.specular, bm.specular);
  V<D> alpha = SideValue(d, f, fm.diffuse[3], bm.diffuse[3]);
  if (colors) {
    Vec3<D> c;
    V<D> ca;
    Load4(d, colors, c.x, c.y, c.z, ca);
    switch (p.color_material) {
      case ColorMaterial::emission: emission = c; break;
      case ColorMaterial::ambient: ambient = c; break;
      case ColorMaterial::diffuse: diffuse = c; alpha = ca; break;
      case ColorMaterial::specular: specular = c; break;
      case ColorMaterial::ambient_and_diffuse:
        ambient = c;
        diffuse = c; alpha = ca;
        break;
      case ColorMaterial::none: break;
    }
  }
  return {emission, ambient, diffuse, specular, alpha};
}

// The colours of each lane, before the final sanitize.
template <class D>
struct ColourLanes {
  Vec3<D> primary;    // e_cm + a_cm ao (a_cs + A) + d_cm D (+ s_cm S without separate specular)
  Vec3<D> secondary;  // s_cm S
  V<D> alpha;
};

// c = e_cm + a_cm * ao * (a_cs + A) + d_cm * D + s_cm * S (with AoMode::full,
// ao * (e_cm + a_cm * (a_cs + A) + d_cm * D) and ao * s_cm * S instead); with
// GL_SEPARATE_SPECULAR_COLOR and no second output, OpenGL's colour sum after
// texturing, clamp(clamp(primary) + clamp(secondary)).
template <class D>
HWY_INLINE ColourLanes<D> ColourSum(D d, const PlanOf<D>& p, const MaterialLanes<D>& m, const LightSums<D>& sums,
                                    const float* HWY_RESTRICT ao) {
  Vec3<D> g{hn::Add(hn::Set(d, p.global_ambient[0]), sums.ambient.x),
            hn::Add(hn::Set(d, p.global_ambient[1]), sums.ambient.y),
            hn::Add(hn::Set(d, p.global_ambient[2]), sums.ambient.z)};
  if (ao && !p.ao_full) g = Scale(g, LoadF(d, ao));
  Vec3<D> c{hn::MulAdd(m.diffuse.x, sums.diffuse.x, hn::MulAdd(m.ambient.x, g.x, m.emission.x)),
            hn::MulAdd(m.diffuse.y, sums.diffuse.y, hn::MulAdd(m.ambient.y, g.y, m.emission.y)),
            hn::MulAdd(m.diffuse.z, sums.diffuse.z, hn::MulAdd(m.ambient.z, g.z, m.emission.z))};
  Vec3<D> s{hn::Mul(m.specular.x, sums.specular.x), hn::Mul(m.specular.y, sums.specular.y),
            hn::Mul(m.specular.z, sums.specular.z)};
  if (ao && p.ao_full) {  // AoMode::full: the whole RGB, before any clamping (lighting.h)
    const V<D> f = LoadF(d, ao);
    c = Scale(c, f);
    s = Scale(s, f);
  }
  const bool cl = p.clamp;
  if (!p.separate) {
    c = {hn::Add(c.x, s.x), hn::Add(c.y, s.y), hn::Add(c.z, s.z)};
  } else if (!p.split) {
    c = {hn::Add(Sanitize(d, c.x, cl), Sanitize(d, s.x, cl)), hn::Add(Sanitize(d, c.y, cl), Sanitize(d, s.y, cl)),
         hn::Add(Sanitize(d, c.z, cl), Sanitize(d, s.z, cl))};
  }
  return {c, s, m.alpha};
}

// Sanitizes and stores: RGBA to `out`; to `out2` (if given) the secondary
// colour with separate specular, else zeros.
template <class D>
HWY_INLINE void StoreColours(D d, const PlanOf<D>& p, const ColourLanes<D>& c, float* HWY_RESTRICT out,
                             float* HWY_RESTRICT out2) {
  const bool cl = p.clamp;
  Store4(d, Sanitize(d, c.primary.x, cl), Sanitize(d, c.primary.y, cl), Sanitize(d, c.primary.z, cl),
         Sanitize(d, c.alpha, cl), out);
  if (!out2) return;
  const auto zero = hn::Zero(d);
  if (p.separate) {
    Store4(d, Sanitize(d, c.secondary.x, cl), Sanitize(d, c.secondary.y, cl), Sanitize(d, c.secondary.z, cl), zero,
           out2);
  } else {
    Store4(d, zero, zero, zero, zero, out2);
  }
}

// Shades one vector of vertices; returns the lanes to hand to the scalar
// kernel. `vis` is the transposed visibility [active light][lane].
template <int kMode, bool kDirectionalOnly, class D>
HWY_INLINE M<D> ShadeVector(D d, const PlanOf<D>& p, const float* HWY_RESTRICT positions,
                            const float* HWY_RESTRICT normals, const float* HWY_RESTRICT colors,
                            const float* HWY_RESTRICT ao, const float* HWY_RESTRICT vis, size_t vis_row,
                            float* HWY_RESTRICT out, float* HWY_RESTRICT out2) {
  EyeVertex<D> v = ToEyeSpace<kMode>(d, p, positions, normals);
  const Facing<D> facing = FaceSides(d, p, v);
  v.normal = SideNormal(facing, v.normal);
  const V<D> shininess = p.shininess_zero ? hn::Set(d, hn::TFromD<D>(1))
                                          : SideValue(d, facing, p.mat[0].shininess, p.mat[1].shininess);
  M<D> bad = v.bad;
  const LightSums<D> sums = LightSum<kMode, kDirectionalOnly>(d, p, v, shininess, vis, vis_row, bad);
  const MaterialLanes<D> m = MaterialAt(d, p, facing, colors);
  StoreColours(d, p, ColourSum(d, p, m, sums, ao), out, out2);
  return bad;
}

template <int kMode, bool kDirectionalOnly, typename T>
HWY_NOINLINE void ShadeRangeOf(const Plan<T>& p, size_t begin, size_t end, std::vector<size_t>& fallback) {
  const hn::ScalableTag<T> d;
  const size_t lanes = hn::Lanes(d);
  constexpr size_t kMax = HWY_MAX_BYTES / sizeof(T);
  const size_t nl = p.lights.size();
  const bool need_pos = p.local_viewer || !kDirectionalOnly;
  const bool need_nrm = p.needs_normals && p.normals;
  HWY_ALIGN float tp[3 * kMax], tn[3 * kMax], tc[4 * kMax], tao[kMax], to[4 * kMax], to2[4 * kMax];
  std::vector<float> visbuf(p.visibility ? nl * lanes : 0);
  for (size_t i = begin; i < end; i += lanes) {
    const size_t n = std::min(lanes, end - i);
    const float* positions = need_pos ? p.positions + 3 * i : nullptr;
    const float* normals = need_nrm ? p.normals + 3 * i : nullptr;
    const float* colors = p.colors ? p.colors + 4 * i : nullptr;
    const float* ao = p.ao ? p.ao + i : nullptr;
    float* o = p.out + 4 * i;
    float* o2 = p.out_secondary ? p.out_secondary + 4 * i : nullptr;
    if (n < lanes) {
      // Tail: pad with copies of the tail's first vertex, shade, copy back.
      for (size_t j = 0; j < lanes; ++j) {
        const size_t src = i + (j < n ? j : 0);
        if (positions) std::memcpy(tp + 3 * j, p.positions + 3 * src, 3 * sizeof(float));
        if (normals) std::memcpy(tn + 3 * j, p.normals + 3 * src, 3 * sizeof(float));
        if (colors) std::memcpy(tc + 4 * j, p.colors + 4 * src, 4 * sizeof(float));
        if (ao) tao[j] = p.ao[src];
      }
      if (positions) positions = tp;
      if (normals) normals = tn;
      if (colors) colors = tc;
      if (ao) ao = tao;
      o = to;
      if (o2) o2 = to2;
    }
    if (p.visibility) {
      for (size_t k = 0; k < nl; ++k) {
        const std::uint32_t col = p.lights[k].index;
        for (size_t j = 0; j < lanes; ++j)
          visbuf[k * lanes + j] = p.visibility[(i + (j < n ? j : 0)) * p.vis_stride + col];
      }
    }
    const float* vis = p.visibility ? visbuf.data() : nullptr;
    const M<decltype(d)> bad =
        ShadeVector<kMode, kDirectionalOnly>(d, p, positions, normals, colors, ao, vis, lanes, o, o2);
    if (n < lanes) {
      std::memcpy(p.out + 4 * i, to, 4 * n * sizeof(float));
      if (o2) std::memcpy(p.out_secondary + 4 * i, to2, 4 * n * sizeof(float));
    }
    if (HWY_UNLIKELY(!hn::AllFalse(d, bad))) {
      uint8_t bits[(kMax + 7) / 8 + 8] = {};
      hn::StoreMaskBits(d, bad, bits);
      for (size_t j = 0; j < n; ++j)
        if (bits[j / 8] >> (j % 8) & 1) fallback.push_back(i + j);
    }
  }
}

// Shades [begin, end): a function of its own for plans whose lights are all
// directional, so that each loop is compiled and laid out for its lights.
template <int kMode, typename T>
void ShadeRange(const Plan<T>& p, size_t begin, size_t end, std::vector<size_t>& fallback) {
  bool any_positional = false;
  for (const LightPlan<T>& light : p.lights) any_positional = any_positional || !light.directional;
  if (any_positional)
    ShadeRangeOf<kMode, false>(p, begin, end, fallback);
  else
    ShadeRangeOf<kMode, true>(p, begin, end, fallback);
}

void ShadeExactFloat(const Plan<float>& p, size_t begin, size_t end, std::vector<size_t>& fb) {
  ShadeRange<kExact>(p, begin, end, fb);
}
void ShadeFastFloat(const Plan<float>& p, size_t begin, size_t end, std::vector<size_t>& fb) {
  ShadeRange<kFast>(p, begin, end, fb);
}
void ShadeDouble(const Plan<double>& p, size_t begin, size_t end, std::vector<size_t>& fb) {
  ShadeRange<kExact>(p, begin, end, fb);
}
const char* TargetName() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace detail
}  // namespace litbake
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace litbake::detail {

HWY_EXPORT(ShadeExactFloat);
HWY_EXPORT(ShadeFastFloat);
HWY_EXPORT(ShadeDouble);
HWY_EXPORT(TargetName);

void simd_shade_exact(const Plan<float>& p, std::size_t begin, std::size_t end, std::vector<std::size_t>& fb) {
  HWY_DYNAMIC_DISPATCH(ShadeExactFloat)(p, begin, end, fb);
}
void simd_shade_fast(const Plan<float>& p, std::size_t begin, std::size_t end, std::vector<std::size_t>& fb) {
  HWY_DYNAMIC_DISPATCH(ShadeFastFloat)(p, begin, end, fb);
}
void simd_shade_double(const Plan<double>& p, std::size_t begin, std::size_t end, std::vector<std::size_t>& fb) {
  HWY_DYNAMIC_DISPATCH(ShadeDouble)(p, begin, end, fb);
}
const char* simd_target_name() { return HWY_DYNAMIC_DISPATCH(TargetName)(); }

namespace {
int64_t g_forced_target = 0;  // 0: the best supported target
}  // namespace

std::vector<std::string> simd_targets() {
  hwy::SetSupportedTargetsForTest(0);
  std::vector<std::string> names;
  for (int64_t t : hwy::SupportedAndGeneratedTargets()) names.push_back(hwy::TargetName(t));
  hwy::SetSupportedTargetsForTest(g_forced_target);
  return names;
}

bool set_simd_target(const std::string& name) {
  int64_t found = 0;
  hwy::SetSupportedTargetsForTest(0);
  for (int64_t t : hwy::SupportedAndGeneratedTargets())
    if (name == hwy::TargetName(t)) found = t;
  if (!name.empty() && found == 0) {
    hwy::SetSupportedTargetsForTest(g_forced_target);
    return false;
  }
  g_forced_target = found;
  hwy::SetSupportedTargetsForTest(g_forced_target);
  return true;
}

}  // namespace litbake::detail
#endif  // HWY_ONCE
