// One channel of the track irregularity as a function of the distance s along
// the track (m): alignment y_t, vertical z_t, or cross-level as the height
// difference z_L - z_R (docs/track-irregularity.md). Positive y_t is to the
// same side as positive lateral displacement of the bogie.
//
// Two sources:
//  - SpectralIrregularity: the German high-speed spectra (low or high
//    interference), one channel synthesised as a sum of harmonics with
//    uniformly random phases drawn from a seed, over a wavelength band.
//  - TabulatedIrregularity: rows (distance, value) from a file, linearly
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

// The channels a track carries. Values in metres; cross-level is the height
// difference z_L - z_R = 2 b phi_t, phi_t the cross-level angle and
// 2 b = kRailBase the distance between the rails' contact points.
enum class TrackChannel { kAlignment, kCrossLevel, kVertical };

inline constexpr double kRailBase = 1.5;  // m, 2 b with b = 0.75 m

// "alignment", "vertical", "cross_level": the channel's column and field name.
const char* TrackChannelName(TrackChannel channel);

// Added to the track's seed for the channel's phases, so that the channels of
// one track are independent: alignment +0, vertical +1, cross-level +2.
std::uint64_t ChannelSeedOffset(TrackChannel channel);

// One-sided PSD of the German alignment spectrum, m^2/(rad/m), at spatial
// angular frequency omega (rad/m):
//   S_a(W) = A_a W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2)),
// A_a = 2.119e-7 m rad (low) or 6.125e-7 m rad (high), W_c = 0.8246 rad/m,
// W_r = 0.0206 rad/m.
double GermanAlignmentPsd(IrregularitySpectrum spectrum, double omega);

// Closed-form integral of GermanAlignmentPsd over [omega_lo, omega_hi] (m^2).
double GermanAlignmentVariance(IrregularitySpectrum spectrum, double omega_lo,
                               double omega_hi);

// The German spectrum of any channel, one-sided, m^2/(rad/m), of the quantity
// the channel carries (TrackChannel):
//  - alignment: GermanAlignmentPsd;
//  - vertical:  S_v(W) = A_v W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2)),
//               A_v = 4.032e-7 m rad (low) or 1.080e-6 m rad (high);
//  - cross-level height difference: (2b)^2 S_c(W), with the angle spectrum
//    S_c(W) = (A_v / b^2) W_c^2 W^2 / ((W^2 + W_r^2)(W^2 + W_c^2)(W^2 + W_s^2))
//    in rad^2/(rad/m), b = 0.75 m, W_s = 0.4380 rad/m.
double GermanPsd(IrregularitySpectrum spectrum, TrackChannel channel, double omega);

// Closed-form integral of GermanPsd over [omega_lo, omega_hi] (m^2); for the
// alignment the same bits as GermanAlignmentVariance.
double GermanVariance(IrregularitySpectrum spectrum, TrackChannel channel, double omega_lo,
                      double omega_hi);

// Parses "GERMAN_LOW" / "GERMAN_HIGH"; throws InvalidArgument naming `field`.
IrregularitySpectrum ParseIrregularitySpectrum(std::string_view field, std::string_view name);

class TrackIrregularity {
 public:
  virtual ~TrackIrregularity() = default;
  // The channel's value at s, m.
  virtual double Value(double s) const = 0;
  // The name the alignment-only code reads best with; the same as Value().
  double Alignment(double s) const { return Value(s); }
  // Value() at s0 + i * ds for i = 0..n-1; same values, faster.
  virtual std::vector<double> Sample(double s0, double ds, std::size_t n) const;
  // Sample() up to rounding, by the fastest method there is for this channel
  // (for a spectral one on a long grid, a chirp-z transform: about 1e-13 of
  // the signal's amplitude sum from Sample(), not bit for bit). The default is
  // Sample() itself.
  virtual std::vector<double> FastSample(double s0, double ds, std::size_t n) const {
    return Sample(s0, ds, n);
  }
};

struct SpectralIrregularityConfig {
  IrregularitySpectrum spectrum = IrregularitySpectrum::kGermanLow;
  TrackChannel channel = TrackChannel::kAlignment;
  // The track's seed; the phases are drawn from seed + ChannelSeedOffset(channel)
  // (modulo 2^64).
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
  double Value(double s) const override;
  std::vector<double> Sample(double s0, double ds, std::size_t n) const override;
  // The harmonics lie on an equal-width frequency grid, so on an equal-step
  // distance grid the sum over them is a chirp-z transform: three FFTs of
  // about n + harmonics points instead of n x harmonics rotations. Short
  // grids fall back to Sample().
  std::vector<double> FastSample(double s0, double ds, std::size_t n) const override;

  // Variance of the synthesised process, sum of a_i^2 / 2 (m^2); equals
  // amplitude_scale^2 times the channel's GermanVariance over the band.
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
  // Throws InvalidArgument naming `field`, the `column` and the offending row.
  // Here and below `field` is the table's full field path (e.g.
  // "track.file"), used verbatim.
  TabulatedIrregularity(std::vector<double> distance, std::vector<double> values,
                        std::string_view field = "track",
                        std::string_view column = "alignment");
  // Parses CSV text with ParseTrackCsv (track/track_csv.h), `field` naming
  // it in messages.
  static TabulatedIrregularity FromCsv(std::string_view csv_text,
                                       std::string_view field = "track",
                                       std::size_t max_rows = SIZE_MAX);

  double Value(double s) const override;  // linear interpolation

  double first_distance() const { return distance_.front(); }
  double last_distance() const { return distance_.back(); }
  // Throws InvalidArgument naming `field` unless [s_min, s_max] lies inside
  // the table.
  void RequireCovers(double s_min, double s_max, std::string_view field) const;

 private:
  std::vector<double> distance_;
  std::vector<double> values_;
};

}  // namespace railstab
