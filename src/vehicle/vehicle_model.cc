#include "vehicle/vehicle_model.h"

#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>

#include <fmt/format.h>

#include "contact/profile.h"
#include "contact/profile_contact.h"
#include "core/errors.h"

namespace railstab {

namespace {

constexpr double kGravity = 9.81;

using Vec3 = Eigen::Vector3d;

// theta x p for small rotations theta = (roll, pitch, yaw).
inline Vec3 Rotate(const double* pose, const Vec3& p) {
  const double roll = pose[2], pitch = pose[3], yaw = pose[4];
  return {pitch * p.z() - yaw * p.y(), yaw * p.x() - roll * p.z(), roll * p.y() - pitch * p.x()};
}

// Displacement of a body point with arm p from the CG: (0, y, z) + theta x p.
inline Vec3 PointDisplacement(const double* pose, const Vec3& p) {
  return Vec3(0, pose[0], pose[1]) + Rotate(pose, p);
}

// The rail pair's rotation by the cross-level angle (about x), given its
// cos c and sin s.
inline Vec3 RollAboutX(double c, double s, double y, double z) { return {0, c * y - s * z, s * y + c * z}; }

const char* BodyName(int b) {
  static const char* names[] = {"carbody", "frame1", "frame2", "wheelset1", "wheelset2", "wheelset3", "wheelset4"};
  return names[b];
}
const char* CoordinateName(int c) {
  static const char* names[] = {"y", "z", "roll", "pitch", "yaw"};
  return names[c];
}

}  // namespace


std::string VehicleFault::Describe() const {
  switch (kind) {
    case Kind::kNone:
      return "none";
    case Kind::kOutsideContactTable:
      return fmt::format("wheelset {}: lateral shift {:.2f} mm relative to the track is beyond the contact tables",
                         wheelset + 1, value * 1e3);
    case Kind::kWheelLift:
      return fmt::format("wheelset {}: the {} wheel lifts (normal force {:.0f} N)", wheelset + 1,
                         side > 0 ? "left" : "right", value);
    case Kind::kNonFinite:
      return "the state is not finite";
  }
  return "unknown";
}

VehicleModel::VehicleModel(const VehicleModelConfig& config, double speed)
    : config_(config), dof_(config.dof), v_(speed) {
  config_.parameters.Validate("parameters");
  if (!(speed > 0) || !std::isfinite(speed)) {
    throw InvalidArgument(fmt::format("speed must be > 0 (m/s), got {}", speed));
  }
  for (auto& row : index_) row.fill(-1);
  auto add = [&](Body b, std::initializer_list<Coordinate> coords) {
    for (Coordinate c : coords) index_[static_cast<int>(b)][static_cast<int>(c)] = n_++;
  };
  using C = Coordinate;
  if (dof_ == VehicleDof::kBogie6) {
    add(Body::kFrame1, {C::kY, C::kYaw});
    add(Body::kWheelset1, {C::kY, C::kYaw});
    add(Body::kWheelset2, {C::kY, C::kYaw});
  } else {
    const bool full = dof_ == VehicleDof::kFull;
    for (Body b : {Body::kCarBody, Body::kFrame1, Body::kFrame2}) {
      add(b, {C::kY, C::kRoll, C::kYaw});
      if (full) add(b, {C::kZ, C::kPitch});
    }
    for (Body b : {Body::kWheelset1, Body::kWheelset2, Body::kWheelset3, Body::kWheelset4}) {
      add(b, {C::kY, C::kYaw});
    }
  }
  BuildBodies();
  BuildElements();
  if (config_.actuator == VehicleActuator::kInertial) {
    config_.inertial.model = ActuatorModel::kInertial;
    config_.inertial.Validate("actuator");
    inertial_ = true;
    path_ = MakeActuatorPath(config_.inertial, 2);
    actuator_states_ = bogies() * path_.states();
  }
  BuildContact();
}

void VehicleModel::set_speed(double v) {
  if (!(v > 0) || !std::isfinite(v)) throw InvalidArgument(fmt::format("speed must be > 0 (m/s), got {}", v));
  v_ = v;
}

void VehicleModel::BuildBodies() {
  const VehicleParameters& p = config_.parameters;
  const double lc = dof_ == VehicleDof::kBogie6 ? 0.0 : p.bogie_pivot_half_distance;
  const double b = p.half_wheelbase;
  bodies_[0] = {0, p.carbody_cg_height, p.carbody_mass,
                {p.carbody_roll_inertia, p.carbody_pitch_inertia, p.carbody_yaw_inertia}};
  for (int j = 0; j < 2; ++j) {
    const double xf = j == 0 ? lc : -lc;
    bodies_[1 + j] = {xf, p.frame_cg_height, p.frame_mass,
                      {p.frame_roll_inertia, p.frame_pitch_inertia, p.frame_yaw_inertia}};
    for (int w = 0; w < 2; ++w) {
      bodies_[3 + 2 * j + w] = {xf + (w == 0 ? b : -b), p.wheel_radius, p.wheelset_mass,
                                {0, 0, p.wheelset_yaw_inertia}};
    }
  }
  for (int i = 0; i < kBodies; ++i) x_[i] = bodies_[i].x;
}

void VehicleModel::AddElement(Body upper, Body lower, const Vec3& point, const Vec3& k, const Vec3& c,
                              const Vec3& preload, int maxwell, int yaw_damper) {
  Element e;
  e.upper = static_cast<int>(upper);
  e.lower = static_cast<int>(lower);
  const BodyData& u = bodies_[e.upper];
  const BodyData& l = bodies_[e.lower];
  e.arm_upper = point - Vec3(u.x, 0, u.height);
  e.arm_lower = point - Vec3(l.x, 0, l.height);
  e.k = k;
  e.c = c;
  e.preload = preload;
  e.maxwell = maxwell;
  e.yaw_damper = yaw_damper;
  elements_.push_back(e);
}

void VehicleModel::BuildElements() {
  const VehicleParameters& p = config_.parameters;
  const double box_preload = (p.carbody_mass / 2 + p.frame_mass) * kGravity / 4;
  const double air_preload = p.carbody_mass * kGravity / 4;
  const bool maxwell = p.yaw_damper_series_stiffness > 0;
  for (int j = 0; j < bogies(); ++j) {
    const Body frame = j == 0 ? Body::kFrame1 : Body::kFrame2;
    const double xf = bodies_[1 + j].x;
    for (int w = 0; w < 2; ++w) {
      const Body ws = static_cast<Body>(3 + 2 * j + w);
      const double xw = bodies_[3 + 2 * j + w].x;
      for (double side : {1.0, -1.0}) {
        AddElement(frame, ws, Vec3(xw, side * p.primary_half_spacing, p.primary_height),
                   Vec3(p.primary_longitudinal_stiffness, p.primary_lateral_stiffness, p.primary_vertical_stiffness),
                   Vec3(p.primary_longitudinal_damping, p.primary_lateral_damping, p.primary_vertical_damping),
                   Vec3(0, 0, box_preload));
      }
    }
    for (double side : {1.0, -1.0}) {
      AddElement(Body::kCarBody, frame, Vec3(xf, side * p.air_spring_half_spacing, p.air_spring_height),
                 Vec3(p.air_spring_longitudinal_stiffness, p.air_spring_lateral_stiffness,
                      p.air_spring_vertical_stiffness),
                 Vec3(0, 0, p.secondary_vertical_damping), Vec3(0, 0, air_preload));
    }
    AddElement(Body::kCarBody, frame, Vec3(xf, 0, p.lateral_damper_height), Vec3::Zero(),
               Vec3(0, p.secondary_lateral_damping, 0), Vec3::Zero());
    for (double side : {1.0, -1.0}) {
      const int index = 2 * j + (side > 0 ? 0 : 1);
      if (maxwell) {
        AddElement(Body::kCarBody, frame, Vec3(xf, side * p.yaw_damper_half_spacing, p.air_spring_height),
                   Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), damper_states_++, index);
      } else {
        AddElement(Body::kCarBody, frame, Vec3(xf, side * p.yaw_damper_half_spacing, p.air_spring_height),
                   Vec3::Zero(), Vec3(p.yaw_damper_damping, 0, 0), Vec3::Zero(), -1, index);
      }
    }
  }
}

