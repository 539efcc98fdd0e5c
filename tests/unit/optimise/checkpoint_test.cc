// Checkpoint::Parse on malformed text (regressions from fuzz/fuzz_checkpoint)
// and on the checkpoint of the fuzz seed corpus.
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "optimise/pid_optimisation.h"

namespace railstab {
namespace {

using ::testing::HasSubstr;

const std::string kHead =
    "railstab-optimisation-checkpoint 1\ngeneration 2 evaluations 72 elapsed 0x1p+0\nrng 1 2\n";

std::string ErrorOf(const std::string& text) {
  try {
    Checkpoint::Parse(text);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text;
  return {};
}

TEST(CheckpointParse, SeedCorpusCheckpointRoundTrips) {
  std::ifstream in(RAILSTAB_SOURCE_DIR "/fuzz/corpus/fuzz_checkpoint/generation2.txt");
  std::stringstream text;
  text << in.rdbuf();
  const Checkpoint c = Checkpoint::Parse(text.str());
  EXPECT_EQ(c.generation, 2);
  EXPECT_EQ(c.evaluations, 72u);
  ASSERT_EQ(c.population.size(), 3u);
  EXPECT_EQ(c.population[2].unstable_poles, 2);
  EXPECT_EQ(c.history.size(), 2u);
  EXPECT_EQ(c.version, 1);  // the file is version 1, from before constraints
  // Written back as version 2, which reads back to the same text.
  const std::string v2 = c.Serialise();
  EXPECT_EQ(v2.rfind("railstab-optimisation-checkpoint 2\n", 0), 0u);
  const Checkpoint again = Checkpoint::Parse(v2);
  EXPECT_EQ(again.version, 2);
  EXPECT_EQ(again.Serialise(), v2);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(again.population[i].x, c.population[i].x);
    EXPECT_EQ(again.population[i].f, c.population[i].f);
    EXPECT_EQ(again.population[i].unstable_poles, c.population[i].unstable_poles);
  }
}

TEST(CheckpointParse, VersionTwoKeepsConstraintFigures) {
  Checkpoint c;
  c.generation = 0;
  c.rng_state = "1 2 3";
  Individual ind;
  ind.x = {1, 2, 3, 4, 5, 6};
  ind.f = {kInfeasible * 1001, kInfeasible * 1001};
  ind.violation = 1000;
  ind.margin_roots = 1;
  ind.max_stroke = 0.0125;
  ind.max_coil_force = 1234.5;
  ind.least_damping_ratio = 0.031;
  ind.least_damping_hz = 16.9;
  ind.spectral_radius = 0.9991;
  c.population = {ind};
  const Checkpoint back = Checkpoint::Parse(c.Serialise());
  ASSERT_EQ(back.population.size(), 1u);
  const Individual& b = back.population[0];
  EXPECT_EQ(b.x, ind.x);
  EXPECT_EQ(b.f, ind.f);
  EXPECT_EQ(b.violation, 1000);
  EXPECT_EQ(b.margin_roots, 1);
  EXPECT_EQ(b.max_stroke, 0.0125);
  EXPECT_EQ(b.max_coil_force, 1234.5);
  EXPECT_EQ(b.least_damping_ratio, 0.031);
  EXPECT_EQ(b.least_damping_hz, 16.9);
  EXPECT_EQ(b.spectral_radius, 0.9991);
  EXPECT_NE(ErrorOf("railstab-optimisation-checkpoint 3\n").find("version 1 or 2"),
            std::string::npos);
}

// A count the rest of the text cannot hold is rejected before allocating
// (it was accepted up to 10 000 000, 480 MB for a 100-byte text).
TEST(CheckpointParse, CountsAreBoundedByTheRemainingText) {
  EXPECT_THAT(ErrorOf(kHead + "population 9999999\n1 2 3 4 5 1 1 0\n"),
              HasSubstr("checkpoint: population 9999999 needs at least 159999984 bytes of "
                        "records, only 17 remain"));
  EXPECT_THAT(ErrorOf(kHead + "population 0\nhistory 18446744073709551615\n"),
              HasSubstr("checkpoint: history 18446744073709551615 needs at least many bytes"));
  EXPECT_NO_THROW(Checkpoint::Parse(kHead + "population 1\n1 2 3 4 5 1 1 0\nhistory 0\n"));
}

// Integers were read as long long and cast: a negative evaluation count or a
// generation beyond int was accepted as a different number.
TEST(CheckpointParse, IntegersOutOfTheirTypesRangeAreRejected) {
  EXPECT_THAT(ErrorOf("railstab-optimisation-checkpoint 1\ngeneration 2 evaluations -1"),
              HasSubstr("checkpoint: expected an integer in [0, 18446744073709551615], got "
                        "\"-1\""));
  EXPECT_THAT(ErrorOf("railstab-optimisation-checkpoint 1\ngeneration 4294967298 evaluations"),
              HasSubstr("expected an integer in [-2147483648, 2147483647], got \"4294967298\""));
  EXPECT_THAT(ErrorOf(kHead + "population 0x1\n"), HasSubstr("got \"0x1\""));
}

TEST(CheckpointParse, TextAfterTheHistoryIsRejected) {
  EXPECT_THAT(ErrorOf(kHead + "population 0\nhistory 0\nhistory 0\n"),
              HasSubstr("checkpoint: unexpected \"history\" after the history"));
  EXPECT_NO_THROW(Checkpoint::Parse(kHead + "population 0\nhistory 0\n\n  \n"));
}

}  // namespace
}  // namespace railstab
