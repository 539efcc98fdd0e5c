// The points of a sweep: the grid's cartesian product and its order, the
// explicit sets combined with it, override application through the JSON
// form, and the errors that name the point and the field.
#include <algorithm>
#include <functional>

#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "core/errors.h"
#include "kinds/sweep_points.h"
#include "railstab/v1/result.pb.h"

namespace railstab::jobs {
namespace {

v1::Sweep SweepOf(const std::string& json) {
  return ParseJobSpecJson(json).sweep();
}

std::string Cells(const SweepPoint& p) { return DescribePoint(p); }

template <class E>
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SweepPoints, GridIsTheCartesianProductFirstAxisSlowest) {
  const auto points = ExpandSweep(SweepOf(R"({"sweep": {
      "base": {"linear_simulation": {}},
      "grid": [{"field": "linear_simulation.speed", "values": [50, 100, 150]},
               {"field": "linear_simulation.track.seed", "values": [1, 2]}]}})"));
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(Cells(points[0]), "linear_simulation.speed=50, linear_simulation.track.seed=1");
  EXPECT_EQ(Cells(points[1]), "linear_simulation.speed=50, linear_simulation.track.seed=2");
  EXPECT_EQ(Cells(points[2]), "linear_simulation.speed=100, linear_simulation.track.seed=1");
  EXPECT_EQ(Cells(points[5]), "linear_simulation.speed=150, linear_simulation.track.seed=2");
}

TEST(SweepPoints, ExplicitSetsCombineWithTheGrid) {
  const auto points = ExpandSweep(SweepOf(R"({"sweep": {
      "base": {"linear_simulation": {}},
      "points": [{"overrides": [{"field": "linear_simulation.duration", "value": 1}]},
                 {"overrides": [{"field": "linear_simulation.duration", "value": 2},
                                {"field": "linear_simulation.input_model", "value": "CONTACT"}]}],
      "grid": [{"field": "linear_simulation.speed", "values": [50, 100]}]}})"));
  ASSERT_EQ(points.size(), 4u);
  EXPECT_EQ(Cells(points[0]), "linear_simulation.duration=1, linear_simulation.speed=50");
  EXPECT_EQ(Cells(points[3]),
            "linear_simulation.duration=2, linear_simulation.input_model=CONTACT, "
            "linear_simulation.speed=100");
  // Explicit sets alone.
  const auto only = ExpandSweep(SweepOf(R"({"sweep": {"base": {"linear_simulation": {}},
      "points": [{"overrides": []}, {"overrides": [{"field": "linear_simulation.speed", "value": 3}]}]}})"));
  ASSERT_EQ(only.size(), 2u);
  EXPECT_EQ(Cells(only[0]), "the base spec");
}

TEST(SweepPoints, BadSweepsNameTheField) {
  EXPECT_NE(ErrorOf<InvalidArgument>([] {
              ExpandSweep(SweepOf(R"({"sweep": {"base": {"linear_simulation": {}}}})"));
            }).find("sweep: give points"),
            std::string::npos);
  EXPECT_NE(ErrorOf<InvalidArgument>([] {
              ExpandSweep(SweepOf(R"({"sweep": {"base": {"linear_simulation": {}},
                  "grid": [{"field": "linear_simulation.speed", "values": [1]},
                           {"field": "linear_simulation.duration", "values": []}]}})"));
            }).find("sweep.grid[1].values"),
            std::string::npos);
  EXPECT_NE(ErrorOf<InvalidArgument>([] {
              ExpandSweep(SweepOf(R"({"sweep": {"base": {"linear_simulation": {}},
                  "grid": [{"field": "linear_simulation..speed", "values": [1]}]}})"));
            }).find("sweep.grid[0].field"),
            std::string::npos);
  EXPECT_NE(ErrorOf<InvalidArgument>([] {
              ExpandSweep(SweepOf(R"({"sweep": {"base": {"linear_simulation": {}},
                  "points": [{"overrides": [{"field": "linear_simulation.speed", "value": 1}]}],
                  "grid": [{"field": "linear_simulation.speed", "values": [1]}]}})"));
            }).find("sweep point 0: linear_simulation.speed is set twice"),
            std::string::npos);
  // 101 x 100 = 10100 points > 10000.
  v1::Sweep big;
  big.mutable_base()->mutable_linear_simulation();
  for (int a = 0; a < 2; ++a) {
    auto* axis = big.add_grid();
    axis->set_field(a == 0 ? "linear_simulation.speed" : "linear_simulation.duration");
    for (int i = 0; i < 100 + (a == 0); ++i) axis->add_values()->set_number_value(i);
  }
  EXPECT_NE(ErrorOf<ResourceExhausted>([&] { ExpandSweep(big); }).find("at most 10000"),
            std::string::npos);
}