namespace {

// Tables are pure functions of their inputs and cost a good part of a
// second to build: one copy per set-up serves every model of the process
// (an analysis builds a model per speed).
std::shared_ptr<const contact::ContactTable> CachedTable(
    const std::string& key, const std::function<std::shared_ptr<const contact::ContactTable>()>& build) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const contact::ContactTable>> cache;
  {
    std::lock_guard lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  auto table = build();
  std::lock_guard lock(mutex);
  if (cache.size() > 32) cache.clear();  // bounded: set-ups rarely vary in one process
  return cache.emplace(key, std::move(table)).first->second;
}

}  // namespace

std::shared_ptr<const contact::ContactTable> VehicleModel::ProfileContactTable(const VehicleModelConfig& config,
                                                                              contact::FlangeContact flange) {
  const VehicleParameters& p = config.parameters;
  const ContactConfig& c = config.contact;
  const std::string key =
      fmt::format("{}|{}|{}|{}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{}", c.wheel_profile,
                  c.rail_profile, std::hash<std::string>{}(c.wheel_profile_text),
                  std::hash<std::string>{}(c.rail_profile_text), c.rail_inclination, c.gauge, c.back_to_back,
                  p.wheel_radius, p.shear_modulus, p.poisson_ratio, p.cone_conicity, c.conicity,
                  static_cast<int>(flange));
  return CachedTable(key, [&]() -> std::shared_ptr<const contact::ContactTable> {
  if (p.cone_conicity > 0) {
    return std::make_shared<contact::ContactTable>(contact::ConicalTable(
        c.conicity >= 0 ? c.conicity : p.cone_conicity, p.wheel_radius, p.contact_half_distance));
  }
  contact::Profile wheel, rail;
  try {
    wheel = c.wheel_profile_text.empty()
                ? contact::BuiltinProfile(c.wheel_profile)
                : contact::ParseProfileCsv(c.wheel_profile_text, c.wheel_profile, contact::ProfileKind::kWheel);
  } catch (const std::invalid_argument& e) {
    throw InvalidArgument(fmt::format("contact.wheel_profile: {}", e.what()));
  }
  try {
    rail = c.rail_profile_text.empty()
               ? contact::BuiltinProfile(c.rail_profile)
               : contact::ParseProfileCsv(c.rail_profile_text, c.rail_profile, contact::ProfileKind::kRail);
  } catch (const std::invalid_argument& e) {
    throw InvalidArgument(fmt::format("contact.rail_profile: {}", e.what()));
  }
  contact::TrackSetup setup;
  setup.rail_inclination = c.rail_inclination;
  setup.gauge = c.gauge;
  setup.back_to_back = c.back_to_back;
  setup.nominal_radius = p.wheel_radius;
  contact::Material material{p.shear_modulus, p.poisson_ratio};
  try {
    return std::make_shared<contact::ContactTable>(
        contact::BuildProfileTable(wheel, rail, setup, material, {}, flange));
  } catch (const std::invalid_argument& e) {
    throw InvalidArgument(fmt::format("contact: {}", e.what()));
  }
  });
}

