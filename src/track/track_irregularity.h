// Lateral alignment irregularity of the track, y_t(s), as a function of the
// distance s along the track (m). Positive y_t is to the same side as positive
// lateral displacement of the bogie (docs/track-irregularity.md).
//
// Two sources:
//  - SpectralIrregularity: the German high-speed alignment spectrum (low or
//    high interference), synthesised as a sum of harmonics with uniformly
//    random phases drawn from a seed, over a wavelength band.
//  - TabulatedIrregularity: rows (distance, alignment) from a file, linearly
//    interpolated.
// Both are immutable after construction and safe to share between threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace railstab {

enum class IrregularitySpectrum { kGermanLow, kGermanHigh };

// One-sided PSD of the German alignment spectrum, m^2/(rad/m), at spatial
// angular frequency omega (rad/m):
//   S_a(W) = A_a W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2)),
// A_a = 2.119e-7 m rad (low) or 6.125e-7 m rad (high), W_c = 0.8246 rad/m,
// W_r = 0.0206 rad/m.
double GermanAlignmentPsd(IrregularitySpectrum spectrum, double omega);

// Closed-form integral of GermanAlignmentPsd over [omega_lo, omega_hi] (m^2).
double GermanAlignmentVariance(IrregularitySpectrum spectrum, double omega_lo,
                               double omega_hi);

// Parses "GERMAN_LOW" / "GERMAN_HIGH"; throws InvalidArgument naming `field`.
IrregularitySpectrum ParseIrregularitySpectrum(std::string_view field, std::string_view name);

class TrackIrregularity {
 public:
  virtual ~TrackIrregularity() = default;
  // Alignment y_t(s), m.
  virtual double Alignment(double s) const = 0;
  // y_t at s0 + i * ds for i = 0..n-1; same values as Alignment(), faster.
  virtual std::vector<double> Sample(double s0, double ds, std::size_t n) const;
};

struct SpectralIrregularityConfig {
  IrregularitySpectrum spectrum = IrregularitySpectrum::kGermanLow;
  std::uint64_t seed = 1;
  double min_wavelength = 1.0;    // m, shortest wavelength synthesised
  double max_wavelength = 120.0;  // m, longest wavelength synthesised
  double amplitude_scale = 1.0;   // multiplies the synthesised signal
  int harmonics = 2000;           // number of harmonics in the band

  // Throws InvalidArgument with the field path under `prefix` (e.g. "track").
  void Validate(std::string_view prefix) const;
};

class SpectralIrregularity final : public TrackIrregularity {
 public:
  explicit SpectralIrregularity(const SpectralIrregularityConfig& config);
  double Alignment(double s) const override;
  std::vector<double> Sample(double s0, double ds, std::size_t n) const override;

  // Variance of the synthesised process, sum of a_i^2 / 2 (m^2); equals
  // amplitude_scale^2 times the spectrum's integral over the band.
  double TheoreticalVariance() const;
  const SpectralIrregularityConfig& config() const { return config_; }

 private:
  SpectralIrregularityConfig config_;
  std::vector<double> omega_;      // rad/m
  std::vector<double> amplitude_;  // m
  std::vector<double> phase_;      // rad
};

class TabulatedIrregularity final : public TrackIrregularity {
 public:
  // Rows must be finite, at least two, with strictly increasing distance.
  // Throws InvalidArgument naming `field` and the offending row. Here and below
  // `field` is the table's full field path (e.g. "track.file"), used verbatim.
  TabulatedIrregularity(std::vector<double> distance, std::vector<double> alignment,
                        std::string_view field = "track");
  // Parses CSV text with ParseTrackCsv (track/track_csv.h), `field` naming
  // it in messages.
  static TabulatedIrregularity FromCsv(std::string_view csv_text,
                                       std::string_view field = "track",
                                       std::size_t max_rows = SIZE_MAX);

  double Alignment(double s) const override;  // linear interpolation

  double first_distance() const { return distance_.front(); }
  double last_distance() const { return distance_.back(); }
  // Throws InvalidArgument naming `field` unless [s_min, s_max] lies inside
  // the table.
  void RequireCovers(double s_min, double s_max, std::string_view field) const;

 private:
  std::vector<double> distance_;
  std::vector<double> alignment_;
};

}  // namespace railstab
