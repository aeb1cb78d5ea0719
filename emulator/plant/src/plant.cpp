// SPDX-License-Identifier: MIT
#include "halemu/emu/plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "halemu/emu/body.hpp"

namespace halemu::emu {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Half the distance between the two forces of the arms' pitch couple, m.
constexpr double kCoupleHalfArm_m = 0.10;
/// The settle's hold (StartSpec::settle_hold): joint stiffness about the built posture, N
/// m/rad (holds the legs' weight and the contacts' reactions within ~1 deg), and damping,
/// N m s/rad (h c / I = 0.33 for a lifted foot's ankle, I ~ 0.015 kg m^2, at 1 ms).
constexpr double kSettleHoldStiffness_Nm_per_rad = 1000.0;
constexpr double kSettleHoldDamping_Nms_per_rad = 5.0;
}  // namespace

Plant::Plant(const Scenario& scenario, std::string_view engine)
    : scenario_(scenario), grips_(scenario.bars), patient_(scenario.patient, 1.0, 0.0) {
  // the body (wearer.body: planar or 3d): generated from height and mass, or the URDF
  body_ = LoadWearerBody(scenario_);
  total_mass_kg_ = body_.TotalMass();

  // the environment: floor, chair (a seat block whose top is at the chair height)
  env_.chair_present = scenario_.chair.present;
  const double half_z = env_.seat_half_extents_m.z();
  env_.seat_half_extents_m =
      Eigen::Vector3d(scenario_.chair.depth_m / 2, scenario_.chair.width_m / 2, half_z);
  env_.seat_center_m = Eigen::Vector3d(scenario_.chair.front_edge_x_m - scenario_.chair.depth_m / 2,
                                       0.0, scenario_.chair.height_m - half_z);
  env_.foot_floor = scenario_.foot_floor;
  env_.body_chair = scenario_.body_chair;

  // the engine
  BackendOptions opt;
  h_us_ = scenario_.physics_step_us;
  h_s_ = static_cast<double>(h_us_) * 1e-6;
  opt.h_s = h_s_;
  opt.root = WearerRoot(scenario_, engine);
  backend_ = MakeBackend(engine, body_, env_, opt);
  traced_passive_ = TracedPassiveLinks(body_);
  const std::vector<int> passive = body_.PassiveLinks();
  for (int t = 0; t < 2 * kNumTracedPassive; ++t) {
    const auto it = std::find(passive.begin(), passive.end(), traced_passive_[t]);
    traced_passive_slot_[t] = traced_passive_[t] >= 0 && it != passive.end()
                                  ? static_cast<int>(it - passive.begin())
                                  : -1;
  }
  arms_3d_ = FindArms(body_);
  grip_.bar_height_m = 0.53 * scenario_.wearer.height_m;
  for (int side = 0; side < 2; ++side) {
    const int shoulder = traced_passive_[3 * 2 + side];
    shoulder_y_m_[side] = shoulder >= 0 ? body_.links[static_cast<std::size_t>(shoulder)]
                                              .joint_origin.translation()
                                              .y()
                                        : 0.0;
  }

  // where the ankles and pads are
  ankle_link_.fill(-1);
  pad_link_.fill(-1);
  for (std::size_t i = 0; i < body_.links.size(); ++i) {
    const Link& link = body_.links[i];
    if (link.joint_index == 2) ankle_link_[0] = static_cast<int>(i);
    if (link.joint_index == 5) ankle_link_[1] = static_cast<int>(i);
    for (const Collider& c : link.colliders) {
      if (c.role == ContactRole::kPad && c.pad_index >= 0 && c.pad_index < kNumPads) {
        pad_link_[c.pad_index] = static_cast<int>(i);
        pad_in_link_m_[c.pad_index] = c.position_m;
      }
    }
  }
  for (int side = 0; side < 2; ++side) {
    if (ankle_link_[side] < 0)
      throw std::runtime_error(scenario_.source + ": body has no ankle joint");
  }
  for (int p = 0; p < kNumPads; ++p) {
    if (pad_link_[p] < 0) {
      throw std::runtime_error(scenario_.source + ": body has no FRF pad collider " +
                               std::to_string(p));
    }
  }

  // passive legs: the end stops are the body model's joint limits (one source: the URDF)
  passive_ = scenario_.wearer.passive;
  for (const Link& link : body_.links) {
    if (link.joint_index >= 0 && link.joint_index < 3) {
      passive_.lower_rad[link.joint_index] = link.lower_rad;
      passive_.upper_rad[link.joint_index] = link.upper_rad;
    }
  }

  // devices
  for (int i = 0; i < kNumJoints; ++i) {
    units_[i] = PowerUnit(scenario_.suit.power_units[i]);
    unit_channels_[i] =
        SampledChannel<PowerUnitMeasurement>(scenario_.suit.power_units[i].sampling);
  }
  for (int side = 0; side < 2; ++side) {
    ShoeParams sp = scenario_.devices.shoes[side];
    sp.airbag.gravity_mps2 = env_.gravity_mps2;
    shoes_[side] = ShoeNode(sp);
    shoe_channels_[side] = SampledChannel<ShoeMeasurement>(sp.sampling);
  }
  AccelParams ap = scenario_.devices.accelerometer;
  ap.gravity_mps2 = env_.gravity_mps2;
  accel_ = Accelerometer(ap);
  accel_channel_ = SampledChannel<AccelMeasurement>(ap.sampling);

  // the patient: unloads fractions of the whole weight; knows his trunk's gravity moment
  const Link& root = body_.links[static_cast<std::size_t>(root_)];
  patient_ = Patient(scenario_.patient, total_mass_kg_ * env_.gravity_mps2,
                     root.mass_kg * env_.gravity_mps2 * root.com_m.norm());
  if (scenario_.patient.model == PatientModel::kFeedback) {
    // what he knows of his body: weight, trunk, his CoM and shoulder heights
    PatientBody pb;
    pb.weight_N = total_mass_kg_ * env_.gravity_mps2;
    pb.trunk_gravity_moment_Nm = root.mass_kg * env_.gravity_mps2 * root.com_m.norm();
    const BodyState standing = StandingState(body_, env_, 0.0);
    pb.com_height_standing_m = KinematicCenterOfMass(body_, standing).z();
    const auto shoulder_z = [&](const BodyState& st) {
      return (ForwardKinematics(body_, st)[static_cast<std::size_t>(root_)] *
              scenario_.patient.shoulder_in_root_m)
          .z();
    };
    pb.shoulder_height_standing_m = shoulder_z(standing);
    pb.shoulder_height_seated_m =
        scenario_.start.posture == StartSpec::Posture::kSeated
            ? shoulder_z(SeatedState(body_, env_, scenario_.start.knee_rad, 0.0, 0.0))
            : pb.shoulder_height_standing_m - 0.45;
    pb.feet_x_m = 0.0;
    feedback_patient_ = FeedbackPatient(scenario_.patient, pb);
  }

  Reset(scenario_.seed);
}