void VehicleModel::BuildContact() {
  const VehicleParameters& p = config_.parameters;
  const ContactConfig& c = config_.contact;
  cone_ = p.cone_conicity > 0;
  if (c.friction >= 0) {
    if (!(c.friction > 0 && c.friction <= 1)) {
      throw InvalidArgument(fmt::format("contact.friction must be in (0, 1], got {}", c.friction));
    }
    config_.parameters.friction = c.friction;
  }
  if (!std::isfinite(c.rail_inclination) || std::abs(c.rail_inclination) > 0.1) {
    throw InvalidArgument(fmt::format("contact.rail_inclination must be in [-0.1, 0.1] rad, got {}",
                                      c.rail_inclination));
  }
  if (!(c.gauge > 1.3 && c.gauge < 1.6)) {
    throw InvalidArgument(fmt::format("contact.gauge must be in (1.3, 1.6) m, got {}", c.gauge));
  }
  if (!(c.back_to_back > 1.3 && c.back_to_back < c.gauge)) {
    throw InvalidArgument(fmt::format("contact.back_to_back must be in (1.3 m, gauge = {} m), got {}", c.gauge,
                                      c.back_to_back));
  }
  if (cone_) {
    if (c.conicity >= 0 && !(c.conicity > 0 && c.conicity <= 0.6)) {
      throw InvalidArgument(fmt::format("contact.conicity must be in (0, 0.6], got {}", c.conicity));
    }
    if (c.creep_model != CreepModel::kLinear) {
      throw InvalidArgument("contact.creep_model: the conical preset takes LINEAR creep only");
    }
    table_ = ProfileContactTable(config_, contact::FlangeContact::kRigid);
    f0_.f11 = p.longitudinal_creep_target;
    f0_.f22 = p.lateral_creep_target;
    if (!(f0_.f11 > 0) || !(f0_.f22 > 0)) {
      throw InvalidArgument("parameters.longitudinal_creep_target and lateral_creep_target must be > 0 (N) "
                            "for the cone (they are its linear creep coefficients)");
    }
    flange_clearance_ = (c.gauge - c.back_to_back - 2 * p.flange_thickness) / 2;
    if (!(flange_clearance_ > 0)) {
      throw InvalidArgument(fmt::format(
          "contact.back_to_back: gauge - back_to_back - 2 flange_thickness must be > 0, got {} m",
          2 * flange_clearance_));
    }
    n0_ = p.StaticWheelLoad();
    return;
  }
  if (c.conicity >= 0) {
    throw InvalidArgument("contact.conicity applies to the conical preset only (profiles have their own)");
  }
  table_ = ProfileContactTable(config_, contact::FlangeContact::kElastic);
  // The centred static contact: both wheels carry the static load along
  // their normals (no roll moment at dy = 0 by symmetry).
  contact::ContactState centred;
  table_->Evaluate(0.0, centred);
  double f11 = 0, f22 = 0, f23 = 0, f33 = 0, n_sum = 0;
  for (const contact::WheelContact* w : {&centred.left, &centred.right}) {
    const double n = p.StaticWheelLoad() / std::cos(w->angle);
    const double scale = std::cbrt(n);
    contact::Patch patch;
    patch.a = w->hertz_a1 * scale;
    patch.b = w->hertz_b1 * scale;
    patch.kalker = {w->c11, w->c22, w->c23, w->c33};
    patch.shear_modulus = p.shear_modulus;
    patch.normal_force = n;
    const contact::LinearCreepCoefficients f = contact::LinearCoefficients(patch);
    f11 += f.f11 / 2;
    f22 += f.f22 / 2;
    f23 += f.f23 / 2;
    f33 += f.f33 / 2;
    n_sum += n / 2;
  }
  if (!(f11 > 0) || !(f22 > 0)) {
    throw InvalidArgument("contact: the centred contact has no Hertz data (check the profiles)");
  }
  n0_ = n_sum;
  kappa_x_ = p.longitudinal_creep_target > 0 ? p.longitudinal_creep_target / f11 : 1.0;
  kappa_y_ = p.lateral_creep_target > 0 ? p.lateral_creep_target / f22 : 1.0;
  f0_ = {kappa_x_ * f11, kappa_y_ * f22, kappa_y_ * f23, kappa_y_ * f33};
}

