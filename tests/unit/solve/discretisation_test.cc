// The exact sampled-data runs against CVODE at tight tolerance on the same
// track samples, with the PID and delay line written out independently
// (reference_integrator.cc), and the delay as an exact shift.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "series_column.h"

#include "reference_integrator.h"
#include "solve/linear_simulation.h"

namespace railstab {
namespace {

using testing::Column;

double RelativeError(const std::vector<double>& a, const std::vector<double>& ref) {
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    diff = std::max(diff, std::abs(a[i] - ref[i]));
    scale = std::max(scale, std::abs(ref[i]));
  }
  return diff / scale;
}

LinearSimulationConfig ShortCase() {
  LinearSimulationConfig c;
  c.duration = 1.5;
  c.track.spectrum.seed = 7;
  return c;
}

ControllerConfig Table1(double delay) {
  ControllerConfig k;
  k.lateral = {188.627, 42.933, 0.730};
  k.delay = delay;
  return k;
}

void ExpectMatchesCvode(const LinearSimulationConfig& c) {
  const LinearSimulationResult r = SimulateLinear(c, true);
  const LinearBogie bogie(c.bogie, c.speed, c.input_model);
  const std::size_t steps = r.series.rows() - 1;
  const auto ref = testing::IntegrateWithCvode(bogie, c.actuator, c.controller, c.sample_time,
                                               steps, Column(r.series, "track_w1"),
                                               Column(r.series, "track_w2"));
  EXPECT_LT(RelativeError(Column(r.series, "y_f"), ref.y_f), 1e-6);
  EXPECT_LT(RelativeError(Column(r.series, "psi_f"), ref.psi_f), 1e-6);
  if (c.controller && c.actuator.model == ActuatorModel::kIdeal) {
    EXPECT_LT(RelativeError(Column(r.series, "F_front"), ref.F_front), 1e-6);
  }
}

TEST(DiscretisationTest, PassiveRunMatchesCvode) { ExpectMatchesCvode(ShortCase()); }

TEST(DiscretisationTest, PaperInputModelMatchesCvode) {
  LinearSimulationConfig c = ShortCase();
  c.input_model = InputModel::kPaper;
  ExpectMatchesCvode(c);
}

TEST(DiscretisationTest, ControlledRunWithWholeSampleDelayMatchesCvode) {
  LinearSimulationConfig c = ShortCase();
  c.controller = Table1(0.03);
  ExpectMatchesCvode(c);
}

TEST(DiscretisationTest, ControlledRunWithoutDelayMatchesCvode) {
  LinearSimulationConfig c = ShortCase();
  c.controller = Table1(0.0);
  c.controller->derivative_filter_time = 0.004;
  ExpectMatchesCvode(c);
}

TEST(DiscretisationTest, FractionalDelaySplitsTheHoldExactly) {
  LinearSimulationConfig c = ShortCase();
  c.controller = Table1(0.0304);
  ExpectMatchesCvode(c);
}

TEST(DiscretisationTest, InertialActuatorsMatchCvode) {
  LinearSimulationConfig c = ShortCase();
  c.controller = Table1(0.03);
  c.controller->shared_gains = false;
  c.controller->yaw = {120, 10, 1.5};
  c.actuator.model = ActuatorModel::kInertial;
  ExpectMatchesCvode(c);
}

TEST(DiscretisationTest, IntegralAndPhaseLagInnerLoopsMatchCvode) {
  for (const InnerLoop loop : {InnerLoop::kIntegral, InnerLoop::kPhaseLag}) {
    LinearSimulationConfig c = ShortCase();
    c.controller = Table1(0.0305);
    c.actuator.model = ActuatorModel::kInertial;
    c.actuator.inner_loop = loop;
    ExpectMatchesCvode(c);
  }
}

TEST(DiscretisationTest, DelayOfNSamplesIsAnExactShiftOfTheForce) {
  for (int n : {0, 1, 30}) {
    LinearSimulationConfig c = ShortCase();
    c.controller = Table1(n * c.sample_time);
    const auto r = SimulateLinear(c, true);
    const auto& cmd = Column(r.series, "F_cmd_front");
    const auto& force = Column(r.series, "F_front");
    const auto& rear_cmd = Column(r.series, "F_cmd_rear");
    const auto& rear = Column(r.series, "F_rear");
    for (std::size_t k = 0; k < force.size(); ++k) {
      const double expected = k >= static_cast<std::size_t>(n) ? cmd[k - n] : 0.0;
      const double expected_rear = k >= static_cast<std::size_t>(n) ? rear_cmd[k - n] : 0.0;
      ASSERT_EQ(force[k], expected) << "n " << n << " k " << k;
      ASSERT_EQ(rear[k], expected_rear) << "n " << n << " k " << k;
    }
    EXPECT_GT(*std::max_element(cmd.begin(), cmd.end()), 1.0);  // not trivially zero
  }
}

}  // namespace
}  // namespace railstab
