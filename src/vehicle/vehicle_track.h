// The track a vehicle runs on (docs/vehicle.md, "Track"): alignment y_t,
// vertical z_t and cross-level (height difference z_L - z_R) as functions of
// the distance s. The channels are sampled once on a fine grid (ds = 25 mm,
// 40 points per metre of the shortest default wavelength) and read back by
// cubic Hermite interpolation with central-difference slopes, so the value
// and its slope are continuous: the right-hand side stays smooth for the ODE
// solver, and the slope gives the rates v dy_t/ds the creepages need.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "track/track_irregularity.h"

namespace railstab {

struct TrackPoint {
  double alignment = 0, alignment_slope = 0;  // m, m/m
  double vertical = 0, vertical_slope = 0;    // m, m/m
  double roll = 0, roll_slope = 0;            // cross-level angle phi_t (rad), rad/m
};

class VehicleTrack {
 public:
  static constexpr double kStep = 0.025;  // m
  static constexpr double kRailBase = railstab::kRailBase;  // m: phi_t = cross_level / 1.5 m
  // Samples each given channel (null = zero) over [s_min, s_max].
  VehicleTrack(const TrackIrregularity* alignment, const TrackIrregularity* vertical,
               const TrackIrregularity* cross_level, double s_min, double s_max);
  // A straight, level track.
  VehicleTrack() = default;

  // The track at distance s (inside [s_min, s_max]; clamped outside).
  TrackPoint At(double s) const;
  // Multiplies every channel by w(s) (an excitation fade); the slopes are
  // recomputed from the new values.
  void ApplyEnvelope(const std::function<double(double)>& w);

 private:
  struct Channel {
    std::vector<double> value;
    std::vector<double> slope;
    bool empty() const { return value.empty(); }
  };
  static Channel SampleChannel(const TrackIrregularity& source, double s0, std::size_t n, double scale);
  static void CentralSlopes(Channel& c);
  void Read(const Channel& c, double s, double& value, double& slope) const;
  double s0_ = 0;
  std::size_t n_ = 0;
  Channel alignment_, vertical_, roll_;
};

}  // namespace railstab