TEST(SweepPoints, OverridesApplyThroughTheJsonForm) {
  const v1::JobSpec base = ParseJobSpecJson(
      R"({"linear_simulation": {"speed": 80, "duration": 3, "track": {"harmonics": 200}}})");
  SweepPoint point;
  point.push_back({"linear_simulation.speed", {}});
  point.back().value.set_number_value(150);
  point.push_back({"linear_simulation.track.seed", {}});
  point.back().value.set_number_value(7);
  point.push_back({"linear_simulation.controller.delay", {}});  // a message not in the base
  point.back().value.set_number_value(0.03);
  const v1::JobSpec spec = ApplyOverrides(base, point, "sweep point 0");
  EXPECT_EQ(spec.linear_simulation().speed(), 150);
  EXPECT_EQ(spec.linear_simulation().duration(), 3);
  EXPECT_EQ(spec.linear_simulation().track().harmonics(), 200);
  EXPECT_EQ(spec.linear_simulation().track().seed(), 7u);
  EXPECT_EQ(spec.linear_simulation().controller().delay(), 0.03);
  EXPECT_EQ(base.linear_simulation().speed(), 80);  // the base is left alone
}

TEST(SweepPoints, BadOverridesNameThePointAndTheField) {
  const v1::JobSpec base = ParseJobSpecJson(R"({"linear_simulation": {"speed": 80}})");
  auto error = [&](const std::string& field, double value) {
    SweepPoint point{{field, {}}};
    point[0].value.set_number_value(value);
    return ErrorOf<InvalidArgument>([&] { ApplyOverrides(base, point, "sweep point 4"); });
  };
  EXPECT_NE(error("optimisation.population", 1).find("sweep point 4: field optimisation.population: "
                                                     "must start with the base's kind, "
                                                     "'linear_simulation.'"),
            std::string::npos);
  EXPECT_NE(error("linear_simulation.speed.x", 1).find("linear_simulation.speed is not a message"),
            std::string::npos);
  const std::string unknown = error("linear_simulation.sped", 1);
  EXPECT_NE(unknown.find("sweep point 4 (linear_simulation.sped=1)"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("sped"), std::string::npos) << unknown;
}

TEST(SweepPoints, SummaryScalarsAreTheNumericLeavesByName) {
  v1::Summary summary;
  auto* s = summary.mutable_optimisation();
  s->set_hypervolume(0.25);
  s->set_evaluations(40);
  s->set_objective_mode("TIME_DOMAIN");
  s->mutable_selected()->set_kp(12.5);
  const auto scalars = SummaryScalars(*s);
  auto find = [&](const std::string& name) -> std::string {
    for (const auto& [n, v] : scalars) {
      if (n == name) return v;
    }
    return "(absent)";
  };
  EXPECT_EQ(find("hypervolume"), "0.25");
  EXPECT_EQ(find("evaluations"), "40");
  EXPECT_EQ(find("selected.kp"), "12.5");
  EXPECT_EQ(find("objective_mode"), "(absent)");  // strings are not scalars here
  EXPECT_TRUE(std::is_sorted(scalars.begin(), scalars.end()));
}

}  // namespace
}  // namespace railstab::jobs
