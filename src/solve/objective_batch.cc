#include "solve/objective_batch.h"

#include <algorithm>
#include <cstdint>
#include <vector>

#include <fmt/format.h>

#include "control/allocation.h"
#include "control/sampled_controller.h"
#include "core/errors.h"
#include "solve/continuous_plant.h"
#include "solve/objective_batch_kernel.h"

namespace railstab {

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

bool CpuHasAvx2() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
#else
  return false;
#endif
}

}  // namespace

TrackForcing MakeTrackForcing(const DiscretePlant& d, const std::vector<double>& e1,
                              const std::vector<double>& e2, std::size_t steps) {
  if (e1.size() < steps + 1 || e2.size() < steps + 1) {
    throw InvalidArgument(fmt::format("track forcing: {} steps need {} track samples, got {}",
                                      steps, steps + 1, std::min(e1.size(), e2.size())));
  }
  TrackForcing t;
  t.n = static_cast<int>(d.Phi.rows());
  t.steps = steps;
  t.r.resize(static_cast<std::size_t>(t.n) * steps);
  Eigen::Matrix<double, Eigen::Dynamic, 4> H(t.n, 4);
  H << d.H0, d.H1;
  for (std::size_t k = 0; k < steps; ++k) {
    const Eigen::Vector4d e(e1[k], e2[k], e1[k + 1], e2[k + 1]);
    Eigen::Map<Eigen::VectorXd>(t.r.data() + k * static_cast<std::size_t>(t.n), t.n).noalias() =
        H * e;
  }
  return t;
}

bool BatchIsaAvailable(BatchIsa isa) { return isa != BatchIsa::kAvx2 || CpuHasAvx2(); }

BatchIsa BatchIsaSelected() { return CpuHasAvx2() ? BatchIsa::kAvx2 : BatchIsa::kPortable; }

void RunObjectiveBatch(const ObjectiveBatchSetup& s, std::span<const ControllerConfig> controllers,
                       std::span<std::array<double, 2>> out, BatchIsa isa) {
  using objective_batch::KernelInput;
  using objective_batch::kLanes;
  static_assert(kLanes == kObjectiveBatchLanes);
  if (out.size() != controllers.size()) {
    throw InvalidArgument("objective batch: one output per controller");
  }
  if (controllers.empty()) return;
  const DiscretePlant& d = *s.discrete;
  const int n = static_cast<int>(d.Phi.rows());
  if (n != 12 && n != 16 && n != 18) {
    throw NumericalError(fmt::format("no batched loop for a plant of {} states", n));
  }
  if (s.track->n != n) throw InvalidArgument("objective batch: track forcing of another plant");
  if (isa == BatchIsa::kAuto) isa = BatchIsaSelected();
  if (!BatchIsaAvailable(isa)) throw InvalidArgument("objective batch: AVX2 not on this CPU");

  const RowMajor phi = d.Phi;
  const RowMajor g_new = d.G_new;
  const RowMajor g_old = d.G_old;
  const Eigen::Matrix2d alloc = AllocationMatrix(s.lever_arm);
  KernelInput in;
  in.n = n;
  in.steps = s.track->steps;
  in.settle = s.settle_index;
  in.phi = phi.data();
  in.g_new = g_new.data();
  in.g_old = d.split() ? g_old.data() : nullptr;
  in.forcing = s.track->r.data();
  in.frame_lateral = ContinuousPlant::kFrameLateral;
  in.frame_yaw = ContinuousPlant::kFrameYaw;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) in.alloc[r][c] = alloc(r, c);
  }
  in.delay_whole = d.delay.whole;
  in.T = d.T;
  std::vector<double> ring(static_cast<std::size_t>(d.delay.whole + 2) * 2 * kLanes + 4);
  // 32-byte aligned start inside the buffer.
  double* aligned = ring.data();
  while (reinterpret_cast<std::uintptr_t>(aligned) % 32 != 0) ++aligned;
  in.ring = aligned;

  for (std::size_t first = 0; first < controllers.size(); first += kLanes) {
    const std::size_t count = std::min<std::size_t>(kLanes, controllers.size() - first);
    for (int b = 0; b < kLanes; ++b) {
      // Unused lanes repeat the last candidate; their results are dropped.
      const ControllerConfig& c = controllers[first + std::min<std::size_t>(b, count - 1)];
      if (SplitDelay(c.delay, d.T).whole != d.delay.whole ||
          SplitDelay(c.delay, d.T).remainder != d.delay.remainder) {
        throw InvalidArgument(fmt::format(
            "objective batch: controller delay {} s is not the discretisation's", c.delay));
      }
      const SampledController sc(c, d.T);
      const PidGains* g[2] = {&sc.lateral(), &sc.yaw()};
      for (int ch = 0; ch < 2; ++ch) {
        in.kp[ch][b] = g[ch]->kp;
        in.ki[ch][b] = g[ch]->ki;
        in.kd[ch][b] = g[ch]->kd;
        in.error_gain[ch][b] = sc.error_gain()(ch);
      }
      in.tf[b] = sc.filter_time();
    }
    double result[kLanes][2];
    if (isa == BatchIsa::kAvx2) {
      objective_batch::KernelAvx2(in, result);
    } else {
      objective_batch::KernelPortable(in, result);
    }
    for (std::size_t b = 0; b < count; ++b) out[first + b] = {result[b][0], result[b][1]};
  }
}

}  // namespace railstab
