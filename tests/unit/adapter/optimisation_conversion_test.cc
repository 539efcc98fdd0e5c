// Optimisation spec -> OptimisationConfig: omitted fields are the library's
// defaults, given ones carried over, the library's checks and the server's
// limits name the field; the summary, the watch event and the result files
// carry the library's report unchanged.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "adapter/result_csv.h"
#include "adapter/spec_conversion.h"
#include "adapter/spec_json.h"
#include "adapter/summary_conversion.h"
#include "core/errors.h"

namespace railstab::jobs {
namespace {

OptimisationConfig Validated(const std::string& json, const ServiceLimits& limits = {}) {
  return ValidatedOptimisation("optimisation", ParseJobSpecJson(json).optimisation(), limits);
}

template <class Error>
std::string ErrorOf(const std::string& json, const ServiceLimits& limits = {}) {
  try {
    Validated(json, limits);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error of the expected type";
}

TEST(OptimisationConversion, OmittedFieldsAreTheLibraryDefaults) {
  const OptimisationConfig c = Validated(R"({"optimisation": {}})");
  const OptimisationConfig d;
  EXPECT_EQ(c.population, d.population);
  EXPECT_EQ(c.generations, d.generations);
  EXPECT_EQ(c.seed, d.seed);
  EXPECT_EQ(c.kp_range.lo, d.kp_range.lo);
  EXPECT_EQ(c.kd_range.hi, d.kd_range.hi);
  EXPECT_EQ(c.objective_mode, ObjectiveMode::kTimeDomain);
  EXPECT_EQ(c.crossover_probability, d.crossover_probability);
  EXPECT_EQ(c.crossover_distribution, d.crossover_distribution);
  EXPECT_EQ(c.mutation_probability, d.mutation_probability);
  EXPECT_EQ(c.mutation_distribution, d.mutation_distribution);
  EXPECT_FALSE(c.reference_point.has_value());
  EXPECT_EQ(c.reference_factor, d.reference_factor);
  EXPECT_EQ(c.threads, 0);
  // The case is the default linear_simulation with the default controller.
  ASSERT_TRUE(c.case_config.controller.has_value());
  EXPECT_EQ(c.case_config.controller->delay, ControllerConfig{}.delay);
  EXPECT_EQ(c.case_config.duration, LinearSimulationConfig{}.duration);
}

TEST(OptimisationConversion, GivenFieldsAreCarriedOver) {
  const OptimisationConfig c = Validated(R"({"optimisation": {
      "case": {"speed": 90, "controller": {"delay": 0}}, "population": 24, "generations": 3,
      "seed": "9", "kpRange": [10, 10], "ki_range": [0, 50], "kd_range": [1, 2],
      "objective_mode": "SPECTRAL", "crossover_probability": 0.8,
      "crossover_distribution": 15, "mutation_probability": 0.3, "mutation_distribution": 20,
      "reference_point": [0.02, 0.007], "reference_factor": 3}})");
  EXPECT_EQ(c.case_config.speed, 90);
  EXPECT_EQ(c.case_config.controller->delay, 0);
  EXPECT_EQ(c.population, 24);
  EXPECT_EQ(c.generations, 3);
  EXPECT_EQ(c.seed, 9u);
  EXPECT_EQ(c.kp_range.lo, 10);  // lo == hi fixes the gain
  EXPECT_EQ(c.kp_range.hi, 10);
  EXPECT_EQ(c.ki_range.hi, 50);
  EXPECT_EQ(c.kd_range.lo, 1);
  EXPECT_EQ(c.objective_mode, ObjectiveMode::kSpectral);
  EXPECT_EQ(c.crossover_probability, 0.8);
  EXPECT_EQ(c.crossover_distribution, 15);
  EXPECT_EQ(c.mutation_probability, 0.3);
  EXPECT_EQ(c.mutation_distribution, 20);
  ASSERT_TRUE(c.reference_point.has_value());
  EXPECT_EQ((*c.reference_point)[1], 0.007);
  EXPECT_EQ(c.reference_factor, 3);
}

TEST(OptimisationConversion, InvalidSettingsNameTheField) {
  EXPECT_EQ(ErrorOf<InvalidArgument>(R"({"optimisation": {"population": 10}})"),
            "optimisation.population must be a multiple of 4 and at least 8 (NSGA-II), got 10");
  const auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  const std::string reversed = ErrorOf<InvalidArgument>(R"({"optimisation": {"kp_range": [5, 1]}})");
  EXPECT_TRUE(has(reversed, "optimisation.kp_range") && has(reversed, "lo <= hi")) << reversed;
  EXPECT_TRUE(has(ErrorOf<InvalidArgument>(R"({"optimisation": {"kd_range": [1]}})"),
                  "optimisation.kd_range must be [lo, hi], got 1 value"));
  EXPECT_TRUE(has(ErrorOf<InvalidArgument>(R"({"optimisation": {"ki_range": [0, "NaN"]}})"),
                  "optimisation.ki_range"));
  EXPECT_TRUE(has(ErrorOf<InvalidArgument>(R"({"optimisation": {"generations": 0}})"),
                  "optimisation.generations"));
  EXPECT_TRUE(has(ErrorOf<InvalidArgument>(R"({"optimisation": {"mutation_probability": 2}})"),
                  "optimisation.mutation_probability"));
  EXPECT_TRUE(has(ErrorOf<InvalidArgument>(R"({"optimisation": {"case": {"duration": -1}}})"),
                  "optimisation.case.duration"));
  EXPECT_TRUE(has(ErrorOf<InvalidArgument>(R"({"optimisation": {"reference_point": [1]}})"),
                  "optimisation.reference_point"));
  EXPECT_TRUE(has(ErrorOf<InvalidArgument>(
                      R"({"optimisation": {"objective_mode": "SPECTRAL", "case": {"track":
                          {"distance": [-5, 1000], "alignment": [0, 0]}}}})"),
                  "optimisation.objective_mode"));
}