Plant::~Plant() = default;

void Plant::Reset(uint64_t seed) {
  // every noise stream from the run seed and the device id
  for (int i = 0; i < kNumJoints; ++i) {
    unit_noise_[i].Reseed(seed, device_id::kPowerUnitBase + static_cast<uint64_t>(i));
  }
  for (int side = 0; side < 2; ++side) {
    shoe_noise_[side].Reseed(seed, device_id::kShoeBase + static_cast<uint64_t>(side));
  }
  accel_noise_.Reseed(seed, device_id::kAccelerometer);
  NoiseSource spasm_noise(seed, device_id::kSpasmGenerator);
  spasms_ = scenario_.wearer.spasms;
  const auto drawn = DrawSpasms(scenario_.wearer.random_spasms, scenario_.duration_s, spasm_noise);
  spasms_.insert(spasms_.end(), drawn.begin(), drawn.end());

  // initial posture
  BodyState state;
  if (scenario_.start.posture == StartSpec::Posture::kSeated) {
    state = SeatedState(body_, env_, scenario_.start.knee_rad, scenario_.start.trunk_rad, 0.0);
  } else {
    state = StandingState(body_, env_, 0.0);
  }
  PlaceBody(state);

  // devices, patient, bookkeeping
  for (auto& u : units_) u.Reset();
  unit_torque_now_.fill(0.0);
  for (auto& s : shoes_) s.Reset();
  accel_.Reset();
  patient_.Reset(state.root_pitch_rad);
  feedback_patient_.Reset(state.root_pitch_rad,
                          scenario_.start.posture == StartSpec::Posture::kStanding, seed);
  monitor_ = MonitorDisplay{};
  arms_ = ArmWrench{};
  grips_.Reset();
  front_bar_N_.fill(Eigen::Vector3d::Zero());
  hoist_ = HoistForce{};
  contacts_ = ContactReport{};
  contacts_.pad_force_N.fill(Eigen::Vector3d::Zero());
  contacts_.seat_force_N.setZero();
  period_other_contacts_.clear();
  t_us_ = 0;
  truth_ = PlantTruth{};
  truth_.com_m = backend_->CenterOfMass();
  UpdateTruth(0.0);

  // settling: physics with the motors off and the patient holding his trunk (his clock runs
  // negative, so no timed step fires); not part of the run. With settle_hold the suit's
  // joints are held at the built posture meanwhile (the wearer as placed), released at t = 0
  for (int i = 0; i < kNumJoints; ++i) settle_hold_q_rad_[i] = state.q_rad[i];
  settling_ = true;
  const uint64_t period_us = scenario_.control_period_us;
  const uint64_t settle_periods =
      static_cast<uint64_t>(std::llround(scenario_.start.settle_s * 1e6)) / period_us;
  const double period_s = static_cast<double>(period_us) * 1e-6;
  for (uint64_t k = 0; k < settle_periods; ++k) {
    PatientPerception p = Perceive();
    p.t_s = -static_cast<double>(settle_periods - k) * period_s;
    arms_ = StepPatient(p, period_s);
    period_other_contacts_.clear();
    for (uint64_t n = 0; n < period_us / h_us_; ++n) PhysicsStep(false);
    UpdateTruth(period_s);
  }
  settling_ = false;

  // t = 0: clean device timing, the first samples are taken now (the accelerometer's filter
  // starts at rest in the current pose: without a settling phase it would still read 0)
  if (settle_periods == 0) {
    accel_.Step(0.0, backend_->LinkPose(root_), backend_->LinkLinearVelocity(root_),
                backend_->LinkAngularVelocity(root_));
  }
  for (auto& c : unit_channels_) c.Reset();
  for (auto& c : shoe_channels_) c.Reset();
  accel_channel_.Reset();
  measurements_ = PlantMeasurements{};
  SampleDevices(backend_->GetState());
  UpdateTruth(0.0);
}

