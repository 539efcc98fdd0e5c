// The batched time-domain objectives (solve/objective_batch.h) against the
// one-candidate loop: IDEAL and INERTIAL plants (12, 16 and 18 states), whole,
// split and no delay, shared and separate gains, a derivative filter; both
// builds of the kernel bit for bit; a candidate's result independent of its
// batch.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "solve/linear_simulation.h"
#include "solve/objective_batch.h"

namespace railstab {
namespace {

// Relative agreement of the batched and the scalar loop: the same
// arithmetic up to the order of the sums and a reciprocal.
constexpr double kTolerance = 1e-11;

struct Case {
  const char* name;
  ActuatorModel model;
  InnerLoop inner;
  double delay;
};

LinearSimulationConfig MakeConfig(const Case& k) {
  LinearSimulationConfig c;
  c.duration = 2;
  c.settle_time = 0.25;
  c.actuator.model = k.model;
  c.actuator.inner_loop = k.inner;
  ControllerConfig controller;
  controller.delay = k.delay;
  c.controller = controller;
  return c;
}

// Stable candidates around the paper's gains, every other one with its own
// yaw gains, some with a derivative filter.
std::vector<ControllerConfig> Candidates(const LinearSimulationCase& sim, std::size_t count) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> kp(20, 200), ki(0, 60), kd(0, 1.2);
  std::vector<ControllerConfig> out;
  for (int tries = 0; out.size() < count && tries < 400; ++tries) {
    ControllerConfig c = *sim.config().controller;
    c.lateral = {kp(rng), ki(rng), kd(rng)};
    if (tries % 2 == 1) {
      c.shared_gains = false;
      c.yaw = {kp(rng), ki(rng), kd(rng)};
    }
    if (tries % 3 == 2) c.derivative_filter_time = 0.002;
    if (sim.Stability(c).stable) out.push_back(c);
  }
  return out;
}

void ExpectClose(const std::array<double, 2>& batch, const std::array<double, 2>& scalar,
                 const std::string& what) {
  for (int j = 0; j < 2; ++j) {
    ASSERT_TRUE(std::isfinite(batch[j])) << what;
    EXPECT_LE(std::abs(batch[j] - scalar[j]), kTolerance * std::abs(scalar[j]))
        << what << " objective " << j << ": " << batch[j] << " vs " << scalar[j];
  }
}

const Case kCases[] = {
    {"ideal, 30 ms", ActuatorModel::kIdeal, InnerLoop::kDirect, 0.03},
    {"ideal, 30.4 ms (split)", ActuatorModel::kIdeal, InnerLoop::kDirect, 0.0304},
    {"ideal, no delay", ActuatorModel::kIdeal, InnerLoop::kDirect, 0},
    {"inertial direct, 30 ms", ActuatorModel::kInertial, InnerLoop::kDirect, 0.03},
    {"inertial direct, 2.5 ms (split)", ActuatorModel::kInertial, InnerLoop::kDirect, 0.0025},
    {"inertial integral, 30 ms", ActuatorModel::kInertial, InnerLoop::kIntegral, 0.03},
};

TEST(ObjectiveBatch, EqualsTheScalarLoopOnEveryPlantAndDelay) {
  for (const Case& k : kCases) {
    const LinearSimulationCase sim(MakeConfig(k));
    // Seven: one full batch of four and a partial one.
    const std::vector<ControllerConfig> cs = Candidates(sim, 7);
    ASSERT_EQ(cs.size(), 7u) << k.name;
    for (const BatchIsa isa : {BatchIsa::kPortable, BatchIsa::kAvx2}) {
      if (!BatchIsaAvailable(isa)) continue;
      std::vector<std::array<double, 2>> batch(cs.size());
      sim.ObjectivesBatch(cs, batch, isa);
      for (std::size_t i = 0; i < cs.size(); ++i) {
        ExpectClose(batch[i], sim.Objectives(cs[i]),
                    std::string(k.name) + (isa == BatchIsa::kAvx2 ? " avx2 " : " portable ") +
                        std::to_string(i));
      }
    }
  }
}

TEST(ObjectiveBatch, BothBuildsGiveTheSameBits) {
  // No contraction in either build and the same operations per lane: the
  // portable and the AVX2 kernel agree exactly, on every plant and delay.
  if (!BatchIsaAvailable(BatchIsa::kAvx2)) GTEST_SKIP() << "no AVX2 on this CPU";
  EXPECT_EQ(BatchIsaSelected(), BatchIsa::kAvx2);
  for (const Case& k : kCases) {
    const LinearSimulationCase sim(MakeConfig(k));
    const std::vector<ControllerConfig> cs = Candidates(sim, 5);
    std::vector<std::array<double, 2>> portable(cs.size()), avx2(cs.size()), automatic(cs.size());
    sim.ObjectivesBatch(cs, portable, BatchIsa::kPortable);
    sim.ObjectivesBatch(cs, avx2, BatchIsa::kAvx2);
    sim.ObjectivesBatch(cs, automatic);
    for (std::size_t i = 0; i < cs.size(); ++i) {
      EXPECT_EQ(portable[i], avx2[i]) << k.name << " " << i;
      EXPECT_EQ(automatic[i], avx2[i]) << k.name << " " << i;
    }
  }
}

TEST(ObjectiveBatch, ACandidatesResultDoesNotDependOnItsBatch) {
  const LinearSimulationCase sim(MakeConfig(kCases[1]));
  const std::vector<ControllerConfig> cs = Candidates(sim, 6);
  std::vector<std::array<double, 2>> together(cs.size());
  sim.ObjectivesBatch(cs, together);
  for (std::size_t i = 0; i < cs.size(); ++i) {
    std::array<double, 2> alone;
    sim.ObjectivesBatch(std::span<const ControllerConfig>(&cs[i], 1),
                        std::span<std::array<double, 2>>(&alone, 1));
    EXPECT_EQ(alone, together[i]) << i;  // bit for bit: the lanes never mix
  }
}

TEST(ObjectiveBatch, AnotherDelayRunsTheScalarLoop) {
  const LinearSimulationCase sim(MakeConfig(kCases[0]));
  std::vector<ControllerConfig> cs = Candidates(sim, 3);
  cs[1].delay = 0.02;
  std::vector<std::array<double, 2>> out(cs.size());
  sim.ObjectivesBatch(cs, out);
  EXPECT_EQ(out[1], sim.Objectives(cs[1]));
  ExpectClose(out[0], sim.Objectives(cs[0]), "0");
  ExpectClose(out[2], sim.Objectives(cs[2]), "2");
}

}  // namespace
}  // namespace railstab
