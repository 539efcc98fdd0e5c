// Proto -> library config: omitted fields take the library's defaults,
// given fields are carried over, JSON errors and invalid values name the field.
#include "adapter/spec_conversion.h"

#include <gtest/gtest.h>

#include "adapter/spec_json.h"
#include "core/errors.h"

namespace railstab::jobs {
namespace {

LinearSimulationConfig Convert(const std::string& json) {
  const v1::JobSpec spec = ParseJobSpecJson(json);
  return ConvertLinearSimulation("linear_simulation", spec.linear_simulation());
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(SpecConversion, OmittedFieldsAreTheLibraryDefaults) {
  const LinearSimulationConfig config = Convert(R"({"linear_simulation": {}})");
  const LinearSimulationConfig defaults;
  const BogieParameters paper = BogieParameters::Paper();
  EXPECT_EQ(config.bogie.frame_mass, paper.frame_mass);
  EXPECT_EQ(config.bogie.lateral_creep_coefficient, paper.lateral_creep_coefficient);
  EXPECT_EQ(config.speed, defaults.speed);
  EXPECT_EQ(config.duration, defaults.duration);
  EXPECT_EQ(config.sample_time, defaults.sample_time);
  EXPECT_EQ(config.input_model, InputModel::kContact);
  EXPECT_EQ(config.track.source, TrackConfig::Source::kSpectrum);
  EXPECT_EQ(config.track.spectrum.seed, SpectralIrregularityConfig{}.seed);
  EXPECT_EQ(config.track.spectrum.max_wavelength, SpectralIrregularityConfig{}.max_wavelength);
  EXPECT_FALSE(config.controller.has_value());
  EXPECT_EQ(config.actuator.model, ActuatorModel::kIdeal);
  EXPECT_EQ(config.actuator.moving_mass, ActuatorConfig{}.moving_mass);
}

TEST(SpecConversion, ControllerDefaultsAreNotZero) {
  const LinearSimulationConfig config =
      Convert(R"({"linear_simulation": {"controller": {"lateral": {"kp": 188.627}}}})");
  ASSERT_TRUE(config.controller.has_value());
  const ControllerConfig defaults;
  EXPECT_EQ(config.controller->delay, defaults.delay);
  EXPECT_EQ(config.controller->measurement_scale_y, defaults.measurement_scale_y);
  EXPECT_TRUE(config.controller->shared_gains);
  EXPECT_EQ(config.controller->lateral.kp, 188.627);
  EXPECT_EQ(config.controller->lateral.ki, 0);
}

TEST(SpecConversion, GivenFieldsAreCarriedOverInBothNameStyles) {
  const LinearSimulationConfig config = Convert(R"({"linear_simulation": {
      "bogie": {"preset": "kalker_70kN", "frameMass": 2000, "conicity": 0.2},
      "speed": 80, "sampleTime": 0.002, "input_model": "PAPER",
      "track": {"spectrum": "GERMAN_HIGH", "seed": "7", "harmonics": 500},
      "controller": {"shared_gains": false, "yaw": {"kd": 2}, "delay": 0},
      "actuator": {"model": "INERTIAL", "natural_frequency_hz": 2.5}}})");
  EXPECT_EQ(config.bogie.frame_mass, 2000);
  EXPECT_EQ(config.bogie.conicity, 0.2);
  EXPECT_EQ(config.bogie.longitudinal_creep_coefficient,
            BogieParameters::Kalker70kN().longitudinal_creep_coefficient);
  EXPECT_EQ(config.speed, 80);
  EXPECT_EQ(config.sample_time, 0.002);
  EXPECT_EQ(config.input_model, InputModel::kPaper);
  EXPECT_EQ(config.track.spectrum.spectrum, IrregularitySpectrum::kGermanHigh);
  EXPECT_EQ(config.track.spectrum.seed, 7u);
  EXPECT_EQ(config.track.spectrum.harmonics, 500);
  EXPECT_FALSE(config.controller->shared_gains);
  EXPECT_EQ(config.controller->yaw.kd, 2);
  EXPECT_EQ(config.controller->delay, 0);
  EXPECT_EQ(config.actuator.model, ActuatorModel::kInertial);
  EXPECT_EQ(config.actuator.natural_frequency_hz, 2.5);
}

TEST(SpecConversion, TrackRowsAndTheirMistakes) {
  const LinearSimulationConfig config = Convert(
      R"({"linear_simulation": {"track": {"distance": [0, 1], "alignment": [0, 0.001]}}})");
  EXPECT_EQ(config.track.source, TrackConfig::Source::kTable);
  EXPECT_EQ(config.track.alignment[1], 0.001);
  EXPECT_NE(ErrorOf([] { Convert(R"({"linear_simulation": {"track": {"file": "t.csv"}}})"); })
                .find("linear_simulation.track.file"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              Convert(R"({"linear_simulation": {"track": {"seed": 3, "distance": [0, 1],
                          "alignment": [0, 0]}}})");
            }).find("linear_simulation.track"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              Convert(R"({"linear_simulation": {"track": {"distance": [0, 1], "alignment": [0]}}})");
            }).find("linear_simulation.track.distance"),
            std::string::npos);
}