void Plant::ApplyCommands(const std::array<PowerUnitCommand, kNumJoints>& commands) {
  for (int i = 0; i < kNumJoints; ++i) ApplyCommand(i, commands[i]);
}

void Plant::ApplyCommands(const PowerUnitCommand (&commands)[kNumJoints]) {
  for (int i = 0; i < kNumJoints; ++i) ApplyCommand(i, commands[i]);
}

void Plant::ApplyCommand(int unit, const PowerUnitCommand& command) {
  if (unit < 0 || unit >= kNumJoints) return;
  PowerUnitCommand c = command;
  if (hooks_ && !hooks_->OnCommand(unit, t_us_, &c)) return;
  units_[unit].ReceiveCommand(t_us_, c);
}

void Plant::SetMonitor(const MonitorDisplay& display) { monitor_ = display; }

bool Plant::Finished() const { return TimeS() >= scenario_.duration_s - 1e-9; }

PatientPerception Plant::Perceive() const {
  PatientPerception p;
  p.t_s = TimeS();
  p.trunk_angle_rad = truth_.trunk_angle_rad;
  p.trunk_rate_radps = truth_.trunk_rate_radps;
  p.bar_vertical_N = arms_.force_z_N;
  p.bar_horizontal_N = arms_.force_x_N;
  p.shoulder_x_m = truth_.shoulder_m.x();
  p.shoulder_vx_mps = truth_.shoulder_velocity_mps.x();
  p.shoulder_z_m = truth_.shoulder_m.z();
  p.shoulder_vz_mps = truth_.shoulder_velocity_mps.z();
  p.seat_force_N = truth_.seat_force_N;
  p.monitor = monitor_;
  return p;
}