TEST(OptimisationConversion, ServerLimitsAreResourceExhausted) {
  EXPECT_TRUE(ErrorOf<ResourceExhausted>(
                  R"({"optimisation": {"population": 20000, "generations": 100}})")
                  .find("optimisation.population") != std::string::npos);
  ServiceLimits small;
  small.max_simulated_samples = 1e6;  // 100 x 101 x 8001 samples is beyond
  EXPECT_TRUE(ErrorOf<ResourceExhausted>(R"({"optimisation": {}})", small)
                  .find("simulated samples") != std::string::npos);
  // SPECTRAL simulates nothing.
  EXPECT_NO_THROW(Validated(R"({"optimisation": {"objective_mode": "SPECTRAL"}})", small));
  small.max_samples = 100;
  EXPECT_TRUE(ErrorOf<ResourceExhausted>(R"({"optimisation": {"case": {"duration": 1}}})", small)
                  .find("optimisation.case.duration") != std::string::npos);
}

TEST(OptimisationConversion, SummaryAndEventCarryTheReport) {
  FinalReport r;
  r.pareto = {{1, 2, 3, 0.004, 0.002}, {4, 5, 6, 0.005, 0.001}};
  r.has_selected = true;
  r.selected = r.pareto[1];
  r.selection_rule = "rule";
  r.evaluations = 80;
  r.hypervolume = 1e-5;
  r.reference_point = {0.02, 0.007};
  r.wall_time_s = 1.5;
  const v1::OptimisationSummary s = ToProto(r, ObjectiveMode::kSpectral, 4, false);
  EXPECT_EQ(s.selected().kp(), 4);
  EXPECT_EQ(s.selected().phi_s(), 0.001);
  EXPECT_EQ(s.selected().rule(), "rule");
  EXPECT_EQ(s.evaluations(), 80u);
  EXPECT_EQ(s.hypervolume(), 1e-5);
  EXPECT_EQ(s.reference_point().phi_s(), 0.007);
  EXPECT_EQ(s.generations(), 4u);
  EXPECT_FALSE(s.complete());
  EXPECT_EQ(s.pareto_points(), 2u);
  EXPECT_EQ(s.objective_mode(), "SPECTRAL");
  r.has_selected = false;
  EXPECT_FALSE(ToProto(r, ObjectiveMode::kTimeDomain, 0, true).has_selected());

  GenerationReport g;
  g.generation = 2;
  g.evaluations = 48;
  g.front = r.pareto;
  g.hypervolume = 2e-5;
  g.reference_point = {0.03, 0.008};
  g.elapsed_s = 0.25;
  const v1::ParetoFront front = ToProto(g);
  EXPECT_EQ(front.generation(), 2u);
  EXPECT_EQ(front.evaluations(), 48u);
  ASSERT_EQ(front.points_size(), 2);
  EXPECT_EQ(front.points(1).kd(), 6);
  EXPECT_EQ(front.points(0).y_s(), 0.004);
  EXPECT_EQ(front.reference_point().y_s(), 0.03);
  EXPECT_EQ(front.elapsed_s(), 0.25);
}

TEST(OptimisationConversion, CsvFilesReadBackExactly) {
  std::ostringstream pareto;
  WriteParetoCsv(pareto, {{0.1, 2, 3, 1.0 / 3, 2e-3, 0.1, 2, 3, 0.05, 16.5, 0.999, 0.02, 1500}});
  EXPECT_EQ(pareto.str(),
            "kp,ki,kd,y_s,phi_s,kp_yaw,ki_yaw,kd_yaw,least_damping_ratio,least_damping_hz,"
            "spectral_radius,max_stroke,max_coil_force\n"
            "0.1,2,3,0.3333333333333333,0.002,0.1,2,3,0.05,16.5,0.999,0.02,1500\n");
  std::ostringstream generations;
  WriteGenerationsCsv(generations, {{0, 16, 1e-5, 0.007, 0.002, 0.5}});
  EXPECT_EQ(generations.str(),
            "generation,evaluations,hypervolume,best_y_s,best_phi_s,elapsed_s\n"
            "0,16,1e-05,0.007,0.002,0.5\n");
}

