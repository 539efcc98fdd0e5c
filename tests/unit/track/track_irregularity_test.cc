// Checks of the track alignment irregularity against closed forms and
// independent numerics (references independent of the code under test).
#include "track/track_irregularity.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"

namespace railstab {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;
constexpr double kOmegaC = 0.8246;
constexpr double kOmegaR = 0.0206;
constexpr double kALow = 2.119e-7;

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InvalidArgument";
  return {};
}

double Simpson(IrregularitySpectrum spectrum, double lo, double hi, int intervals) {
  const double h = (hi - lo) / intervals;
  double sum = GermanAlignmentPsd(spectrum, lo) + GermanAlignmentPsd(spectrum, hi);
  for (int i = 1; i < intervals; ++i) {
    sum += (i % 2 == 1 ? 4.0 : 2.0) * GermanAlignmentPsd(spectrum, lo + i * h);
  }
  return sum * h / 3.0;
}

double Variance(const std::vector<double>& y) {
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double sum = 0.0;
  for (double v : y) sum += (v - mean) * (v - mean);
  return sum / static_cast<double>(y.size());
}

// ----------------------------------------------------------------- spectrum

TEST(GermanSpectrumTest, PsdAtHandComputedPoints) {
  // Evaluated with exact rational arithmetic from the spectrum's published constants:
  // at W = W_c, S = A / (2 (W_c^2 + W_r^2)); at W = 0, S = A / W_r^2;
  // high spectrum at W = 1 rad/m, S = A W_c^2 / ((1 + W_r^2)(1 + W_c^2)).
  const auto low = IrregularitySpectrum::kGermanLow;
  EXPECT_NEAR(GermanAlignmentPsd(low, kOmegaC), 1.5571962366498532e-07, 1e-21);
  EXPECT_NEAR(GermanAlignmentPsd(low, 0.0), 4.993401828636063e-04, 1e-17);
  EXPECT_NEAR(GermanAlignmentPsd(IrregularitySpectrum::kGermanHigh, 1.0), 2.478039476627485e-07,
              1e-21);
  EXPECT_EQ(GermanAlignmentPsd(low, -0.3), GermanAlignmentPsd(low, 0.3));
}

TEST(GermanSpectrumTest, VarianceMatchesSimpsonIntegration) {
  struct Band {
    double lo, hi;
  };
  const Band bands[] = {{2 * kPi / 120, 2 * kPi}, {0.0, 0.1}, {0.5, 3.0}, {1e-3, 1.2e-3}};
  for (auto spectrum : {IrregularitySpectrum::kGermanLow, IrregularitySpectrum::kGermanHigh}) {
    for (const Band& b : bands) {
      const double numeric = Simpson(spectrum, b.lo, b.hi, 1'000'000);
      EXPECT_NEAR(GermanAlignmentVariance(spectrum, b.lo, b.hi), numeric, 1e-10 * numeric)
          << "band [" << b.lo << ", " << b.hi << "]";
    }
  }
}

TEST(GermanSpectrumTest, VarianceOverHalfLineMatchesClosedForm) {
  // Integral over [0, inf) of 1/((W^2 + r^2)(W^2 + c^2)) is pi / (2 r c (r + c)).
  const double expected =
      kALow * kOmegaC * kOmegaC * kPi / (2 * kOmegaR * kOmegaC * (kOmegaR + kOmegaC));
  const double total = GermanAlignmentVariance(IrregularitySpectrum::kGermanLow, 0.0,
                                               std::numeric_limits<double>::infinity());
  EXPECT_NEAR(total, expected, 1e-13 * expected);
}

// The library computes atan itself; check it against libm over 8 decades.
TEST(GermanSpectrumTest, VarianceMatchesAtanFormulaWithLibmAtan) {
  const double k = kALow * kOmegaC * kOmegaC / (kOmegaC * kOmegaC - kOmegaR * kOmegaR);
  for (double w = 1e-4; w < 1e4; w *= 1.37) {
    const double expected =
        k * (std::atan(w / kOmegaR) / kOmegaR - std::atan(w / kOmegaC) / kOmegaC);
    EXPECT_NEAR(GermanAlignmentVariance(IrregularitySpectrum::kGermanLow, 0.0, w), expected,
                2e-15 * expected)
        << "w = " << w;
    EXPECT_NEAR(GermanAlignmentVariance(IrregularitySpectrum::kGermanLow, -w, 0.0), expected,
                2e-15 * expected)
        << "w = " << w;
  }
}