ArmWrench Plant::StepPatient(const PatientPerception& p, double period_s) {
  if (scenario_.patient.model == PatientModel::kFeedback) {
    return feedback_patient_.Step(p, period_s);
  }
  return patient_.Step(p, period_s);
}

void Plant::Advance() {
  const uint64_t period_us = scenario_.control_period_us;
  const double period_s = static_cast<double>(period_us) * 1e-6;
  // the patient acts on what he perceives now
  arms_ = StepPatient(Perceive(), period_s);
  if (hooks_) hooks_->OnArmWrench(t_us_, &arms_);
  // the hands' scheduled grips (the 3-D body; bars.grips): a hand that lets go or reaches
  // from now on; one that reaches closes on its bar in HoldHandsOnBars
  if (scenario_.wearer.body == WearerSpec::Body::k3d) {
    std::array<bool, 2> changed{};
    grips_.Update(TimeS(), &changed);
  }
  // physics sub-steps, devices sampled on their own clocks
  period_other_contacts_.clear();
  for (uint64_t n = 0; n < period_us / h_us_; ++n) PhysicsStep(true);
  UpdateTruth(period_s);
}

void Plant::Advance(uint64_t duration_us) {
  for (uint64_t k = 0; k < duration_us / scenario_.control_period_us; ++k) Advance();
}

