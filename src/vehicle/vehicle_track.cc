#include "vehicle/vehicle_track.h"

#include <algorithm>
#include <cmath>

namespace railstab {

VehicleTrack::VehicleTrack(const TrackIrregularity* alignment, const TrackIrregularity* vertical,
                           const TrackIrregularity* cross_level, double s_min, double s_max) {
  // One grid point of margin each side for the central differences.
  s0_ = s_min - kStep;
  n_ = static_cast<std::size_t>(std::ceil((s_max - s0_) / kStep)) + 2;
  if (alignment) alignment_ = SampleChannel(*alignment, s0_, n_, 1.0);
  if (vertical) vertical_ = SampleChannel(*vertical, s0_, n_, 1.0);
  if (cross_level) roll_ = SampleChannel(*cross_level, s0_, n_, 1.0 / kRailBase);
}

VehicleTrack::Channel VehicleTrack::SampleChannel(const TrackIrregularity& source, double s0,
                                                  std::size_t n, double scale) {
  Channel c;
  c.value = source.FastSample(s0, kStep, n);
  for (double& v : c.value) v *= scale;
  CentralSlopes(c);
  return c;
}

void VehicleTrack::CentralSlopes(Channel& c) {
  const std::size_t n = c.value.size();
  c.slope.assign(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) c.slope[i] = (c.value[i + 1] - c.value[i - 1]) / (2 * kStep);
  if (n > 1) {
    c.slope[0] = (c.value[1] - c.value[0]) / kStep;
    c.slope[n - 1] = (c.value[n - 1] - c.value[n - 2]) / kStep;
  }
}

void VehicleTrack::ApplyEnvelope(const std::function<double(double)>& w) {
  for (Channel* c : {&alignment_, &vertical_, &roll_}) {
    if (c->empty()) continue;
    for (std::size_t i = 0; i < c->value.size(); ++i) c->value[i] *= w(s0_ + static_cast<double>(i) * kStep);
    CentralSlopes(*c);
  }
}

void VehicleTrack::Read(const Channel& c, double s, double& value, double& slope) const {
  if (c.empty()) {
    value = slope = 0;
    return;
  }
  double u = (s - s0_) / kStep;
  u = std::clamp(u, 0.0, static_cast<double>(n_ - 1) - 1e-9);
  const std::size_t i = static_cast<std::size_t>(u);
  const double t = u - static_cast<double>(i);
  const double p0 = c.value[i], p1 = c.value[i + 1];
  const double m0 = c.slope[i] * kStep, m1 = c.slope[i + 1] * kStep;
  const double t2 = t * t, t3 = t2 * t;
  value = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * m1;
  slope = ((6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * p1 + (3 * t2 - 2 * t) * m1) /
          kStep;
}

TrackPoint VehicleTrack::At(double s) const {
  TrackPoint p;
  Read(alignment_, s, p.alignment, p.alignment_slope);
  Read(vertical_, s, p.vertical, p.vertical_slope);
  Read(roll_, s, p.roll, p.roll_slope);
  return p;
}

}  // namespace railstab
