// The grid pass of StabilityScreen::Check for four candidates at once, one
// per SIMD lane (optimise/stability_screen.h, CheckBatch), built twice as
// optimise/spectral_kernel.h is: screen_kernel_portable.cc (project flags,
// -O3) and screen_kernel_avx2.cc (-mavx2), chosen at run time. GCC/Clang
// generic vectors, no Eigen, internal linkage; no contraction, so both builds
// give the same bits, and those of the scalar Check: each lane computes the
// wound function at the grid points with the operations of
// StabilityScreen::Wound (std::complex's real-complex operators and
// core/complex_product.h's Mul written out, in the same order).
//
// Per lane it counts the quadrant steps of the closed contour as Check does:
// the upper half forwards, the crossing at z = -1, the mirror image
// backwards. A grid step that turns by 60 degrees or more (Check bisects it)
// adds nothing here and is listed in `dirty`; the caller bisects it as Check
// does and adds its steps (the count is a sum over grid steps). `usable` is
// false when a point lies at the origin or is NaN, the crossing turns too far
// or more than kMaxDirty steps need bisecting: the caller then runs Check for
// that lane. Either way the batched verdict is the scalar one.
#pragma once

#include <cstddef>
#include <cstdint>

namespace railstab::screen_kernel {

inline constexpr int kLanes = 4;

// The grid as structure of arrays, `points` entries each.
enum Field {
  kTrRe, kTrIm, kDetRe, kDetIm,      // trace and determinant of M
  kM11Re, kM11Im, kM22Re, kM22Im,    // its diagonal (separate gains)
  kWRe, kWIm, kW2Re, kW2Im,          // w = (z-1)/z and w^2
  kIntRe, kIntIm, kDerRe, kDerIm,    // the PID's integral and derivative terms
  kWDerRe, kWDerIm,                  // w times the derivative term
  kFields
};

struct Input {
  const double* field[kFields] = {};
  std::size_t points = 0;  // >= 1; point 0 is theta = 0
  double sample_time = 0;
  // The same for every lane (the caller groups candidates by them):
  bool shared = true;          // lateral and yaw gains equal: only lateral is read
  bool weighted_lat = false;   // w1 of Wound: ki_lat != 0 and IDEAL actuators
  bool weighted_yaw = false;   // w2 (separate gains only)
  bool start_at_one = false;   // the path starts at G = 1 (INERTIAL, z(0) = 1)
  double kp[2][kLanes] = {}, ki[2][kLanes] = {}, kd[2][kLanes] = {};  // lateral, yaw
};

inline constexpr int kMaxDirty = 32;

struct Output {
  std::int64_t steps[kLanes] = {};  // quadrant steps of the clean grid steps and the crossing
  bool usable[kLanes] = {};
  int dirty_count[kLanes] = {};
  std::uint32_t dirty[kLanes][kMaxDirty];  // i: the grid step from point i - 1 to i
};

void CountPortable(const Input& in, Output& out);
void CountAvx2(const Input& in, Output& out);

}  // namespace railstab::screen_kernel

#ifdef RAILSTAB_SCREEN_KERNEL_BODY

#include <cstring>