void Plant::PhysicsStep(bool sample_devices) {
  const BodyState s = backend_->GetState();
  const double t_s = TimeS();
  // passive legs, knee spring, spasms, then the power units
  std::array<double, kNumJoints> tau{};
  for (int side = 0; side < 2; ++side) {
    LegArray q{}, qd{};
    for (int j = 0; j < 3; ++j) {
      q[j] = s.q_rad[side * 3 + j];
      qd[j] = s.qd_radps[side * 3 + j];
    }
    double spasm = settling_ ? 0.0 : SpasmTorque(spasms_, side, t_s);
    if (hooks_ && !settling_) hooks_->OnWearerTorque(side * 3 + 1, t_us_, &spasm);
    const auto p = PassiveLegTorques(passive_, scenario_.suit.knee_spring, q, qd, spasm);
    for (int j = 0; j < 3; ++j) {
      passive_now_[side * 3 + j] = p[j];
      tau[side * 3 + j] = p[j].Total();
    }
  }
  for (int i = 0; i < kNumJoints; ++i) {
    // an unpowered or booting unit is in its power-on state (its watchdog does not run)
    if (hooks_ && !hooks_->UnitPowered(i, t_us_)) units_[i].ResetElectronics();
    double unit_tau = units_[i].Step(t_us_, h_s_, s.q_rad[i], s.qd_radps[i]);
    if (scenario_.start.settle_hold) {
      // the placement hold: the built angle, the knee spring fed forward; during the settle
      // alone (the units in their power-on state), then fading out over settle_release_s
      const double release = scenario_.start.settle_release_s;
      const double weight =
          settling_ ? 1.0 : (release > 0.0 ? std::max(0.0, 1.0 - t_s / release) : 0.0);
      const double hold =
          weight * (kSettleHoldStiffness_Nm_per_rad * (settle_hold_q_rad_[i] - s.q_rad[i]) -
                    kSettleHoldDamping_Nms_per_rad * s.qd_radps[i] - passive_now_[i].spring_Nm);
      if (settling_) units_[i].Reset();
      tau[i] += hold;
      if (settling_) unit_tau = 0.0;
    }
    if (hooks_) hooks_->OnUnitTorque(i, t_us_, &unit_tau);
    unit_torque_now_[i] = unit_tau;
    tau[i] += unit_tau;
  }
  backend_->SetJointTorques(tau);

  const Eigen::Isometry3d X_WR = backend_->LinkPose(root_);
  ApplyArms(X_WR);

  // the hoist sling on the pelvis
  const Eigen::Vector3d attach_W = X_WR * scenario_.hoist.attach_in_root_m;
  const Eigen::Vector3d v_attach_W =
      backend_->LinkLinearVelocity(root_) +
      backend_->LinkAngularVelocity(root_).cross(attach_W - X_WR.translation());
  hoist_ = HoistSling(scenario_.hoist, attach_W, v_attach_W);
  if (hoist_.tension_N > 0.0) backend_->AddExternalForce(root_, attach_W, hoist_.force_W);

  // step
  backend_->Step();
  if (!settling_) t_us_ += h_us_;

  // contacts, the slow and the differentiating sensors
  contacts_ = backend_->Contacts();
  for (const std::string& name : contacts_.other_contacts) {
    if (std::find(period_other_contacts_.begin(), period_other_contacts_.end(), name) ==
        period_other_contacts_.end()) {
      period_other_contacts_.push_back(name);
    }
  }
  for (int side = 0; side < 2; ++side) {
    double load = 0.0;
    for (int p = 0; p < kPadsPerShoe; ++p)
      load += std::max(0.0, contacts_.pad_force_N[side * 3 + p].z());
    shoes_[side].Step(h_s_, load);
  }
  accel_.Step(h_s_, backend_->LinkPose(root_), backend_->LinkLinearVelocity(root_),
              backend_->LinkAngularVelocity(root_));
  if (sample_devices) SampleDevices(backend_->GetState());
}

void Plant::SampleDevices(const BodyState& state) {
  const uint64_t t = t_us_;
  for (int i = 0; i < kNumJoints; ++i) {
    if (unit_channels_[i].Due(t)) {
      PowerUnitMeasurement m = units_[i].Measure(state.q_rad[i], unit_noise_[i]);
      // the hooks see the sample's time (the channel stamps it again on Push): without it a
      // time-dependent fault (S3 drift, S7 drift, A5 / P4 / brown-out boot windows) saw t = 0
      m.t_us = t;
      if (!hooks_ || hooks_->OnPowerUnitSample(i, &m)) {
        unit_channels_[i].Push(t, m);
      } else {
        unit_channels_[i].Skip(t);
      }
    }
    unit_channels_[i].Deliver(t);
    measurements_.power_units[i] = unit_channels_[i].Latest();
  }
  for (int side = 0; side < 2; ++side) {
    if (shoe_channels_[side].Due(t)) {
      std::array<double, kPadsPerShoe> pads{};
      for (int p = 0; p < kPadsPerShoe; ++p)
        pads[p] = std::max(0.0, contacts_.pad_force_N[side * 3 + p].z());
      ShoeMeasurement m = shoes_[side].Measure(pads, shoe_noise_[side]);
      m.t_us = t;
      if (!hooks_ || hooks_->OnShoeSample(side, &m)) {
        shoe_channels_[side].Push(t, m);
      } else {
        shoe_channels_[side].Skip(t);
      }
    }
    shoe_channels_[side].Deliver(t);
    measurements_.shoes[side] = shoe_channels_[side].Latest();
  }
  if (accel_channel_.Due(t)) {
    AccelMeasurement m = accel_.Measure(accel_noise_);
    m.t_us = t;
    if (!hooks_ || hooks_->OnAccelSample(&m)) {
      accel_channel_.Push(t, m);
    } else {
      accel_channel_.Skip(t);
    }
  }
  accel_channel_.Deliver(t);
  measurements_.accel = accel_channel_.Latest();
}