TEST(SpecConversion, UnknownJsonFieldIsAnErrorNamingIt) {
  const std::string message =
      ErrorOf([] { ParseJobSpecJson(R"({"linear_simulation": {"sped": 3}})"); });
  EXPECT_NE(message.find("sped"), std::string::npos) << message;
}

TEST(SpecConversion, ValidationNamesTheFieldPath) {
  const ServiceLimits limits;
  const auto validate = [&](const std::string& json) {
    return ErrorOf([&] {
      ValidatedLinearSimulation("linear_simulation",
                                ParseJobSpecJson(json).linear_simulation(), limits);
    });
  };
  EXPECT_NE(validate(R"({"linear_simulation": {"bogie": {"frame_mass": -3}}})")
                .find("linear_simulation.bogie.frame_mass"),
            std::string::npos);
  EXPECT_NE(validate(R"({"linear_simulation": {"speed": "NaN"}})").find("linear_simulation.speed"),
            std::string::npos);
  EXPECT_NE(validate(R"({"linear_simulation": {"bogie": {"preset": "nope"}}})")
                .find("linear_simulation.bogie.preset"),
            std::string::npos);
}

TEST(SpecConversion, LimitsAreResourceExhausted) {
  ServiceLimits limits;
  limits.max_samples = 1000;
  const auto spec = ParseJobSpecJson(R"({"linear_simulation": {"duration": 1}})");
  EXPECT_THROW(ValidatedLinearSimulation("linear_simulation", spec.linear_simulation(), limits),
               ResourceExhausted);
  limits.max_samples = 1001;  // 1 s at 1 ms: samples 0..1000
  EXPECT_NO_THROW(ValidatedLinearSimulation("linear_simulation", spec.linear_simulation(), limits));
}

TEST(SpecConversion, InnerLoopAndItsGainsAreCarriedOver) {
  const LinearSimulationConfig c = Convert(R"({"linear_simulation": {"actuator": {
      "model": "INERTIAL", "inner_loop": "PHASE_LAG", "phase_lag_gain": 7,
      "phase_lag_omega1": 31}}})");
  EXPECT_EQ(c.actuator.inner_loop, InnerLoop::kPhaseLag);
  EXPECT_EQ(c.actuator.phase_lag_gain, 7);
  EXPECT_EQ(c.actuator.phase_lag_omega1, 31);
  const LinearSimulationConfig i = Convert(R"({"linear_simulation": {"actuator": {
      "model": "INERTIAL", "innerLoop": "INTEGRAL", "integralGain": 250}}})");
  EXPECT_EQ(i.actuator.inner_loop, InnerLoop::kIntegral);
  EXPECT_EQ(i.actuator.integral_gain, 250);
  EXPECT_EQ(Convert(R"({"linear_simulation": {}})").actuator.inner_loop, InnerLoop::kDirect);
}

TEST(SpecConversion, AGainOfAnotherInnerLoopIsRefusedByName) {
  const std::string message = ErrorOf([] {
    Convert(R"({"linear_simulation": {"actuator": {"model": "INERTIAL",
        "integral_gain": 250}}})");
  });
  EXPECT_NE(message.find("linear_simulation.actuator.integral_gain is not used when "
                         "linear_simulation.actuator.inner_loop is DIRECT"),
            std::string::npos)
      << message;
}

TEST(SpecConversion, GainsAndDelayBeyondTheirBoundsNameFieldValueAndBound) {
  const ServiceLimits limits;
  const auto validate = [&](const std::string& json) -> std::pair<std::string, bool> {
    try {
      ValidatedLinearSimulation("linear_simulation", ParseJobSpecJson(json).linear_simulation(),
                                limits);
    } catch (const ResourceExhausted& e) {
      return {e.what(), true};
    } catch (const std::exception& e) {
      return {e.what(), false};
    }
    return {"", false};
  };
  const auto [gain, gain_limit] = validate(
      R"({"linear_simulation": {"controller": {"lateral": {"kp": 1e306}}}})");
  EXPECT_FALSE(gain_limit);
  EXPECT_NE(gain.find("linear_simulation.controller.lateral.kp"), std::string::npos) << gain;
  EXPECT_NE(gain.find("1e+306"), std::string::npos) << gain;
  EXPECT_NE(gain.find("100000000"), std::string::npos) << gain;
  const auto [delay, delay_limit] = validate(
      R"({"linear_simulation": {"sample_time": 0.001, "controller": {"delay": 2.0}}})");
  EXPECT_TRUE(delay_limit);
  EXPECT_NE(delay.find("linear_simulation.controller.delay"), std::string::npos) << delay;
  EXPECT_NE(delay.find("2000"), std::string::npos) << delay;
  EXPECT_NE(delay.find("250"), std::string::npos) << delay;
}

}  // namespace
}  // namespace railstab::jobs
