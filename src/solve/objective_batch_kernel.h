// The batched objective kernel itself (solve/objective_batch.h), included by
// exactly two translation units: objective_batch_portable.cc (project flags)
// and objective_batch_avx2.cc (-mavx2). The lanes are GCC/Clang generic
// vectors (no intrinsics): each build lowers them to its own instructions; no Eigen here on purpose: Eigen's
// templates instantiated under two instruction sets would be merged by the
// linker (one COMDAT copy for both), and AVX2 code could then run on a
// machine without it. Everything here has internal linkage.
#pragma once

#include <cstddef>

namespace railstab::objective_batch {

inline constexpr int kLanes = 4;

// Plain data for one batch of kLanes candidates.
struct KernelInput {
  int n = 0;                      // plant states: 12, 16 or 18
  std::size_t steps = 0;          // N: samples k = 0..N
  std::size_t settle = 0;         // statistics from this sample on
  const double* phi = nullptr;    // n x n, row-major
  const double* g_new = nullptr;  // n x 2, row-major
  const double* g_old = nullptr;  // n x 2, row-major; null without a split
  const double* forcing = nullptr;  // steps x n
  int frame_lateral = 4, frame_yaw = 5;
  double alloc[2][2] = {};        // [F_front; F_rear] = alloc [F_y; M]
  int delay_whole = 0;            // d
  double T = 0;
  // Per lane: the two PID channels (0 lateral, 1 yaw).
  double kp[2][kLanes] = {}, ki[2][kLanes] = {}, kd[2][kLanes] = {};
  double error_gain[2][kLanes] = {};
  double tf[kLanes] = {};
  double* ring = nullptr;         // workspace: (d + 2) x 2 x kLanes doubles
};

// out[b] = {y_s, phi_s} of lane b.
void KernelPortable(const KernelInput& in, double (*out)[2]);
void KernelAvx2(const KernelInput& in, double (*out)[2]);

}  // namespace railstab::objective_batch

#ifdef RAILSTAB_OBJECTIVE_KERNEL_BODY

#include <cmath>

namespace railstab::objective_batch {
namespace {

constexpr int B = kLanes;

// One value per lane: GCC/Clang's generic vector type, which each build
// lowers to its own instructions (two SSE2 halves, or one AVX2 register).
using Lane = double __attribute__((vector_size(B * sizeof(double))));

// Welford's running mean and variance, lane-wise, as MeanVariance of
// solve/simulation_loop.cc.
struct LaneStats {
  Lane mean{}, m2{};
  void Add(const Lane& x, double count) {
    const Lane d = x - mean;
    mean += d / count;
    m2 += d * (x - mean);
  }
};

template <int N, bool Split>
void Run(const KernelInput& in, double (*out)[2]) {
  Lane q[N] = {};
  Lane qn[N];
  const double T = in.T;
  // The PID channels, lane-wise (control/pid_channel.h).
  Lane kp[2], ki[2], kd[2], gain[2];
  for (int c = 0; c < 2; ++c) {
    for (int b = 0; b < B; ++b) {
      kp[c][b] = in.kp[c][b];
      ki[c][b] = in.ki[c][b];
      kd[c][b] = in.kd[c][b];
      gain[c][b] = in.error_gain[c][b];
    }
  }
  Lane tf, recip;  // T_f and 1 / (T_f + T)
  for (int b = 0; b < B; ++b) {
    tf[b] = in.tf[b];
    recip[b] = 1 / (in.tf[b] + T);
  }
  Lane integral[2] = {}, derivative[2] = {}, previous[2] = {};
  const std::size_t d = static_cast<std::size_t>(in.delay_whole);
  const std::size_t size = d + 2;
  Lane* ring = reinterpret_cast<Lane*>(in.ring);  // [slot][actuator]
  for (std::size_t s = 0; s < 2 * size; ++s) ring[s] = Lane{};
  const Lane zero[2] = {};
  LaneStats yf, psif;
  std::size_t counted = 0;
  const double* phi = in.phi;
  const double* gn = in.g_new;
  const double* go = in.g_old;

  for (std::size_t k = 0;; ++k) {
    // Measure, PID, allocation into the delay line.
    const Lane meas[2] = {q[in.frame_lateral], q[in.frame_yaw]};
    Lane force[2];
    for (int c = 0; c < 2; ++c) {
      const Lane e = gain[c] * meas[c];
      if (k == 0) {
        integral[c] = T * e;
        derivative[c] = Lane{};
      } else {
        integral[c] += T * e;
        derivative[c] = (tf * derivative[c] + e - previous[c]) * recip;
      }
      previous[c] = e;
      force[c] = kp[c] * e + ki[c] * integral[c] + kd[c] * derivative[c];
    }
    Lane* slot = ring + 2 * (k % size);
    for (int r = 0; r < 2; ++r) slot[r] = in.alloc[r][0] * force[0] + in.alloc[r][1] * force[1];
    // Statistics of sample k.
    if (k >= in.settle) {
      ++counted;
      const double count = static_cast<double>(counted);
      yf.Add(meas[0], count);
      psif.Add(meas[1], count);
    }
    if (k == in.steps) break;
    // The commands acting in [t_k, t_{k+1}) and the exact step.
    const Lane* newer = k >= d ? ring + 2 * ((k - d) % size) : zero;
    const Lane* older = k >= d + 1 ? ring + 2 * ((k - d - 1) % size) : zero;
    const double* f = in.forcing + k * N;
    for (int i = 0; i < N; ++i) {
      const double* row = phi + i * N;
      Lane acc = f[i] + gn[2 * i] * newer[0] + gn[2 * i + 1] * newer[1];
      if constexpr (Split) acc += go[2 * i] * older[0] + go[2 * i + 1] * older[1];
      for (int j = 0; j < N; ++j) acc += row[j] * q[j];
      qn[i] = acc;
    }
    for (int i = 0; i < N; ++i) q[i] = qn[i];
  }
  for (int b = 0; b < B; ++b) {
    if (counted == 0) {
      out[b][0] = out[b][1] = 0;
      continue;
    }
    const double n = static_cast<double>(counted);
    out[b][0] = yf.mean[b] + 3 * std::sqrt(yf.m2[b] / n);
    out[b][1] = psif.mean[b] + 3 * std::sqrt(psif.m2[b] / n);
  }
}

template <bool Split>
void RunN(const KernelInput& in, double (*out)[2]) {
  switch (in.n) {
    case 12: return Run<12, Split>(in, out);
    case 16: return Run<16, Split>(in, out);
    case 18: return Run<18, Split>(in, out);
    default: return;  // the caller checked the size
  }
}

void Dispatch(const KernelInput& in, double (*out)[2]) {
  if (in.g_old != nullptr) {
    RunN<true>(in, out);
  } else {
    RunN<false>(in, out);
  }
}

}  // namespace
}  // namespace railstab::objective_batch

#endif  // RAILSTAB_OBJECTIVE_KERNEL_BODY