void Plant::UpdateTruth(double period_s) {
  PlantTruth& tr = truth_;
  const BodyState s = backend_->GetState();
  tr.t_us = t_us_;
  // joints and actuation
  for (int i = 0; i < kNumJoints; ++i) {
    tr.q_rad[i] = s.q_rad[i];
    tr.qd_radps[i] = s.qd_radps[i];
    const PowerUnitState& u = units_[i].State();
    tr.tau_cmd_Nm[i] = u.command_Nm;
    tr.tau_applied_Nm[i] = unit_torque_now_[i];
    tr.tau_motor_Nm[i] = u.motor_torque_Nm;
    tr.passive[i] = passive_now_[i];
    tr.tau_passive_Nm[i] = passive_now_[i].Total();
    tr.unit_enabled[i] = u.enabled;
    tr.unit_fault[i] = u.fault;
  }
  // pads, COP, support
  double total = 0.0, moment = 0.0;
  for (int p = 0; p < kNumPads; ++p) {
    tr.pad_normal_N[p] = std::max(0.0, contacts_.pad_force_N[p].z());
    const Eigen::Vector3d pad_W = backend_->LinkPose(pad_link_[p]) * pad_in_link_m_[p];
    tr.pad_x_m[p] = pad_W.x();
    tr.pad_y_m[p] = pad_W.y();
    total += tr.pad_normal_N[p];
    moment += tr.pad_normal_N[p] * tr.pad_x_m[p];
  }
  for (int side = 0; side < 2; ++side) {
    const std::size_t first = static_cast<std::size_t>(side) * 3;
    tr.sole_load_N[side] =
        tr.pad_normal_N[first] + tr.pad_normal_N[first + 1] + tr.pad_normal_N[first + 2];
    const Eigen::Vector3d ankle_W = backend_->LinkPose(ankle_link_[side]).translation();
    tr.ankle_x_m[side] = ankle_W.x();
    tr.ankle_y_m[side] = ankle_W.y();
  }
  const double ankle_x = 0.5 * (tr.ankle_x_m[0] + tr.ankle_x_m[1]);
  const double heel_x = 0.5 * (tr.pad_x_m[2] + tr.pad_x_m[5]);
  const double toe_x = 0.5 * (tr.pad_x_m[0] + tr.pad_x_m[3]);
  if (total > 1.0) {
    const double x_cop_W = moment / total;
    tr.x_cop_m = x_cop_W - ankle_x;
    tr.cop_pct = 100.0 * (x_cop_W - heel_x) / (toe_x - heel_x);
  } else {
    tr.x_cop_m = kNaN;
    tr.cop_pct = kNaN;
  }
  tr.support_heel_x_m = kNaN;
  tr.support_toe_x_m = kNaN;
  for (int side = 0; side < 2; ++side) {
    if (tr.sole_load_N[side] <= kLoadedFoot_N) continue;
    const std::size_t first = static_cast<std::size_t>(side) * 3;
    const double h = tr.pad_x_m[first + 2], t = tr.pad_x_m[first];
    tr.support_heel_x_m = std::isnan(tr.support_heel_x_m) ? h : std::min(tr.support_heel_x_m, h);
    tr.support_toe_x_m = std::isnan(tr.support_toe_x_m) ? t : std::max(tr.support_toe_x_m, t);
  }
  // centre of mass, trunk, pelvis
  const Eigen::Vector3d com = backend_->CenterOfMass();
  tr.com_velocity_mps =
      period_s > 0.0 ? Eigen::Vector3d((com - tr.com_m) / period_s) : Eigen::Vector3d::Zero();
  tr.com_m = com;
  const Eigen::Isometry3d X_WR = backend_->LinkPose(root_);
  tr.trunk_angle_rad = std::atan2(X_WR.linear()(0, 2), X_WR.linear()(2, 2));
  tr.trunk_rate_radps = backend_->LinkAngularVelocity(root_).y();
  tr.pelvis_m = X_WR.translation();
  tr.pelvis_velocity_mps = backend_->LinkLinearVelocity(root_);
  {
    const Eigen::Vector3d shoulder = X_WR * scenario_.patient.shoulder_in_root_m;
    // (rigid body: v_shoulder = v_pelvis + w x r)
    const Eigen::Vector3d w(0.0, tr.trunk_rate_radps, 0.0);
    tr.shoulder_velocity_mps = tr.pelvis_velocity_mps + w.cross(shoulder - tr.pelvis_m);
    tr.shoulder_m = shoulder;
  }
  // external loads and sensors' truth
  tr.seat_force_N = contacts_.seat_force_N.z();
  tr.hoist_force_N = hoist_.tension_N;
  tr.arms = arms_;
  tr.accel_true_mps2 = accel_.TrueSpecificForce();
  for (int side = 0; side < 2; ++side) tr.airbag_true_kg[side] = shoes_[side].AirBagTrueKg();
  tr.other_contacts = period_other_contacts_;
  UpdateLateralTruth();
}

