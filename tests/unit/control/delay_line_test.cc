// The delay line: a delay is exactly a shift, its state space is the same
// shift, and the split of a fractional delay keeps the command one sample
// older for the first part of the interval.
#include "control/delay_line.h"

#include <gtest/gtest.h>

namespace railstab {
namespace {

Eigen::Vector2d Command(std::size_t k) { return {1.0 + k, -2.0 * k}; }

TEST(DelayLineTest, SplitsADelayIntoWholeSamplesAndRemainder) {
  const DelaySplit whole = SplitDelay(0.03, 0.001);
  EXPECT_EQ(whole.whole, 30);
  EXPECT_EQ(whole.remainder, 0);
  EXPECT_EQ(whole.slots(), 30);
  const DelaySplit split = SplitDelay(0.0305, 0.001);
  EXPECT_EQ(split.whole, 30);
  EXPECT_NEAR(split.remainder, 0.0005, 1e-15);
  EXPECT_EQ(split.slots(), 31);
  EXPECT_EQ(SplitDelay(0, 0.001).slots(), 0);
}

TEST(DelayLineTest, ADelayIsExactlyAShift) {
  for (const double delay : {0.0, 0.001, 0.03, 0.0305}) {
    const DelaySplit split = SplitDelay(delay, 0.001);
    DelayLine line(split);
    const std::size_t d = static_cast<std::size_t>(split.whole);
    for (std::size_t k = 0; k < 100; ++k) {
      const ActingCommands u = line.Push(k, Command(k));
      const Eigen::Vector2d newer = k >= d ? Command(k - d) : Eigen::Vector2d::Zero();
      const Eigen::Vector2d older = k >= d + 1 ? Command(k - d - 1) : Eigen::Vector2d::Zero();
      EXPECT_EQ(u.newer, newer) << "delay " << delay << " k " << k;
      EXPECT_EQ(u.older, older) << "delay " << delay << " k " << k;
      EXPECT_EQ(u.at_sample(split), split.split() ? older : newer);
    }
  }
}

TEST(DelayLineTest, StateSpaceIsTheSameShift) {
  const DelaySplit split = SplitDelay(0.0075, 0.002);  // 3 whole samples + 1.5 ms
  const DelayLineStateSpace ss(split);
  ASSERT_EQ(ss.slots, 4);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(ss.states());
  for (std::size_t k = 0; k < 20; ++k) {
    // w_k holds u_{k-1} .. u_{k-4}.
    for (int j = 1; j <= ss.slots; ++j) {
      const Eigen::Vector2d expected = k >= static_cast<std::size_t>(j)
                                           ? Command(k - j)
                                           : Eigen::Vector2d::Zero();
      EXPECT_EQ(Eigen::Vector2d(ss.Lag(j) * w), expected) << "k " << k << " lag " << j;
    }
    w = ss.A * w + ss.B * Command(k);
  }
}

TEST(DelayLineTest, FrequencyFacesAreTheShiftAtZAndS) {
  const DelaySplit split = SplitDelay(0.03, 0.001);
  const double theta = 0.37;
  EXPECT_NEAR(std::abs(WholeDelayResponse(split, theta) - std::polar(1.0, -30 * theta)), 0, 1e-13);
  const std::complex<double> s(0, 2 * M_PI * 5);
  EXPECT_NEAR(std::arg(ContinuousDelayResponse(0.03, s)), std::remainder(-s.imag() * 0.03, 2 * M_PI),
              1e-12);
}

}  // namespace
}  // namespace railstab