std::string VehicleModel::StateName(int i) const {
  if (i < 2 * n_) {
    const int q = i % n_;
    for (int b = 0; b < kBodies; ++b) {
      for (int c = 0; c < kCoordinates; ++c) {
        if (index_[b][c] == q) return fmt::format("{}{}_{}", i < n_ ? "" : "d", CoordinateName(c), BodyName(b));
      }
    }
  }
  if (i < 2 * n_ + damper_states_) return fmt::format("yaw_damper{}_elongation", i - 2 * n_ + 1);
  return fmt::format("actuator_state{}", i - 2 * n_ - damper_states_ + 1);
}

Eigen::VectorXd VehicleModel::AbsoluteTolerances() const {
  Eigen::VectorXd atol(states());
  atol.head(n_).setConstant(1e-8);
  atol.segment(n_, n_).setConstant(1e-6);
  atol.segment(2 * n_, damper_states_).setConstant(1e-8);
  if (inertial_) {
    // Per bogie: z (m), z' (m/s), the integral of the force error (N s).
    const int per = path_.states();
    for (int j = 0; j < bogies(); ++j) {
      const int o = actuator_state_offset(j);
      for (int i = 0; i < per; ++i) {
        const int block = i / path_.count;
        atol(o + i) = block == 0 ? 1e-8 : block == 1 ? 1e-6 : 1e-4;
      }
    }
  }
  return atol;
}