void Plant::ApplyArms(const Eigen::Isometry3d& X_WR) {
  // each hand's share of the wrench (the feedback patient's own hands, or half and half)
  hands_ = SplitHands(arms_, scenario_.patient.model == PatientModel::kFeedback
                                 ? &feedback_patient_.Hands()
                                 : nullptr);
  // the force at the shoulder point(s) and the pitch couple as two opposite forces
  const Eigen::Vector3d shoulder_W = X_WR * scenario_.patient.shoulder_in_root_m;
  bool any_held = true;
  if (scenario_.wearer.body == WearerSpec::Body::k3d) {
    // only a hand closed on its parallel bar carries his share of the wrench (a released or
    // reaching hand carries nothing; the front bar's force is its own, HoldHandsOnBars)
    any_held = false;
    for (int side = 0; side < 2; ++side) {
      const HandGrip& g = grips_.Hand(side);
      if (g.state != GripState::kHeld) {
        hands_[side].setZero();
      } else {
        any_held = true;
        if (g.bar != GripBar::kParallel) hands_[side].setZero();
      }
    }
    HoldHandsOnBars(X_WR);
    // the bars' force: the arms as struts from each bar to its own shoulder joint
    for (int side = 0; side < 2; ++side) {
      if (hands_[side].isZero(0.0)) continue;
      const Eigen::Vector3d at_R =
          scenario_.patient.shoulder_in_root_m + Eigen::Vector3d(0.0, shoulder_y_m_[side], 0.0);
      backend_->AddExternalForce(root_, X_WR * at_R, hands_[side]);
    }
  } else if (arms_.force_x_N != 0.0 || arms_.force_z_N != 0.0) {
    backend_->AddExternalForce(root_, shoulder_W,
                               Eigen::Vector3d(arms_.force_x_N, 0.0, arms_.force_z_N));
  }
  // (the trunk couple needs a hand on a bar)
  if (arms_.moment_y_Nm != 0.0 && any_held) {
    const double f = arms_.moment_y_Nm / (2.0 * kCoupleHalfArm_m);
    const Eigen::Vector3d up(0.0, 0.0, kCoupleHalfArm_m);
    backend_->AddExternalForce(root_, shoulder_W + up, Eigen::Vector3d(f, 0.0, 0.0));
    backend_->AddExternalForce(root_, shoulder_W - up, Eigen::Vector3d(-f, 0.0, 0.0));
  }
}

