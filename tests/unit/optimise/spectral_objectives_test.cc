// SPECTRAL objectives against long time-domain runs of the same case.
//
// The tolerance comes from the runs themselves: four track seeds give four
// independent estimates of y_s and phi_s; their spread gives the standard
// error of the mean (sampling error of a 190 s window). Both modes describe
// the same sampled-data loop, so every case must agree within 3 standard
// errors plus 0.5 % (harmonic line spacing of the synthesised track versus
// the continuous integral), with control as without.
#include <cmath>

#include <gtest/gtest.h>

#include "model/linear_bogie.h"
#include "optimise/spectral_objectives.h"
#include "solve/linear_simulation.h"

namespace railstab {
namespace {

void Compare(const PidGains& gains, ActuatorModel actuator = ActuatorModel::kIdeal,
             double delay = 0.03) {
  LinearSimulationConfig c;
  c.duration = 200;
  c.settle_time = 10;
  c.actuator.model = actuator;
  ControllerConfig k;
  k.lateral = gains;
  k.delay = delay;
  c.controller = k;
  LinearBogie bogie(c.bogie, c.speed, c.input_model);
  const ContinuousPlant plant = MakePlant(bogie, c.actuator);
  const DiscretePlant d = Discretise(plant, c.sample_time, k.delay);
  const SpectralObjectives spectral(d, k, c.bogie.actuator_lever_arm, c.speed,
                                    c.bogie.half_wheelbase, SpectralBand{});
  const auto expected = spectral.Evaluate(gains, gains);
  const int seeds = 4;
  std::array<double, 2> sum{0, 0}, sum_sq{0, 0};
  for (int seed = 1; seed <= seeds; ++seed) {
    c.track.spectrum.seed = static_cast<std::uint64_t>(seed);
    const LinearSimulationCase sim(c);
    const auto td = sim.Objectives(k);
    for (int j = 0; j < 2; ++j) {
      sum[j] += td[j];
      sum_sq[j] += td[j] * td[j];
    }
  }
  for (int j = 0; j < 2; ++j) {
    const double mean = sum[j] / seeds;
    const double sd = std::sqrt(std::max(0.0, sum_sq[j] / seeds - mean * mean) * seeds / (seeds - 1));
    const double tolerance = 3 * sd / std::sqrt(seeds) + 0.005 * expected[j];
    EXPECT_NEAR(mean, expected[j], tolerance)
        << (j == 0 ? "y_s" : "phi_s") << ": seed sd " << sd << ", relative difference "
        << (mean - expected[j]) / expected[j];
  }
}

TEST(SpectralObjectives, PassiveAgreesWithTimeDomain) { Compare({0, 0, 0}); }

TEST(SpectralObjectives, PaperGainsAgreeWithTimeDomain) { Compare({188.627, 42.933, 0.730}); }

// Large derivative gain: the 30 ms delay is about half a period of a 17 Hz
// closed-loop mode that this loop leaves lightly damped, which the sampled
// PID's extra T/2 of effective delay shifts noticeably.
TEST(SpectralObjectives, DerivativeHeavyGainsAgreeWithTimeDomain) { Compare({99, 0.1, 95}); }

// Inertial actuators (their own states and force loop) and a delay that is
// not a whole number of samples (split hold interval).
TEST(SpectralObjectives, InertialActuatorsAndFractionalDelayAgreeWithTimeDomain) {
  Compare({188.627, 42.933, 0.730}, ActuatorModel::kInertial, 0.0305);
}

TEST(SpectralObjectives, GridIsConverged) {
  LinearSimulationConfig c;
  LinearBogie bogie(c.bogie, c.speed, c.input_model);
  const ContinuousPlant plant = MakePlant(bogie, c.actuator);
  ControllerConfig k;
  const PidGains g{100, 20, 40};
  const DiscretePlant d = Discretise(plant, c.sample_time, k.delay);
  const auto coarse = SpectralObjectives(d, k, c.bogie.actuator_lever_arm, c.speed,
                                         c.bogie.half_wheelbase, SpectralBand{})
                          .Evaluate(g, g);
  const auto fine = SpectralObjectives(d, k, c.bogie.actuator_lever_arm, c.speed,
                                       c.bogie.half_wheelbase, SpectralBand{}, 16001)
                        .Evaluate(g, g);
  EXPECT_NEAR(coarse[0], fine[0], 1e-4 * fine[0]);
  EXPECT_NEAR(coarse[1], fine[1], 1e-4 * fine[1]);
}

}  // namespace
}  // namespace railstab