Eigen::Vector2d VehicleModel::Measure(int bogie, const double* x) const {
  const Body frame = bogie == 0 ? Body::kFrame1 : Body::kFrame2;
  auto q = [&](Body b, Coordinate c) {
    const int i = Index(b, c);
    return i < 0 ? 0.0 : x[i];
  };
  const double yf = q(frame, Coordinate::kY), psif = q(frame, Coordinate::kYaw);
  if (config_.measurement == Measurement::kAbsolute || dof_ == VehicleDof::kBogie6) return {yf, psif};
  const VehicleParameters& p = config_.parameters;
  const double xf = BodyX(frame);
  const double body_y = q(Body::kCarBody, Coordinate::kY) + xf * q(Body::kCarBody, Coordinate::kYaw) -
                        (p.frame_cg_height - p.carbody_cg_height) * q(Body::kCarBody, Coordinate::kRoll);
  return {yf - body_y, psif - q(Body::kCarBody, Coordinate::kYaw)};
}

VehicleFault VehicleModel::Derivative(double t, const double* x, const std::array<double, kActuators>& commands,
                                      double* xdot, VehicleOutputs* out) const {
  const VehicleParameters& p = config_.parameters;
  const int n = n_;
  for (int i = 0; i < states(); ++i) {
    if (!std::isfinite(x[i])) return {VehicleFault::Kind::kNonFinite, -1, 0, 0};
  }
  // Poses and rates of every body, zero where not a degree of freedom.
  double pose[kBodies][kCoordinates] = {};
  double rate[kBodies][kCoordinates] = {};
  for (int b = 0; b < kBodies; ++b) {
    for (int c = 0; c < kCoordinates; ++c) {
      const int i = index_[b][c];
      if (i >= 0) {
        pose[b][c] = x[i];
        rate[b][c] = x[n + i];
      }
    }
  }
  const double v = SpeedAt(t);
  const double omega = v / p.wheel_radius;
  const double s_car = DistanceAt(t);
  VehicleFault fault;

  // Contact geometry first: it sets the wheelsets' roll and height.
  struct WheelsetContact {
    contact::ContactState state;
    TrackPoint track;
    double dy = 0, dy_rate = 0;
  };
  std::array<WheelsetContact, kWheelsets> wc;
  const int nw = wheelsets();
  for (int w = 0; w < nw; ++w) {
    const int b = 3 + w;
    WheelsetContact& c = wc[w];
    if (track_) c.track = track_->At(s_car + x_[b]);
    c.dy = pose[b][0] - c.track.alignment;
    c.dy_rate = rate[b][0] - v * c.track.alignment_slope;
    if (!table_->Evaluate(c.dy, c.state)) {
      return {VehicleFault::Kind::kOutsideContactTable, w, 0, c.dy};
    }
    const double roll_slope = c.state.roll_slope, height_slope = c.state.height_slope;
    pose[b][2] = c.track.roll + c.state.roll;
    rate[b][2] = v * c.track.roll_slope + roll_slope * c.dy_rate;
    pose[b][1] = c.track.vertical + c.state.height;
    rate[b][1] = v * c.track.vertical_slope + height_slope * c.dy_rate;
  }

  // Forces (x, y, z) and moments about each CG, track axes.
  Vec3 force[kBodies], moment[kBodies];
  for (int b = 0; b < kBodies; ++b) {
    force[b] = Vec3(0, 0, b >= 3 ? -bodies_[b].mass * kGravity : -bodies_[b].mass * kGravity);
    moment[b].setZero();
  }
  auto apply = [&](int b, const Vec3& arm, const Vec3& f) {
    force[b] += f;
    moment[b] += (arm + Rotate(pose[b], arm)).cross(f);
  };
  double* damper_rate = xdot + 2 * n;
  double damper_force[4] = {};
  for (const Element& e : elements_) {
    const Vec3 du = PointDisplacement(pose[e.upper], e.arm_upper) - PointDisplacement(pose[e.lower], e.arm_lower);
    const Vec3 dv = PointDisplacement(rate[e.upper], e.arm_upper) - PointDisplacement(rate[e.lower], e.arm_lower);
    Vec3 f = e.preload - e.k.cwiseProduct(du) - e.c.cwiseProduct(dv);
    if (e.maxwell >= 0) {
      // Series spring and damper: F = k_s (dx - x_d), x_d' from the damper law.
      const double xd = x[2 * n + e.maxwell];
      const double tension = p.yaw_damper_series_stiffness * (du.x() - xd);
      const double c1 = p.yaw_damper_damping;
      double rate_d = tension / c1;
      if (p.yaw_damper_blowoff_force > 0) {
        const double c2 = p.yaw_damper_blowoff_damping, fb = p.yaw_damper_blowoff_force;
        rate_d = tension / c2 - (1 / c2 - 1 / c1) * fb * std::tanh(tension / fb);
      }
      damper_rate[e.maxwell] = rate_d;
      f.x() -= tension;
    }
    if (e.yaw_damper >= 0) damper_force[e.yaw_damper] = -f.x();
    apply(e.upper, e.arm_upper, f);
    apply(e.lower, e.arm_lower, -f);
  }
  // Anti-roll bars and lateral bump stops, per bogie.
  for (int j = 0; j < bogies(); ++j) {
    const int fb = 1 + j;
    if (dof_ != VehicleDof::kBogie6) {
      const double m = p.anti_roll_stiffness * (pose[0][2] - pose[fb][2]);
      moment[0].x() -= m;
      moment[fb].x() += m;
    }
    if (config_.bump_stops && p.bump_stop_stiffness > 0) {
      const Vec3 point(bodies_[fb].x, 0, p.lateral_damper_height);
      const Vec3 arm_f = point - Vec3(bodies_[fb].x, 0, bodies_[fb].height);
      const Vec3 arm_c = point - Vec3(0, 0, bodies_[0].height);
      const double d = PointDisplacement(pose[fb], arm_f).y() - PointDisplacement(pose[0], arm_c).y();
      const double excess = std::abs(d) - p.bump_stop_clearance;
      if (excess > 0) {
        const Vec3 f(0, -p.bump_stop_stiffness * excess * (d > 0 ? 1 : -1), 0);
        apply(fb, arm_f, f);
        apply(0, arm_c, -f);
      }
    }
  }
  // Actuator forces on the frames (and the car body).
  std::array<double, kActuators> ft{};
  for (int j = 0; j < bogies(); ++j) {
    for (int a = 0; a < 2; ++a) {
      const int i = 2 * j + a;
      if (inertial_) {
        const double* xa = x + actuator_state_offset(j);
        double f = 0;
        for (int k = 0; k < path_.states(); ++k) f += path_.C_f(a, k) * xa[k];
        for (int k = 0; k < 2; ++k) f += path_.D_f(a, k) * commands[2 * j + k];
        ft[i] = f;
      } else {
        ft[i] = commands[i];
      }
      const int fb = 1 + j;
      const Vec3 point(bodies_[fb].x + (a == 0 ? 1 : -1) * p.actuator_lever_arm, 0, p.actuator_height);
      apply(fb, point - Vec3(bodies_[fb].x, 0, bodies_[fb].height), Vec3(0, ft[i], 0));
      if (config_.actuator == VehicleActuator::kIdealBodyFrame) {
        apply(0, point - Vec3(0, 0, bodies_[0].height), Vec3(0, -ft[i], 0));
      }
    }
  }

  // Wheel loads and creep forces. Each wheel has its rigid tread contact
  // and, on profile tables, an elastic flange contact that carries load only
  // where the flange presses into the rail (docs/contact.md, "Two-point
  // contact").
  const double ct = config_.contact.track_rate == CreepTrackRate::kLinearModel ? 1.0 : 0.0;
  // A contact point placed in the track frame, with the sine and cosine of
  // its contact angle (each computed once per right-hand side).
  struct Point {
    const contact::WheelContact* wheel = nullptr;
    Vec3 rho, normal, tangent;
    double sin_angle = 0, cos_angle = 1;
  };
  auto place = [&](const contact::WheelContact& wh, int s, double cos_t, double sin_t) {
    const double sd = std::sin(wh.angle), cd = std::cos(wh.angle);
    const double sign = s == 0 ? 1.0 : -1.0;  // the normal tilts toward the track centre
    return Point{&wh, RollAboutX(cos_t, sin_t, wh.lateral, -wh.radius), RollAboutX(cos_t, sin_t, -sign * sd, cd),
                 RollAboutX(cos_t, sin_t, cd, sign * sd), sd, cd};
  };
  for (int w = 0; w < nw; ++w) {
    const int b = 3 + w;
    const WheelsetContact& c = wc[w];
    const double cos_t = std::cos(c.track.roll), sin_t = std::sin(c.track.roll);
    const Point tread[2] = {place(c.state.left, 0, cos_t, sin_t), place(c.state.right, 1, cos_t, sin_t)};
    // A flange point is placed only where it presses into the rail; elsewhere
    // it carries nothing.
    Point flange[2];
    double flange_load[2] = {0, 0};
    if (!cone_) {
      const double gaps[2] = {c.state.left_flange_gap, c.state.right_flange_gap};
      const contact::WheelContact* flanges[2] = {&c.state.left_flange, &c.state.right_flange};
      for (int s = 0; s < 2; ++s) {
        if (!(gaps[s] < 0)) continue;
        flange[s] = place(*flanges[s], s, cos_t, sin_t);
        // The normal approach of the flange is its vertical overlap seen
        // along its normal.
        flange_load[s] = p.flange_stiffness * (-gaps[s]) * flange[s].cos_angle;
      }
    }
    // Quasi-static vertical and roll balance of the wheelset: the tread
    // loads carry what the flange loads leave.
    double vertical = -force[b].z();
    double roll = -(moment[b].x() + p.wheelset_spin_inertia * omega * rate[b][4]);
    for (int s = 0; s < 2; ++s) {
      if (!(flange_load[s] > 0)) continue;
      vertical -= flange_load[s] * flange[s].normal.z();
      roll -= flange_load[s] * flange[s].rho.cross(flange[s].normal).x();
    }
    Eigen::Matrix2d m;
    m << tread[0].normal.z(), tread[1].normal.z(), tread[0].rho.cross(tread[0].normal).x(),
        tread[1].rho.cross(tread[1].normal).x();
    const Eigen::Vector2d loads = m.partialPivLu().solve(Eigen::Vector2d(vertical, roll));
    // The force of one contact on the wheel, added to the wheelset.
    auto contact_force = [&](const Point& pt, int s, double nf, WheelOutputs* o) {
      const contact::WheelContact& wh = *pt.wheel;
      const double r = wh.radius;
      // Slip of the wheel's contact point against the rail (docs/vehicle.md).
      const Vec3 slip(v - r * omega - wh.lateral * rate[b][4],
                      rate[b][0] - ct * v * c.track.alignment_slope + r * rate[b][2] - v * pose[b][4],
                      rate[b][1] - v * c.track.vertical_slope + wh.lateral * rate[b][2]);
      contact::Creepage cr;
      cr.longitudinal = slip.x() / v;
      cr.lateral = slip.dot(pt.tangent) / v;
      const double sign = s == 0 ? -1.0 : 1.0;
      cr.spin = sign * pt.sin_angle / p.wheel_radius + rate[b][4] * pt.cos_angle / v;
      contact::CreepForces tf;
      if (cone_) {
        tf.longitudinal = -f0_.f11 * cr.longitudinal;
        tf.lateral = -f0_.f22 * cr.lateral;
      } else if (nf > 0) {
        contact::Patch patch;
        const double scale = std::cbrt(nf);
        patch.a = wh.hertz_a1 * scale;
        patch.b = wh.hertz_b1 * scale;
        patch.kalker = {wh.c11, wh.c22, wh.c23, wh.c33};
        patch.shear_modulus = p.shear_modulus;
        patch.normal_force = nf;
        patch.friction = p.friction;
        patch.scale_x = kappa_x_;
        patch.scale_y = kappa_y_;
        switch (config_.contact.creep_model) {
          case CreepModel::kPolach: tf = contact::PolachForces(patch, cr); break;
          case CreepModel::kFastsim: tf = contact::FastsimForces(patch, cr); break;
          case CreepModel::kLinear: tf = contact::LinearKalkerForces(patch, cr); break;
        }
      }
      const Vec3 f = nf * pt.normal + Vec3(tf.longitudinal, 0, 0) + tf.lateral * pt.tangent;
      force[b].y() += f.y();
      moment[b].z() += pt.rho.x() * f.y() - pt.rho.y() * f.x() + tf.spin_moment * pt.normal.z();
      if (o) {
        o->normal += nf;
        o->longitudinal_creepage = cr.longitudinal;
        o->lateral_creepage = cr.lateral;
        o->spin = cr.spin;
        o->longitudinal_force += tf.longitudinal;
        o->lateral_force += tf.lateral;
        o->track_lateral += f.y();
        o->track_vertical += f.z();
        o->contact_angle = wh.angle;
        o->rolling_radius = r;
      }
    };
    for (int s = 0; s < 2; ++s) {
      double nf = loads(s);
      if (!(nf > 0)) {
        if (!fault) fault = {VehicleFault::Kind::kWheelLift, w, s == 0 ? 1 : -1, nf};
        nf = 0;
      }
      WheelOutputs* o = nullptr;
      if (out) {
        o = &out->wheels[w][s];
        *o = WheelOutputs{};
        o->flange_normal = flange_load[s];
      }
      contact_force(tread[s], s, nf, o);
      if (flange_load[s] > 0) {
        // The flange's creepages describe the flange; the record keeps the tread's.
        WheelOutputs flange_out;
        contact_force(flange[s], s, flange_load[s], o ? &flange_out : nullptr);
        if (o) {
          o->normal += flange_out.normal;
          o->longitudinal_force += flange_out.longitudinal_force;
          o->lateral_force += flange_out.lateral_force;
          o->track_lateral += flange_out.track_lateral;
          o->track_vertical += flange_out.track_vertical;
        }
      }
    }
    if (cone_ && config_.contact.flange_contact) {
      const double excess = std::abs(c.dy) - flange_clearance_;
      if (excess > 0) force[b].y() -= p.flange_stiffness * excess * (c.dy > 0 ? 1 : -1);
    }
  }

  // Accelerations of the degrees of freedom.
  double accel[kBodies][kCoordinates] = {};
  for (int b = 0; b < kBodies; ++b) {
    const BodyData& body = bodies_[b];
    accel[b][0] = force[b].y() / body.mass;
    accel[b][1] = force[b].z() / body.mass;
    if (b < 3) {
      accel[b][2] = moment[b].x() / body.inertia[0];
      accel[b][3] = moment[b].y() / body.inertia[1];
      accel[b][4] = moment[b].z() / body.inertia[2];
    } else {
      accel[b][4] = (moment[b].z() - p.wheelset_spin_inertia * omega * rate[b][2]) / body.inertia[2];
    }
  }
  for (int b = 0; b < kBodies; ++b) {
    for (int c = 0; c < kCoordinates; ++c) {
      const int i = index_[b][c];
      if (i < 0) continue;
      xdot[i] = x[n + i];
      xdot[n + i] = accel[b][c];
    }
  }
  // Bodies that are not free have no acceleration (the fixed car body of
  // BOGIE6, the constrained wheelset roll and height).
  for (int b = 0; b < kBodies; ++b) {
    for (int c = 0; c < kCoordinates; ++c) {
      if (index_[b][c] < 0) accel[b][c] = 0;
    }
  }

  // Inertial actuators: the mount accelerates with the frame.
  if (inertial_) {
    for (int j = 0; j < bogies(); ++j) {
      const int fb = 1 + j;
      const int o = actuator_state_offset(j);
      const double* xa = x + o;
      double* dxa = xdot + o;
      double input[4];
      for (int a = 0; a < 2; ++a) {
        const double arm = (a == 0 ? 1 : -1) * p.actuator_lever_arm;
        input[a] = commands[2 * j + a];
        input[2 + a] = accel[fb][0] + arm * accel[fb][4] - (p.actuator_height - p.frame_cg_height) * accel[fb][2];
      }
      const int m = path_.states();
      for (int r = 0; r < m; ++r) {
        double d = 0;
        for (int k = 0; k < m; ++k) d += path_.A(r, k) * xa[k];
        for (int k = 0; k < 4; ++k) d += path_.B(r, k) * input[k];
        dxa[r] = d;
      }
      if (out) {
        for (int a = 0; a < 2; ++a) {
          double z = 0, fa = 0;
          for (int k = 0; k < m; ++k) {
            z += path_.C_z(a, k) * xa[k];
            fa += path_.C_a(a, k) * xa[k];
          }
          for (int k = 0; k < 2; ++k) fa += path_.D_a(a, k) * commands[2 * j + k];
          out->actuator_stroke[2 * j + a] = z;
          out->coil_force[2 * j + a] = fa;
        }
      }
    }
  }
  if (out) {
    for (int b = 0; b < kBodies; ++b) {
      for (int c = 0; c < kCoordinates; ++c) {
        out->position(b, c) = pose[b][c];
        out->acceleration(b, c) = accel[b][c];
      }
    }
    for (int w = 0; w < kWheelsets; ++w) out->track_lateral[w] = w < nw ? wc[w].track.alignment : 0;
    out->actuator_force = ft;
    for (int i = 0; i < 4; ++i) out->yaw_damper_force[i] = damper_force[i];
  }
  return fault;
}

}  // namespace railstab