void Plant::PlaceBody(const BodyState& state) {
  if (scenario_.wearer.body == WearerSpec::Body::k3d) {
    const FloatingState f = ArmsOnBars(body_, state, grip_);
    backend_->SetFloatingState(f);
    // the bars stand under the shoulders as he starts
    for (int side = 0; side < 2; ++side) {
      bar_y_m_[side] = (f.root_orientation * arms_3d_[side].shoulder_in_root_m +
                        f.root_position_m).y();
    }
    bar_lateral_N_.fill(0.0);
    // the front bar: bars.front.x_m ahead of the ankle axes
    front_bar_x_m_ = 0.5 * (backend_->LinkPose(ankle_link_[0]).translation().x() +
                            backend_->LinkPose(ankle_link_[1]).translation().x()) +
                     scenario_.bars.front_x_m;
  } else {
    backend_->SetState(state);
  }
}

void Plant::UpdateLateralTruth() {
  PlantTruth& tr = truth_;
  tr.body_3d = scenario_.wearer.body == WearerSpec::Body::k3d;
  // (pad_y_m and ankle_y_m come with their x in UpdateTruth, from the same poses)
  const double mid_y = 0.5 * (tr.ankle_y_m[0] + tr.ankle_y_m[1]);
  tr.y_cop_m = LateralCop(tr.pad_normal_N, tr.pad_y_m, mid_y);
  std::array<double, kNumPads> measured{};
  for (int side = 0; side < 2; ++side) {
    for (int p = 0; p < kPadsPerShoe; ++p) {
      measured[static_cast<std::size_t>(side * 3 + p)] = measurements_.shoes[side].frf_N[p];
    }
  }
  tr.y_cop_meas_m = LateralCop(measured, tr.pad_y_m, mid_y);
  const Eigen::Vector2d roll_yaw = RollYaw(backend_->LinkPose(root_).linear());
  tr.pelvis_roll_rad = roll_yaw.x();
  tr.pelvis_yaw_rad = roll_yaw.y();
  tr.hand_force_N = hands_;
  if (tr.body_3d) {
    // what each hand carries (hand_grip.hpp), and the bars' wrench as applied: the shares of
    // the hands on their parallel bars
    const Eigen::Isometry3d X_WR = backend_->LinkPose(root_);
    tr.arms.force_x_N = 0.0;
    tr.arms.force_z_N = 0.0;
    bool any_held = false;
    for (int side = 0; side < 2; ++side) {
      const HandGrip& g = grips_.Hand(side);
      tr.hand_grip[side] = g;
      if (g.state == GripState::kHeld && g.bar == GripBar::kFront) {
        tr.hand_force_N[side] = front_bar_N_[side];
      } else {
        tr.hand_force_N[side].y() = g.state == GripState::kHeld ? bar_lateral_N_[side] : 0.0;
      }
      any_held = any_held || g.state == GripState::kHeld;
      tr.arms.force_x_N += hands_[side].x();
      tr.arms.force_z_N += hands_[side].z();
      const ArmChain& arm = arms_3d_[side];
      tr.hand_force_at_m[side] =
          g.bar == GripBar::kFront
              ? X_WR * arm.shoulder_in_root_m
              : X_WR * (scenario_.patient.shoulder_in_root_m +
                        Eigen::Vector3d(0.0, shoulder_y_m_[side], 0.0));
      if (arm.fore >= 0) tr.hand_m[side] = backend_->LinkPose(arm.fore) * arm.hand_in_fore_m;
    }
    if (!any_held) tr.arms.moment_y_Nm = 0.0;
  }
  tr.passive_joint_q_rad.fill(0.0);
  if (tr.body_3d) {
    const FloatingState f = backend_->GetFloatingState();
    for (int t = 0; t < 2 * kNumTracedPassive; ++t) {
      const int slot = traced_passive_slot_[t];
      if (slot >= 0 && static_cast<std::size_t>(slot) < f.passive_q_rad.size()) {
        tr.passive_joint_q_rad[t] = f.passive_q_rad[static_cast<std::size_t>(slot)];
      }
    }
  }
}

}  // namespace halemu::emu