// As in spectral_kernel.h: internal helpers taking vectors by value.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace railstab::screen_kernel {
namespace {

using Lane = double __attribute__((vector_size(kLanes * sizeof(double))));
using Mask = std::int64_t __attribute__((vector_size(kLanes * sizeof(std::int64_t))));

#define RAILSTAB_INLINE inline __attribute__((always_inline))

RAILSTAB_INLINE Lane Broadcast(double v) { return Lane{v, v, v, v}; }  // keeps a -0.0
static_assert(kLanes == 4);
RAILSTAB_INLINE Lane Load(const double* p) {
  Lane v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

struct C {
  Lane re, im;
};
// core/complex_product.h's Mul.
RAILSTAB_INLINE C Mul(const C& a, const C& b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
RAILSTAB_INLINE Lane Norm(const C& a) { return a.re * a.re + a.im * a.im; }

// stability_screen.cc's SmallTurn, lane-wise: all ones where it holds.
RAILSTAB_INLINE Mask SmallTurn(const C& a, const C& b) {
  const Lane dot = a.re * b.re + a.im * b.im;
  return (dot > 0) & (dot * dot > (0.25 * Norm(a)) * Norm(b));
}

// stability_screen.cc's Quadrant: 0..3, and `valid` all ones where the
// point is not the origin (or NaN, which no quadrant holds).
RAILSTAB_INLINE Mask Quadrant(const Lane& re, const Lane& im, Mask& valid) {
  const Mask q0 = (re > 0) & (im >= 0);
  const Mask q1 = (re <= 0) & (im > 0);
  const Mask q2 = (re < 0) & (im <= 0);
  const Mask q3 = (re >= 0) & (im < 0);
  valid &= q0 | q1 | q2 | q3;
  return (q1 & 1) | (q2 & 2) | (q3 & 3);
}

// The step from quadrant a to b: +1, -1 or 0 (as Check's `step`).
RAILSTAB_INLINE Mask Step(const Mask& a, const Mask& b) {
  const Mask d = (b - a) & 3;
  return (d == 3) - (d == 1);  // masks are -1 where true
}

struct Gains {
  Lane kp, ki, kd, kiT;  // kiT = ki * T
};

// DiscretePidTerms::Response and WeightedResponse with std::complex's
// real-complex operators: double * complex scales both parts, complex +
// double adds to the real part only.
RAILSTAB_INLINE C Pid(const double* const* f, std::size_t i, const Gains& g, bool weighted) {
  if (weighted) {
    // kp * w + kd * wd + ki * T
    const Lane wre = Broadcast(f[kWRe][i]), wim = Broadcast(f[kWIm][i]);
    const Lane dre = Broadcast(f[kWDerRe][i]), dim = Broadcast(f[kWDerIm][i]);
    return {(wre * g.kp + dre * g.kd) + g.kiT, wim * g.kp + dim * g.kd};
  }
  // kp + ki * I + kd * D
  const Lane ire = Broadcast(f[kIntRe][i]), iim = Broadcast(f[kIntIm][i]);
  const Lane dre = Broadcast(f[kDerRe][i]), dim = Broadcast(f[kDerIm][i]);
  return {(ire * g.ki + g.kp) + dre * g.kd, iim * g.ki + dim * g.kd};
}

// StabilityScreen::Wound at grid point i.
template <bool kShared, bool kW1, bool kW2>
RAILSTAB_INLINE C Wound(const double* const* f, std::size_t i, const Gains& lat, const Gains& yaw) {
  auto at = [&](int field) { return Broadcast(f[field][i]); };
  const C d1 = Pid(f, i, lat, kW1);
  const C det{at(kDetRe), at(kDetIm)};
  if constexpr (kShared) {
    const C tr{at(kTrRe), at(kTrIm)};
    const C dtr = Mul(d1, tr);
    const C quad = Mul(Mul(d1, d1), det);
    if constexpr (kW1) {
      const C w{at(kWRe), at(kWIm)};
      const C wdtr = Mul(w, dtr);
      return {(at(kW2Re) - wdtr.re) + quad.re, (at(kW2Im) - wdtr.im) + quad.im};
    } else {
      // 1.0 - dtr is -dtr, then += 1.0 on the real part.
      return {(-dtr.re + 1.0) + quad.re, -dtr.im + quad.im};
    }
  } else {
    const C d2 = Pid(f, i, yaw, kW2);
    const C w{at(kWRe), at(kWIm)};
    const C m11{at(kM11Re), at(kM11Im)}, m22{at(kM22Re), at(kM22Im)};
    C ww;
    if constexpr (kW1 && kW2) {
      ww = {at(kW2Re), at(kW2Im)};
    } else if constexpr (kW1 || kW2) {
      ww = w;
    } else {
      ww = {Broadcast(1.0), Broadcast(0.0)};
    }
    C a = Mul(d1, m11);
    if constexpr (kW2) a = Mul(w, a);
    C b = Mul(d2, m22);
    if constexpr (kW1) b = Mul(w, b);
    const C c = Mul(Mul(d1, d2), det);
    return {((ww.re - a.re) - b.re) + c.re, ((ww.im - a.im) - b.im) + c.im};
  }
}

template <bool kShared, bool kW1, bool kW2>
void CountT(const Input& in, Output& out) {
  const double* const* f = in.field;
  Gains gain[2];
  for (int c = 0; c < 2; ++c) {
    const Lane ki = Load(in.ki[c]);
    gain[c] = {Load(in.kp[c]), ki, Load(in.kd[c]), ki * in.sample_time};
  }
  // Point 0: G real (or 1), as Check's start.
  C prev;
  if (in.start_at_one) {
    prev = {Broadcast(1.0), Broadcast(0.0)};
  } else {
    prev = {Wound<kShared, kW1, kW2>(f, 0, gain[0], gain[1]).re, Broadcast(0.0)};
  }
  Mask valid = ~Mask{};
  Mask overflow{};
  Mask steps{};
  for (int k = 0; k < kLanes; ++k) out.dirty_count[k] = 0;
  Mask qf_prev = Quadrant(prev.re, prev.im, valid);   // forward path
  Mask qm_prev = Quadrant(prev.re, -prev.im, valid);  // its mirror image
  for (std::size_t i = 1; i < in.points; ++i) {
    const C g = Wound<kShared, kW1, kW2>(f, i, gain[0], gain[1]);
    const Mask small = SmallTurn(prev, g);
    const Mask qf = Quadrant(g.re, g.im, valid);
    const Mask qm = Quadrant(g.re, -g.im, valid);
    // step(prev, g), and step(conj(g), conj(prev)) of the mirror image walked
    // backwards; a step to be bisected adds nothing here.
    steps += (Step(qf_prev, qf) + Step(qm, qm_prev)) & small;
    if (!(small[0] & small[1] & small[2] & small[3])) {
      for (int k = 0; k < kLanes; ++k) {
        if (small[k]) continue;
        if (out.dirty_count[k] < kMaxDirty) {
          out.dirty[k][out.dirty_count[k]++] = static_cast<std::uint32_t>(i);
        } else {
          overflow[k] = -1;
        }
      }
      // Every lane will be redone by the scalar Check: stop here.
      const Mask lost = overflow | ~valid;
      if (lost[0] & lost[1] & lost[2] & lost[3]) break;
    }
    prev = g;
    qf_prev = qf;
    qm_prev = qm;
  }
  // Across z = -1: from the last point to its mirror image.
  const Mask usable = SmallTurn(prev, C{prev.re, -prev.im}) & valid & ~overflow;
  steps += Step(qf_prev, qm_prev);
  for (int k = 0; k < kLanes; ++k) {
    out.steps[k] = steps[k];
    out.usable[k] = usable[k] != 0;
  }
}

void Count(const Input& in, Output& out) {
  if (in.shared) {
    if (in.weighted_lat) return CountT<true, true, true>(in, out);
    return CountT<true, false, false>(in, out);
  }
  if (in.weighted_lat && in.weighted_yaw) return CountT<false, true, true>(in, out);
  if (in.weighted_lat) return CountT<false, true, false>(in, out);
  if (in.weighted_yaw) return CountT<false, false, true>(in, out);
  return CountT<false, false, false>(in, out);
}

}  // namespace
}  // namespace railstab::screen_kernel

#undef RAILSTAB_INLINE

#endif  // RAILSTAB_SCREEN_KERNEL_BODY