TEST(GermanSpectrumTest, ParsesSpectrumNames) {
  EXPECT_EQ(ParseIrregularitySpectrum("track.spectrum", "GERMAN_LOW"),
            IrregularitySpectrum::kGermanLow);
  EXPECT_EQ(ParseIrregularitySpectrum("track.spectrum", "GERMAN_HIGH"),
            IrregularitySpectrum::kGermanHigh);
  const std::string msg = ErrorOf([] { ParseIrregularitySpectrum("track.spectrum", "german"); });
  EXPECT_THAT(msg, HasSubstr("track.spectrum"));
  EXPECT_THAT(msg, HasSubstr("GERMAN_LOW, GERMAN_HIGH"));
  EXPECT_THAT(msg, HasSubstr("'german'"));
}

// ---------------------------------------------------------------- synthesis

TEST(SpectralIrregularityTest, TheoreticalVarianceEqualsBandIntegral) {
  SpectralIrregularityConfig c;
  const double band = GermanAlignmentVariance(c.spectrum, 2 * kPi / 120, 2 * kPi);
  EXPECT_NEAR(SpectralIrregularity(c).TheoreticalVariance(), band, 1e-12 * band);

  c = {.spectrum = IrregularitySpectrum::kGermanHigh,
       .seed = 9,
       .min_wavelength = 0.5,
       .max_wavelength = 50.0,
       .amplitude_scale = 0.3,
       .harmonics = 777};
  const double band2 = GermanAlignmentVariance(c.spectrum, 2 * kPi / 50, 2 * kPi / 0.5);
  EXPECT_NEAR(SpectralIrregularity(c).TheoreticalVariance(), 0.09 * band2, 1e-12 * band2);
}

