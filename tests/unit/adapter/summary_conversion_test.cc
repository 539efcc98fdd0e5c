// The simulation summary's per-channel figures by name: every channel a run
// produces has its field, with the figure of the channel list.
#include <gtest/gtest.h>

#include "adapter/summary_conversion.h"
#include "solve/linear_simulation.h"

namespace railstab::jobs {
namespace {

TEST(SummaryConversionTest, EveryChannelHasItsNamedFigure) {
  LinearSimulationConfig c;
  c.duration = 0.5;
  ControllerConfig k;
  k.lateral = {100, 10, 1};
  c.controller = k;
  c.actuator.model = ActuatorModel::kInertial;
  const auto r = SimulateLinear(c, false);
  const v1::LinearSimulationSummary s = ToProto(r.summary);
  ASSERT_EQ(r.summary.channels.size(), 16u);
  for (const ChannelStats& ch : r.summary.channels) {
    const auto* field = v1::ChannelFigures::descriptor()->FindFieldByName(ch.name);
    ASSERT_NE(field, nullptr) << ch.name;
    EXPECT_EQ(s.rms().GetReflection()->GetDouble(s.rms(), field), ch.rms) << ch.name;
    EXPECT_EQ(s.max_abs().GetReflection()->GetDouble(s.max_abs(), field), ch.max_abs);
  }
  EXPECT_GT(s.rms().y_f(), 0);
  EXPECT_TRUE(s.rms().has_z_front());
}

}  // namespace
}  // namespace railstab::jobs
