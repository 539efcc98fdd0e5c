// The per-candidate sum of SpectralObjectives::Evaluate over its frequency
// grid, four grid points at a time (optimise/spectral_objectives.h), built
// twice as solve/objective_batch_kernel.h is: spectral_kernel_portable.cc
// (project flags) and spectral_kernel_avx2.cc (-mavx2), chosen at run time.
// GCC/Clang generic vectors, no Eigen, internal linkage; no contraction, so
// both builds give the same bits.
#pragma once

#include <cstddef>

namespace railstab::spectral_kernel {

inline constexpr int kLanes = 4;

// The grid as structure of arrays, `points` a multiple of kLanes (padding
// points have weight 0 and zero responses: they add exactly 0).
enum Field {
  kIntegralRe, kIntegralIm, kDerivativeRe, kDerivativeIm,
  kYt0Re, kYt0Im, kYt1Re, kYt1Im,
  kQ00Re, kQ00Im, kQ01Re, kQ01Im, kQ10Re, kQ10Im, kQ11Re, kQ11Im,
  kWeight, kFields
};

struct Input {
  const double* field[kFields] = {};
  std::size_t points = 0;
  double kp[2] = {}, ki[2] = {}, kd[2] = {};  // lateral, yaw
};

// {sum of the weighted |y_f|^2, of |psi_f|^2}.
void SumPortable(const Input& in, double out[2]);
void SumAvx2(const Input& in, double out[2]);

}  // namespace railstab::spectral_kernel

#ifdef RAILSTAB_SPECTRAL_KERNEL_BODY

#include <cstring>

// The helpers below take and return vectors by value: internal and inlined,
// so the portable build's note on the AVX calling convention does not apply
// (to the end of the including file, which is only this kernel).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace railstab::spectral_kernel {
namespace {

using Lane = double __attribute__((vector_size(kLanes * sizeof(double))));

Lane Load(const double* p) {
  Lane v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The operations of core/complex_product.h's Mul, std::norm and
// DiscretePidTerms::Response, lane-wise, in the same order.
struct C {
  Lane re, im;
};
inline C Mul(const C& a, const C& b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
inline Lane Norm(const C& a) { return a.re * a.re + a.im * a.im; }

void Sum(const Input& in, double out[2]) {
  const double* const* f = in.field;
  Lane vy{}, vp{};
  for (std::size_t i = 0; i < in.points; i += kLanes) {
    auto at = [&](int field) { return Load(f[field] + i); };
    const C integral{at(kIntegralRe), at(kIntegralIm)};
    const C derivative{at(kDerivativeRe), at(kDerivativeIm)};
    C k[2];
    for (int c = 0; c < 2; ++c) {
      // kp + ki I + kd D
      k[c] = {(in.kp[c] + in.ki[c] * integral.re) + in.kd[c] * derivative.re,
              in.ki[c] * integral.im + in.kd[c] * derivative.im};
    }
    const C q00{at(kQ00Re), at(kQ00Im)}, q01{at(kQ01Re), at(kQ01Im)};
    const C q10{at(kQ10Re), at(kQ10Im)}, q11{at(kQ11Re), at(kQ11Im)};
    const C yt0{at(kYt0Re), at(kYt0Im)}, yt1{at(kYt1Re), at(kYt1Im)};
    C n00 = Mul(q00, k[0]);
    n00.re = 1.0 + n00.re;
    const C n01 = Mul(q01, k[1]);
    const C n10 = Mul(q10, k[0]);
    C n11 = Mul(q11, k[1]);
    n11.re = 1.0 + n11.re;
    const C a = Mul(n00, n11), b = Mul(n01, n10);
    const C det{a.re - b.re, a.im - b.im};
    const Lane inv = at(kWeight) / Norm(det);
    const C y0 = Mul(n11, yt0), y1 = Mul(n01, yt1);
    const C p0 = Mul(n00, yt1), p1 = Mul(n10, yt0);
    vy += inv * Norm(C{y0.re - y1.re, y0.im - y1.im});
    vp += inv * Norm(C{p0.re - p1.re, p0.im - p1.im});
  }
  out[0] = (vy[0] + vy[1]) + (vy[2] + vy[3]);
  out[1] = (vp[0] + vp[1]) + (vp[2] + vp[3]);
}

}  // namespace
}  // namespace railstab::spectral_kernel

#endif  // RAILSTAB_SPECTRAL_KERNEL_BODY