TEST(SpectralIrregularityTest, SampleVarianceOfLongRealisationMatchesBandIntegral) {
  for (std::uint64_t seed : {1u, 2u}) {
    SpectralIrregularityConfig c;
    c.seed = seed;
    const std::vector<double> y = SpectralIrregularity(c).Sample(0.0, 0.25, 80'001);  // 20 km
    const double band = GermanAlignmentVariance(c.spectrum, 2 * kPi / 120, 2 * kPi);
    EXPECT_NEAR(Variance(y), band, 0.02 * band) << "seed " << seed;
  }
}

// A band whose bin centres are whole multiples of the bin width dW makes the
// signal periodic in L = 2 pi / dW; an M-point DFT over L then isolates every
// harmonic exactly. lambda in [1, 121] m with 1980 harmonics: W_lo = 16.5 dW,
// so bin k is centred on (17 + k) dW and L = 1980 * 121 / 120 m.
TEST(SpectralIrregularityTest, HarmonicsSitAtBinCentresWithPsdAmplitudesAndSeededPhases) {
  SpectralIrregularityConfig c{
      .seed = 77, .min_wavelength = 1.0, .max_wavelength = 121.0, .harmonics = 1980};
  const SpectralIrregularity track(c);
  const double period = 1980.0 * 121.0 / 120.0;
  const double d_omega = 2 * kPi / period;
  const int m = 8192;
  const std::vector<double> y = track.Sample(0.0, period / m, m);

  std::vector<std::complex<double>> twiddle(m);
  for (int j = 0; j < m; ++j) twiddle[j] = std::polar(1.0, -2 * kPi * j / m);
  std::mt19937_64 rng(c.seed);
  double worst_amplitude = 0.0, worst_phase = 0.0;
  for (int k = 0; k < c.harmonics; ++k) {
    const int index = 17 + k;
    std::complex<double> sum = 0.0;
    for (int j = 0; j < m; ++j) sum += y[j] * twiddle[(static_cast<long>(index) * j) % m];
    const std::complex<double> coefficient = sum * (2.0 / m);
    // Amplitude from the PSD at the bin centre (not from the closed-form bin
    // integral the code uses): a^2 / 2 = S(W_k) dW (1 + O(dW^2 S'' / S)), < 0.1% here.
    const double expected =
        std::sqrt(2.0 * GermanAlignmentPsd(c.spectrum, index * d_omega) * d_omega);
    worst_amplitude = std::max(worst_amplitude, std::abs(std::abs(coefficient) / expected - 1));
    const double phase = (static_cast<double>(rng() >> 11) * 0x1.0p-53) * 2 * kPi;
    const double dphi = std::remainder(std::arg(coefficient) - phase, 2 * kPi);
    worst_phase = std::max(worst_phase, std::abs(dphi));
  }
  EXPECT_LT(worst_amplitude, 2e-3);
  EXPECT_LT(worst_phase, 1e-9);

  const double sd = std::sqrt(track.TheoreticalVariance());
  for (double s : {0.0, 3.7, 812.25}) {
    EXPECT_NEAR(track.Alignment(s + period), track.Alignment(s), 1e-10 * sd) << "s = " << s;
  }
}

// One harmonic: a cosine at the band centre with a = sqrt(2 * band integral),
// checked against libm's cos (the library uses its own sin/cos).
TEST(SpectralIrregularityTest, SingleHarmonicIsCosineAtBandCentre) {
  SpectralIrregularityConfig c{
      .seed = 5, .min_wavelength = 2.0, .max_wavelength = 20.0, .harmonics = 1};
  const SpectralIrregularity track(c);
  const double omega = 0.5 * (2 * kPi / 20 + 2 * kPi / 2);
  const double amplitude = std::sqrt(2 * track.TheoreticalVariance());
  EXPECT_NEAR(amplitude, std::sqrt(2 * Simpson(c.spectrum, 2 * kPi / 20, 2 * kPi / 2, 100'000)),
              1e-9 * amplitude);
  const double phase = (static_cast<double>(std::mt19937_64(5)() >> 11) * 0x1.0p-53) * 2 * kPi;
  const std::vector<double> y = track.Sample(-40.0, 0.01, 8001);
  for (int i = 0; i <= 8000; ++i) {
    const double s = -40.0 + i * 0.01;
    const double expected = amplitude * std::cos(omega * s + phase);
    ASSERT_NEAR(track.Alignment(s), expected, 2e-13 * amplitude) << "s = " << s;
    ASSERT_NEAR(y[i], expected, 2e-13 * amplitude) << "s = " << s;
  }
}

TEST(SpectralIrregularityTest, SameSeedGivesIdenticalSamplesOtherSeedDiffers) {
  SpectralIrregularityConfig c;
  c.seed = 42;
  const SpectralIrregularity a(c), b(c);
  c.seed = 43;
  const SpectralIrregularity other(c);
  const std::vector<double> ya = a.Sample(-10.0, 0.2, 8001);
  const std::vector<double> yb = b.Sample(-10.0, 0.2, 8001);
  const std::vector<double> yo = other.Sample(-10.0, 0.2, 8001);
  const double sd = std::sqrt(a.TheoreticalVariance());
  int differing = 0;
  for (std::size_t i = 0; i < ya.size(); ++i) {
    EXPECT_EQ(ya[i], yb[i]) << "i = " << i;
    if (std::abs(ya[i] - yo[i]) > 1e-3 * sd) ++differing;
  }
  EXPECT_GT(differing, 7900);
  EXPECT_EQ(a.Alignment(123.4), b.Alignment(123.4));
}

TEST(SpectralIrregularityTest, SampleEqualsAlignmentPointwise) {
  SpectralIrregularityConfig c;
  c.spectrum = IrregularitySpectrum::kGermanHigh;
  const SpectralIrregularity track(c);
  const double sd = std::sqrt(track.TheoreticalVariance());
  struct Grid {
    double s0, ds;
    std::size_t n;
  };
  // Exact grids near and far from the origin, an inexact step, a partial block.
  const Grid grids[] = {{-37.5, 0.25, 8001}, {1e5, 0.125, 700}, {3.0, 0.1, 3001}, {0.0, -1.5, 5}};
  for (const Grid& g : grids) {
    const std::vector<double> y = track.Sample(g.s0, g.ds, g.n);
    ASSERT_EQ(y.size(), g.n);
    double worst = 0.0;
    for (std::size_t i = 0; i < g.n; ++i) {
      worst =
          std::max(worst, std::abs(y[i] - track.Alignment(g.s0 + static_cast<double>(i) * g.ds)));
    }
    EXPECT_LT(worst, 1e-12 * sd) << "grid s0 = " << g.s0 << ", ds = " << g.ds;
  }
  EXPECT_TRUE(track.Sample(0.0, 1.0, 0).empty());
}

// The chirp-z sampling the vehicle's fine track grid uses: the sum over the
// harmonics reorganised into FFTs, so it can only agree with the direct sums
// to rounding. Against Sample() everywhere and the pointwise Value() (both
// checked against libm's cos above) on grids of the vehicle's size, near and
// far from the origin, with a scale, backwards, and with few harmonics.
TEST(SpectralIrregularityTest, FastSampleEqualsTheDirectSumsToRounding) {
  struct Case {
    int harmonics;
    double s0, ds, scale;
    std::size_t n;
  };
  const Case cases[] = {{2000, -5.0, 0.025, 1.0, 36'400}, {2000, 1e4, 0.025, 1.0, 20'000},
                        {2000, 3.0, -0.1, 2.5, 9'001},    {3, -1.0, 0.01, 1.0, 200'000},
                        {4000, 0.0, 0.3, 1.0, 70'000}};
  for (const Case& k : cases) {
    SpectralIrregularityConfig c;
    c.harmonics = k.harmonics;
    c.amplitude_scale = k.scale;
    const SpectralIrregularity track(c);
    const double sd = std::sqrt(track.TheoreticalVariance());
    const std::vector<double> fast = track.FastSample(k.s0, k.ds, k.n);
    const std::vector<double> direct = track.Sample(k.s0, k.ds, k.n);
    ASSERT_EQ(fast.size(), k.n);
    double worst = 0;
    for (std::size_t i = 0; i < k.n; ++i) worst = std::max(worst, std::abs(fast[i] - direct[i]));
    EXPECT_LT(worst, 1e-11 * sd) << k.harmonics << " harmonics from s0 = " << k.s0;
    for (std::size_t i = 0; i < k.n; i += 997) {
      const double s = k.s0 + static_cast<double>(i) * k.ds;
      ASSERT_NEAR(fast[i], track.Alignment(s), 1e-11 * sd) << "s = " << s;
    }
  }
  // A short grid is Sample() itself.
  const SpectralIrregularity track{SpectralIrregularityConfig{}};
  EXPECT_EQ(track.FastSample(2.0, 0.5, 50), track.Sample(2.0, 0.5, 50));
}

TEST(SpectralIrregularityTest, AmplitudeScaleScalesSignalExactly) {
  SpectralIrregularityConfig c;
  const SpectralIrregularity unit(c);
  c.amplitude_scale = 0.3;
  const SpectralIrregularity scaled(c);
  c.amplitude_scale = 0.0;
  const SpectralIrregularity off(c);
  const std::vector<double> y1 = unit.Sample(0.0, 0.5, 3000);
  const std::vector<double> y3 = scaled.Sample(0.0, 0.5, 3000);
  const std::vector<double> y0 = off.Sample(0.0, 0.5, 3000);
  for (std::size_t i = 0; i < y1.size(); ++i) {
    EXPECT_EQ(y3[i], 0.3 * y1[i]);
    EXPECT_EQ(y0[i], 0.0);
  }
  EXPECT_EQ(scaled.Alignment(17.0), 0.3 * unit.Alignment(17.0));
}

// ---------------------------------------------------------------- tabulated

TEST(TabulatedIrregularityTest, InterpolationExactOnLinearFunctionAndAtNodes) {
  const std::vector<double> d = {-12.5, -3.0, 0.0, 0.7, 9.25, 40.0};
  auto line = [](double s) { return 0.003 - 0.0007 * s; };
  std::vector<double> a;
  for (double s : d) a.push_back(line(s));
  const TabulatedIrregularity table(d, a);
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(table.Alignment(d[i]), a[i]);
  for (double s = -12.5; s <= 40.0; s += 0.37) {
    EXPECT_NEAR(table.Alignment(s), line(s), 1e-16) << "s = " << s;
  }
  const TabulatedIrregularity bumpy({0.0, 1.0, 3.0}, {0.0, 2e-3, -1e-3});
  EXPECT_EQ(bumpy.Alignment(1.0), 2e-3);
  EXPECT_NEAR(bumpy.Alignment(2.5), 2e-3 + 0.75 * (-3e-3), 1e-18);
  EXPECT_EQ(bumpy.Alignment(-1.0), 0.0);  // end values held outside
  EXPECT_EQ(bumpy.Alignment(5.0), -1e-3);
  EXPECT_EQ(bumpy.first_distance(), 0.0);
  EXPECT_EQ(bumpy.last_distance(), 3.0);
}

TEST(TabulatedIrregularityTest, FromCsvToleratesWhitespaceCrlfAndTrailingBlankLines) {
  const TabulatedIrregularity t = TabulatedIrregularity::FromCsv(
      "\xEF\xBB\xBF distance , alignment \r\n-2.5, 0.001\r\n0,+2e-3\r\n 4 ,-1e-3\r\n\r\n  \n");
  EXPECT_EQ(t.first_distance(), -2.5);
  EXPECT_EQ(t.last_distance(), 4.0);
  EXPECT_EQ(t.Alignment(0.0), 2e-3);
  EXPECT_EQ(t.Alignment(4.0), -1e-3);
  const TabulatedIrregularity plain =
      TabulatedIrregularity::FromCsv("distance,alignment\n0,1\n1,2");
  EXPECT_EQ(plain.Alignment(0.5), 1.5);
}

TEST(TabulatedIrregularityTest, RequireCoversStatesBothRanges) {
  const TabulatedIrregularity t({-2.5, 0.0, 4.0}, {0.0, 0.0, 0.0});
  t.RequireCovers(-2.5, 4.0, "track.file");
  EXPECT_THAT(ErrorOf([&] { t.RequireCovers(-3.0, 1.0, "track.file"); }),
              HasSubstr("track.file covers distance [-2.5, 4] m, but the run needs [-3, 1] m"));
  EXPECT_THAT(
      ErrorOf([&] { t.RequireCovers(0.0, 4.5, "job.track.file"); }),
      HasSubstr("job.track.file covers distance [-2.5, 4] m, but the run needs [0, 4.5] m"));
}

// --------------------------------------------------------------- validation

TEST(IrregularityValidationTest, EachBadSpectralFieldHasItsOwnMessage) {
  auto message = [](auto mutate) {
    SpectralIrregularityConfig c;
    mutate(c);
    return ErrorOf([&] { c.Validate("track"); });
  };
  using C = SpectralIrregularityConfig;
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  EXPECT_THAT(message([](C& c) { c.min_wavelength = -1; }),
              HasSubstr("track.min_wavelength must be > 0, got -1"));
  EXPECT_THAT(message([&](C& c) { c.min_wavelength = nan; }),
              HasSubstr("track.min_wavelength must be a finite number"));
  EXPECT_THAT(message([](C& c) { c.max_wavelength = 0.5; }),
              HasSubstr("track.max_wavelength must be > track.min_wavelength (1), got 0.5"));
  EXPECT_THAT(message([&](C& c) { c.max_wavelength = inf; }),
              HasSubstr("track.max_wavelength must be a finite number, got inf"));
  EXPECT_THAT(message([](C& c) { c.amplitude_scale = -0.5; }),
              HasSubstr("track.amplitude_scale must be >= 0, got -0.5"));
  EXPECT_THAT(message([&](C& c) { c.amplitude_scale = nan; }),
              HasSubstr("track.amplitude_scale must be a finite number"));
  EXPECT_THAT(message([](C& c) { c.harmonics = 0; }),
              HasSubstr("track.harmonics must be in [1, 100000], got 0"));
  EXPECT_THAT(message([](C& c) { c.harmonics = 100001; }),
              HasSubstr("track.harmonics must be in [1, 100000], got 100001"));
  EXPECT_THAT(message([](C& c) { c.spectrum = static_cast<IrregularitySpectrum>(7); }),
              HasSubstr("track.spectrum must be GERMAN_LOW or GERMAN_HIGH"));
  SpectralIrregularityConfig bad;
  bad.harmonics = -3;
  EXPECT_THAT(ErrorOf([&] { SpectralIrregularity track(bad); }), HasSubstr("harmonics"));
  SpectralIrregularityConfig ok;
  ok.harmonics = 100000;
  EXPECT_NO_THROW(ok.Validate("track"));
}

TEST(IrregularityValidationTest, EachBadTableHasItsOwnMessage) {
  auto table = [](std::vector<double> d, std::vector<double> a) {
    return ErrorOf([&] { TabulatedIrregularity t(d, a, "track.file"); });
  };
  const double nan = std::nan("");
  EXPECT_THAT(table({0.0}, {0.0}), HasSubstr("track.file must have at least 2 rows, got 1"));
  EXPECT_THAT(table({0.0, 1.0}, {0.0}), HasSubstr("track.file: 2 distance values but 1"));
  EXPECT_THAT(table({0.0, nan}, {0.0, 0.0}),
              HasSubstr("track.file row 2: distance must be a finite number, got nan"));
  EXPECT_THAT(table({0.0, 1.0}, {0.0, -HUGE_VAL}),
              HasSubstr("track.file row 2: alignment must be a finite number, got -inf"));
  EXPECT_THAT(table({0.0, 1.0, 2.0, 2.5, 3.0, 3.2, 3.1}, std::vector<double>(7, 0.0)),
              HasSubstr("track.file row 7: distance must be strictly increasing "
                        "(got 3.1 after 3.2)"));
  EXPECT_THAT(table({0.0, 1.0, 1.0}, {0.0, 0.0, 0.0}),
              HasSubstr("track.file row 3: distance must be strictly increasing (got 1 after 1)"));
}

// The reader's own cases are in track_csv_test.cc; FromCsv passes `field`
// through and counts lines of the text.
TEST(IrregularityValidationTest, EachBadCsvHasItsOwnMessage) {
  auto csv = [](const char* text) {
    return ErrorOf([&] { TabulatedIrregularity::FromCsv(text, "track.file"); });
  };
  EXPECT_THAT(csv(" \r\n\n"), HasSubstr("track.file is empty"));
  EXPECT_THAT(csv("s,y\n0,0\n1,0\n"),
              HasSubstr("track.file line 1: header must be 'distance' then one or more of alignment, vertical, cross_level, gauge, each at most once (e.g. 'distance,alignment'), got 's,y'"));
  EXPECT_THAT(csv("distance,alignment,cant\n0,0,0\n1,0,0\n"),
              HasSubstr("header must be 'distance' then one or more of alignment, vertical, cross_level, gauge, each at most once (e.g. 'distance,alignment'), got 'distance,alignment,cant'"));
  EXPECT_THAT(csv("distance,alignment\n0,0\n"),
              HasSubstr("track.file must have at least 2 rows, got 1"));
  EXPECT_THAT(csv("distance,alignment\n0,0\n1\n"),
              HasSubstr("track.file line 3: expected 2 columns (distance,alignment), got 1"));
  EXPECT_THAT(csv("distance,alignment\n0,0\n1,0,5\n"),
              HasSubstr("track.file line 3: expected 2 columns (distance,alignment), got 3"));
  EXPECT_THAT(csv("distance,alignment\n0,0\n1,0\n2x,0\n"),
              HasSubstr("track.file line 4: column distance: cannot parse '2x' as a number"));
  EXPECT_THAT(csv("distance,alignment\n0,0\n1, \n"),
              HasSubstr("track.file line 3: column alignment: cannot parse '' as a number"));
  EXPECT_THAT(
      csv("distance,alignment\n0,1e999\n1,0\n"),
      HasSubstr("line 2: column alignment: cannot parse '1e999' as a number (out of range)"));
  EXPECT_THAT(csv("distance,alignment\n0,0\n1,nan\n"),
              HasSubstr("track.file line 3: alignment must be a finite number, got nan"));
  EXPECT_THAT(csv("distance,alignment\n0,0\n-1,0\n"),
              HasSubstr("track.file line 3: distance must be strictly increasing "
                        "(got -1 after 0 on line 2)"));
  // Blank and comment lines are skipped (and counted).
  const TabulatedIrregularity t =
      TabulatedIrregularity::FromCsv("distance,alignment\n0,0\n\n# x\n1,0\n", "track.file");
  EXPECT_EQ(t.last_distance(), 1.0);
}

}  // namespace
}  // namespace railstab
