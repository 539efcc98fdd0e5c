// The bogie presets, parsed from data/presets/bogie/*.csv (embedded at build
// time), against the values the C++ literals held before, and the strict
// parser's errors.
#include <string>
#include <string_view>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "model/bogie_preset.h"

namespace railstab {
namespace {

using ::testing::HasSubstr;

// The independent reference: the paper's printed values (Cheng et al.,
// Appendix) and, where the paper gives none, the defaults of
// docs/deviations.md, copied from the C++ literals the presets replaced.
BogieParameters PrintedPaperValues() {
  BogieParameters p;
  p.frame_mass = 2328;
  p.wheelset_mass = 1639;
  p.frame_yaw_inertia = 4080;
  p.wheelset_yaw_inertia = 822;
  p.primary_longitudinal_stiffness = 1.2e8;
  p.primary_lateral_stiffness = 1.25e7;
  p.secondary_longitudinal_stiffness = 6.65e4;
  p.secondary_lateral_stiffness = 6.65e4;
  p.secondary_longitudinal_damping = 3.3e5;
  p.secondary_lateral_damping = 1.5e4;
  p.primary_half_spacing = 1.0;
  p.secondary_half_spacing = 0.95;
  p.half_wheelbase = 1.25;
  p.wheel_radius = 0.46;
  p.conicity = 0.18;
  p.contact_half_distance = 0.7465;
  p.longitudinal_creep_coefficient = 2.0e7;
  p.lateral_creep_coefficient = 2.0e7;
  p.gravitational_lateral_stiffness = 0;
  p.gravitational_yaw_stiffness = 0;
  p.actuator_lever_arm = 1.8;
  return p;
}

// Field by field and bit for bit (EXPECT_EQ on doubles), named on failure.
void ExpectSame(const BogieParameters& a, const BogieParameters& b) {
  ASSERT_EQ(BogiePresetFields().size(), 21u);
  for (const BogiePresetField& f : BogiePresetFields()) {
    EXPECT_EQ(a.*f.member, b.*f.member) << f.name;
  }
}

TEST(BogiePreset, PaperIsThePrintedValues) {
  ExpectSame(BogieParameters::Paper(), PrintedPaperValues());
  ExpectSame(BogieParameters::FromPreset("bogie.preset", "paper"), PrintedPaperValues());
  ExpectSame(BogieParameters::FromPreset("bogie.preset", ""), PrintedPaperValues());
}

TEST(BogiePreset, StructDefaultsAreThePaperPreset) {
  ExpectSame(BogieParameters{}, BogieParameters::Paper());
}

TEST(BogiePreset, KalkerDiffersOnlyInTheCreepCoefficients) {
  BogieParameters expected = PrintedPaperValues();
  expected.longitudinal_creep_coefficient = 1.14e7;  // Hertz-Kalker at 70 kN
  expected.lateral_creep_coefficient = 1.03e7;
  ExpectSame(BogieParameters::Kalker70kN(), expected);
  ExpectSame(BogieParameters::FromPreset("bogie.preset", "kalker_70kN"), expected);
}

TEST(BogiePreset, NamesAndUnknownName) {
  EXPECT_EQ(BogieParameters::PresetNames(),
            (std::vector<std::string_view>{"paper", "kalker_70kN"}));
  try {
    BogieParameters::FromPreset("bogie.preset", "nope");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "bogie.preset must be one of \"paper\", \"kalker_70kN\", got \"nope\"");
  }
}

// A valid file of every field, with `edit` applied to its text.
std::string PaperText() {
  std::string text = "# railstab bogie preset v1\nfield,value,unit,source\n";
  const BogieParameters p = PrintedPaperValues();
  for (const BogiePresetField& f : BogiePresetFields()) {
    text += std::string(f.name) + "," + std::to_string(p.*f.member) + "," + std::string(f.unit) +
            ",test, with a comma\n";
  }
  return text;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseBogiePreset("test", text);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "no error";
}

TEST(BogiePresetParser, AcceptsAValidFile) {
  const BogieParameters p = ParseBogiePreset("test", PaperText());
  EXPECT_EQ(p.frame_mass, 2328);
  EXPECT_EQ(p.conicity, 0.18);
}

TEST(BogiePresetParser, RejectsAWrongVersionOrHeader) {
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "preset v1", "preset v2")),
              HasSubstr("bogie preset \"test\" line 1: expected \"# railstab bogie preset v1\""));
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "field,value,unit,source", "field,value,unit")),
              HasSubstr("bogie preset \"test\" line 2: expected the header"));
}

TEST(BogiePresetParser, RejectsAnUnknownField) {
  EXPECT_THAT(ErrorOf(PaperText() + "bogie_colour,1,-,test\n"),
              HasSubstr("bogie preset \"test\" line 24: unknown field \"bogie_colour\""));
}

TEST(BogiePresetParser, RejectsAMissingField) {
  const std::string text = PaperText();
  const auto at = text.find("conicity,");
  const std::string without = text.substr(0, at) + text.substr(text.find('\n', at) + 1);
  EXPECT_THAT(ErrorOf(without), HasSubstr("bogie preset \"test\": field \"conicity\" is missing"));
}

TEST(BogiePresetParser, RejectsAWrongUnit) {
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "wheel_radius,0.460000,m,", "wheel_radius,460,mm,")),
              HasSubstr("bogie preset \"test\" line 16: field \"wheel_radius\": unit must be "
                        "\"m\", got \"mm\""));
}

TEST(BogiePresetParser, RejectsANonNumber) {
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "frame_mass,2328.000000", "frame_mass,2328kg")),
              HasSubstr("bogie preset \"test\" line 3: field \"frame_mass\": value \"2328kg\" is "
                        "not a number"));
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "frame_mass,2328.000000", "frame_mass,")),
              HasSubstr("line 3: field \"frame_mass\": value \"\" is not a number"));
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "frame_mass,2328.000000", "frame_mass,inf")),
              HasSubstr("line 3: field \"frame_mass\": value \"inf\" is not a number"));
}

TEST(BogiePresetParser, RejectsADuplicate) {
  EXPECT_THAT(ErrorOf(PaperText() + "conicity,0.2,-,test\n"),
              HasSubstr("bogie preset \"test\" line 24: field \"conicity\" appears twice "
                        "(first on line 17)"));
}

TEST(BogiePresetParser, RejectsAShortRowAndAnEmptySource) {
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "conicity,0.180000,-,test, with a comma",
                              "conicity,0.18")),
              HasSubstr("line 17: expected field,value,unit,source"));
  EXPECT_THAT(ErrorOf(Replace(PaperText(), "conicity,0.180000,-,test, with a comma",
                              "conicity,0.18,-,")),
              HasSubstr("line 17: field \"conicity\": the source is empty"));
}

}  // namespace
}  // namespace railstab