TEST(OptimisationConversion, PaperExamplesAreThePapersStudy) {
  for (const auto& [file, delay] : {std::pair{"paper_optimisation_tau0.json", 0.0},
                                    std::pair{"paper_optimisation_tau30.json", 0.03}}) {
    std::ifstream in(std::string(RAILSTAB_SOURCE_DIR) + "/examples/" + file);
    std::stringstream text;
    text << in.rdbuf();
    const OptimisationConfig c = Validated(text.str());
    EXPECT_EQ(c.population, 2000) << file;
    EXPECT_EQ(c.generations, 100) << file;
    EXPECT_EQ(c.case_config.speed, 100) << file;
    EXPECT_EQ(c.case_config.duration, 8) << file;
    EXPECT_EQ(c.case_config.controller->delay, delay) << file;
    EXPECT_TRUE(c.case_config.controller->shared_gains) << file;
    EXPECT_EQ(c.kp_range.hi, 200) << file;
    EXPECT_EQ(c.objective_mode, ObjectiveMode::kTimeDomain) << file;
  }
}

// The designer's variants of the 30 ms case (docs/paper-study.md, "With a
// stability margin and over several track seeds"): each is the paper's case
// with the validation seeds, and each changes only what its name says.
TEST(OptimisationConversion, DesignerStudyExamplesChangeOnlyWhatTheySay) {
  auto read = [](const std::string& file) {
    std::ifstream in(std::string(RAILSTAB_SOURCE_DIR) + "/examples/" + file);
    EXPECT_TRUE(in) << file;
    std::stringstream text;
    text << in.rdbuf();
    return Validated(text.str());
  };
  const OptimisationConfig paper = read("paper_optimisation_tau30.json");
  struct Variant {
    const char* file;
    double margin, radius;
    bool separate, inertial;
    std::optional<double> stroke, coil;
  };
  const Variant variants[] = {
      {"paper_optimisation_tau30_margin.json", 0.05, 1, false, false, {}, {}},
      {"paper_optimisation_tau30_margin_separate.json", 0.05, 1, true, false, {}, {}},
      {"paper_optimisation_tau30_margin_radius.json", 0.05, 0.9999, false, false, {}, {}},
      {"paper_optimisation_tau30_margin_radius_loose.json", 0.05, 0.999999, false, false, {}, {}},
      {"paper_optimisation_tau30_inertial.json", 0, 1, false, true, {}, {}},
      {"paper_optimisation_tau30_inertial_limits.json", 0, 1, false, true, 0.025, 3000},
      {"paper_optimisation_tau30_inertial_limits_margin.json", 0.05, 1, false, true, 0.025, 3000},
  };
  for (const Variant& v : variants) {
    const OptimisationConfig c = read(v.file);
    EXPECT_EQ(c.population, paper.population) << v.file;
    EXPECT_EQ(c.generations, paper.generations) << v.file;
    EXPECT_EQ(c.seed, paper.seed) << v.file;
    EXPECT_EQ(c.objective_mode, paper.objective_mode) << v.file;
    EXPECT_EQ(c.case_config.speed, paper.case_config.speed) << v.file;
    EXPECT_EQ(c.case_config.duration, paper.case_config.duration) << v.file;
    EXPECT_EQ(c.case_config.controller->delay, paper.case_config.controller->delay) << v.file;
    EXPECT_EQ(c.case_config.track.spectrum.seed, paper.case_config.track.spectrum.seed) << v.file;
    EXPECT_EQ(c.kd_range.hi, paper.kd_range.hi) << v.file;
    EXPECT_TRUE(c.training_seeds.empty()) << v.file;
    EXPECT_EQ(c.validation_seeds.size(), 10u) << v.file;
    EXPECT_EQ(c.validation_seeds.front(), 101u) << v.file;
    EXPECT_EQ(c.min_damping_ratio, v.margin) << v.file;
    EXPECT_EQ(c.max_spectral_radius, v.radius) << v.file;
    EXPECT_EQ(c.separate_gains, v.separate) << v.file;
    EXPECT_EQ(c.case_config.actuator.model,
              v.inertial ? ActuatorModel::kInertial : ActuatorModel::kIdeal)
        << v.file;
    // The inertial runs take the actuator's defaults, the limits its
    // stroke_limit and coil_force_limit defaults.
    EXPECT_EQ(c.case_config.actuator.moving_mass, ActuatorConfig{}.moving_mass) << v.file;
    EXPECT_EQ(c.max_stroke, v.stroke) << v.file;
    EXPECT_EQ(c.max_coil_force, v.coil) << v.file;
    if (v.stroke) {
      EXPECT_EQ(*v.stroke, ActuatorConfig{}.stroke_limit) << v.file;
    }
    if (v.coil) {
      EXPECT_EQ(*v.coil, ActuatorConfig{}.coil_force_limit) << v.file;
    }
  }
}

}  // namespace
}  // namespace railstab::jobs
