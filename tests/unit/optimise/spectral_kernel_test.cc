// The spectral objectives' lane-wise sum (optimise/spectral_kernel.h): the
// portable and AVX2 builds give the same bits, and both equal the serial sum
// to rounding, with shared and separate gains and a derivative filter.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "model/linear_bogie.h"
#include "optimise/spectral_objectives.h"
#include "solve/continuous_plant.h"
#include "solve/linear_simulation.h"
#include "solve/sampled_data.h"

namespace railstab {
namespace {

TEST(SpectralKernel, BuildsAgreeBitForBitAndEqualTheSerialSum) {
  for (const double filter : {0.0, 0.002}) {
    for (const double delay : {0.03, 0.0304}) {
      LinearSimulationConfig c;
      ControllerConfig k;
      k.delay = delay;
      k.derivative_filter_time = filter;
      const LinearBogie bogie(c.bogie, c.speed, c.input_model);
      const ContinuousPlant plant = MakePlant(bogie, c.actuator);
      const DiscretePlant d = Discretise(plant, c.sample_time, delay);
      const SpectralObjectives s(d, k, c.bogie.actuator_lever_arm, c.speed,
                                 c.bogie.half_wheelbase, SpectralBand{}, 2001);
      std::mt19937 rng(3);
      std::uniform_real_distribution<double> u(0, 200);
      for (int i = 0; i < 12; ++i) {
        const PidGains lat{u(rng), 0.3 * u(rng), 0.01 * u(rng)};
        const PidGains yaw = i % 2 == 0 ? lat : PidGains{u(rng), 0.3 * u(rng), 0.01 * u(rng)};
        const auto portable = s.Evaluate(lat, yaw, BatchIsa::kPortable);
        const auto serial = s.EvaluateSerial(lat, yaw);
        EXPECT_EQ(s.Evaluate(lat, yaw), s.Evaluate(lat, yaw, BatchIsaSelected()));
        if (BatchIsaAvailable(BatchIsa::kAvx2)) {
          EXPECT_EQ(portable, s.Evaluate(lat, yaw, BatchIsa::kAvx2)) << i;
        }
        for (int j = 0; j < 2; ++j) {
          ASSERT_TRUE(std::isfinite(serial[j]));
          EXPECT_LE(std::abs(portable[j] - serial[j]), 1e-12 * std::abs(serial[j]))
              << i << " " << j;
        }
      }
    }
  }
}

}  // namespace
}  // namespace railstab
