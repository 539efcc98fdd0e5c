// The PID law's faces against each other and against closed forms: the time
// step against the state space from rest, the state space's transfer
// function against the terms form, and the terms against the continuous law
// in the limit T -> 0.
#include "control/pid_channel.h"

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace railstab {
namespace {

using Complex = std::complex<double>;

struct Case {
  PidGains g;
  double T, Tf;
};
const Case kCases[] = {
    {{188.627, 42.933, 0.730}, 1e-3, 0},
    {{10, 0, 3}, 1e-3, 2e-3},
    {{0, 50, 0}, 5e-4, 0},
    {{-4, 7, -0.5}, 2e-3, 1e-2},
};

// From rest means e_0 = 0 as well (every run starts with all states zero):
// the time step starts its derivative at D_0 = 0, the state space from
// e_{-1} = 0, which agree only when the first error is zero.
TEST(PidChannelTest, TimeStepEqualsStateSpaceFromRest) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise;
  for (const Case& c : kCases) {
    PidChannel channel(c.g, c.T, c.Tf);
    const DiscretePid ss(c.g, c.T, c.Tf);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(ss.states());
    for (int k = 0; k < 200; ++k) {
      const double e = k == 0 ? 0.0 : noise(rng);
      const double out_ss = (ss.Cc * x)(0) + ss.Dc(0, 0) * e;
      x = ss.Ac * x + ss.Bc * e;
      const double out = channel.Update(e);
      ASSERT_NEAR(out, out_ss, 1e-12 * (1 + std::abs(out))) << "sample " << k;
    }
  }
}

TEST(PidChannelTest, IntegralOfAConstantErrorRampsFromTheFirstSample) {
  // I_0 = T e_0, I_k = (k + 1) T e: out_k = ki (k + 1) T e for a pure I law.
  PidChannel channel({0, 2, 0}, 0.01, 0);
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(channel.Update(3.0), 2 * (k + 1) * 0.01 * 3.0);
}

TEST(PidChannelTest, StateSpaceTransferEqualsTheTermsForm) {
  for (const Case& c : kCases) {
    const DiscretePid ss(c.g, c.T, c.Tf);
    for (const double theta : {1e-3, 0.1, 1.0, 2.5, 3.1}) {
      const Complex z = std::polar(1.0, theta);
      const int m = ss.states();
      Complex tf = ss.Dc(0, 0);
      if (m > 0) {
        // out = Cc c_{k-1} + Dc e_k with c_k = Ac c_{k-1} + Bc e_k:
        // c_{k-1} = z^-1 c_k, so c = (zI - Ac)^-1 z ... written out:
        // c_k (I - z^-1 Ac) = Bc e  ->  out = Cc z^-1 (I - z^-1 Ac)^-1 Bc + Dc.
        const Eigen::MatrixXcd lhs = Eigen::MatrixXcd::Identity(m, m) - ss.Ac.cast<Complex>() / z;
        const Eigen::VectorXcd col = lhs.partialPivLu().solve(ss.Bc.cast<Complex>().col(0));
        tf += (ss.Cc.cast<Complex>() * col)(0) / z;
      }
      const Complex terms = DiscretePidTerms(z, c.T, c.Tf).Response(c.g);
      EXPECT_LT(std::abs(tf - terms), 1e-9 * std::abs(terms)) << "theta " << theta;
    }
  }
}

TEST(PidChannelTest, TermsTendToTheContinuousLawAsTheSampleTimeShrinks) {
  const PidGains g{5, 3, 0.2};
  const double Tf = 0.01;
  const Complex s(0, 2 * M_PI * 2.0);  // 2 Hz
  const Complex continuous = ContinuousPid(g, Tf, s);
  double previous = 1e300;
  for (const double T : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const Complex discrete = DiscretePidTerms(std::exp(s * T), T, Tf).Response(g);
    const double error = std::abs(discrete - continuous) / std::abs(continuous);
    EXPECT_LT(error, previous);  // first order in T
    previous = error;
  }
  EXPECT_LT(previous, 1e-4);
}

}  // namespace
}  // namespace railstab
