// SPDX-License-Identifier: MIT
// Closed loop against a simple analytic plant written here: a planar three-link chain
// (shank, thigh, head-arms-trunk; both legs lumped, foot pinned to the floor) with de Leva
// masses for a 68 kg man plus the suit (NOT the controller's Table 1 model), the suit's knee
// springs, passive joint damping and ankle stiffness, a compliant seat under the hip, bars
// that carry part of his weight, and a wearer who leans forward to announce the rise and
// pushes back on the bars to announce the descent. The floor reaction and its COP come from
// the ankle torque, the accelerometer from the hip point's acceleration. It checks that the
// signs of the whole chain (sensing, references, law, limits) stand him up, hold him and sit
// him down with the COP inside the feet; the emulator's Bullet plant is the real test.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "halemu/fw/controller.hpp"
#include "rig.hpp"

namespace halemu::fw {
namespace {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>;

constexpr double kG = 9.81;

// The plant's own body: de Leva (male) for 68 kg, 1.60 m, with suit parts on each link.
struct Plant {
  // lumped over both legs
  double m1 = 2 * (2.94 + 0.93 + 1.8);   // shanks + feet + suit shank frames, kg
  double m2 = 2 * (9.63 + 2.6);          // thighs + suit thigh frames, kg
  double m3 = 41.0 + 4.4;                // HAT + suit waist, kg
  double l1 = 0.45, l2 = 0.38;           // m (de Leva-ish thigh for 1.60 m)
  double s1 = 0.22, s2 = 0.38 - 0.4095 * 0.38, s3 = 0.30;  // CoM from the lower joint, m
  double i1 = 0.08, i2 = 0.25, i3 = 2.0;  // about the CoM, kg m^2
  double joint_damping = 2.0;             // N m s/rad, both legs
  double ankle_stiffness = 80.0;          // N m/rad, both legs, passive
  double seat_z = 0.45, seat_k = 4.0e4, seat_c = 3.0e3, seat_friction_c = 2.0e3;
  double seat_x = -0.38 + 0.45 * std::sin(0.175);  // where the buttocks rest, m
  bool seat_present = true;               // false: the chair was taken away (W5)
  double bar_support_N = 150.0;           // arms unload part of the weight
  // seated with the feet drawn back (shank 10 deg forward, the usual clinical preparation),
  // thigh horizontal, trunk upright
  Vec3 q{0.175, M_PI / 2 + 0.175, M_PI / 2};  // ankle, knee, hip
  double ankle_neutral = 0.0;             // passive ankle moment is zero here, rad
  Vec3 qd{0, 0, 0};
  // the wearer's own action
  double patient_lean_target = 0.0;   // trunk angle he holds with his arms (<0: relaxed)
  double push_back_N = 0.0;           // horizontal push on the bars (backwards positive)
  double pull_forward_N = 0.0;        // horizontal pull on the bars while preparing
  // the soles' air bags: pneumatic load cells with the plant's 0.5 s lag, kg per foot
  double bag_time_constant_s = 0.5;
  double bag_kg = -1.0;  // (< 0: not yet measured, starts at the load)
  // outputs of the last step
  double floor_fz = 0.0, cop_x = 0.0;
  std::array<double, 2> hip_acc{0, 0};
  std::array<double, 2> hip_vel{0, 0};
};

struct Kin {
  std::array<std::array<double, 2>, 4> p;  // com1, com2, com3, hip
  std::array<std::array<Vec3, 2>, 4> j;    // d p / d q (x, z rows)
  std::array<Vec3, 3> dphi;
};

Kin Kinematics(const Plant& pl, const Vec3& q) {
  Kin k{};
  const double phi[3] = {q[0], q[0] - q[1], q[0] - q[1] + q[2]};
  k.dphi = {Vec3{1, 0, 0}, Vec3{1, -1, 0}, Vec3{1, -1, 1}};
  auto add = [&](int point, double len, int link) {
    k.p[point][0] += len * std::sin(phi[link]);
    k.p[point][1] += len * std::cos(phi[link]);
    for (int c = 0; c < 3; ++c) {
      k.j[point][0][c] += len * std::cos(phi[link]) * k.dphi[link][c];
      k.j[point][1][c] += -len * std::sin(phi[link]) * k.dphi[link][c];
    }
  };
  add(0, pl.s1, 0);
  add(1, pl.l1, 0);
  add(1, pl.s2, 1);
  add(2, pl.l1, 0);
  add(2, pl.l2, 1);
  add(2, pl.s3, 2);
  add(3, pl.l1, 0);
  add(3, pl.l2, 1);
  return k;
}

Mat3 MassMatrix(const Plant& pl, const Vec3& q) {
  const Kin k = Kinematics(pl, q);
  const double m[3] = {pl.m1, pl.m2, pl.m3};
  const double in[3] = {pl.i1, pl.i2, pl.i3};
  Mat3 mm{};
  for (int i = 0; i < 3; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        mm[r][c] += m[i] * (k.j[i][0][r] * k.j[i][0][c] + k.j[i][1][r] * k.j[i][1][c]) +
                    in[i] * k.dphi[i][r] * k.dphi[i][c];
      }
    }
  }
  return mm;
}

Vec3 Solve(Mat3 a, Vec3 b) {
  // Gaussian elimination with partial pivoting (3x3)
  for (int c = 0; c < 3; ++c) {
    int piv = c;
    for (int r = c + 1; r < 3; ++r) if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    std::swap(a[c], a[piv]);
    std::swap(b[c], b[piv]);
    for (int r = c + 1; r < 3; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < 3; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  Vec3 x{};
  for (int r = 2; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < 3; ++k) s -= a[r][k] * x[k];
    x[r] = s / a[r][r];
  }
  return x;
}

// One plant step of h with the suit's commanded torques (lumped: left + right).
void PlantStep(Plant& pl, const Outputs& out, double h) {
  const Kin k = Kinematics(pl, pl.q);
  const Mat3 mm = MassMatrix(pl, pl.q);
  // Coriolis/centrifugal from the mass matrix: C qd = Mdot qd - 1/2 d/dq (qd' M qd)
  Vec3 cqd{};
  const double e = 1e-6;
  for (int kq = 0; kq < 3; ++kq) {
    Vec3 qp = pl.q, qm = pl.q;
    qp[kq] += e;
    qm[kq] -= e;
    const Mat3 mp = MassMatrix(pl, qp), mn = MassMatrix(pl, qm);
    double quad = 0.0;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        const double dm = (mp[r][c] - mn[r][c]) / (2 * e);
        cqd[r] += dm * pl.qd[kq] * pl.qd[c];
        quad += pl.qd[r] * dm * pl.qd[c];
      }
    }
    cqd[kq] -= 0.5 * quad;
  }
  // generalised forces
  Vec3 tau{};
  const int idx[3] = {kAnkle, kKnee, kHip};
  for (int c = 0; c < 3; ++c) {
    for (int side = 0; side < 2; ++side) {
      const int j = JointIndex(side, idx[c]);
      if (out.enable[j]) tau[c] += out.torque_cmd_Nm[j];
    }
    tau[c] -= pl.joint_damping * pl.qd[c];
  }
  // the suit's knee springs (two), the ankles' passive stiffness
  if (pl.q[1] > 0) tau[1] += -2.0 * 0.03 * (123.6 + 26480.0 * 0.03 * pl.q[1]);
  tau[0] -= pl.ankle_stiffness * (pl.q[0] - pl.ankle_neutral);
  const double tau_ankle_total = tau[0];
  // (his trunk action, applied as a hip torque below)
  // the wearer pulls his trunk forward with his arms on the bars (acts at the hip)
  const double phi3 = pl.q[0] - pl.q[1] + pl.q[2];
  const double phi3d = pl.qd[0] - pl.qd[1] + pl.qd[2];
  double trunk_torque = 0.0;
  if (pl.patient_lean_target >= 0.0) {
    trunk_torque = 300.0 * (pl.patient_lean_target - phi3) - 60.0 * phi3d;
  }
  // external forces: seat under the hip, bars on the trunk
  const double hip_z = k.p[3][1];
  double hvx = 0, hvz = 0;
  for (int c = 0; c < 3; ++c) {
    hvx += k.j[3][0][c] * pl.qd[c];
    hvz += k.j[3][1][c] * pl.qd[c];
  }
  tau[2] += trunk_torque;
  double seat_fz = 0.0, seat_fx = 0.0;
  if (pl.seat_present && hip_z < pl.seat_z) {
    seat_fz = std::fmax(0.0, pl.seat_k * (pl.seat_z - hip_z) - pl.seat_c * hvz);
    // viscous friction on the seat, bounded by Coulomb
    seat_fx = -pl.seat_friction_c * hvx;
    seat_fx = std::fmax(-0.5 * seat_fz, std::fmin(0.5 * seat_fz, seat_fx));
  }
  const double bar_fz = pl.bar_support_N;
  const double bar_fx = pl.pull_forward_N - pl.push_back_N;
  Vec3 gen{};
  for (int c = 0; c < 3; ++c) {
    // gravity
    gen[c] -= kG * (pl.m1 * k.j[0][1][c] + pl.m2 * k.j[1][1][c] + pl.m3 * k.j[2][1][c]);
    gen[c] += k.j[3][0][c] * seat_fx + k.j[3][1][c] * seat_fz;
    gen[c] += k.j[2][0][c] * bar_fx + k.j[2][1][c] * bar_fz;
    gen[c] += tau[c] - cqd[c];
  }
  const Vec3 qdd = Solve(mm, gen);
  // floor reaction: everything the body needs vertically, minus seat and bars; COP from
  // the massless pinned foot: x_cop = -tau_ankle / F_z
  double acc_z = 0.0;
  const double m[3] = {pl.m1, pl.m2, pl.m3};
  for (int i = 0; i < 3; ++i) {
    double a = 0.0;
    for (int c = 0; c < 3; ++c) a += k.j[i][1][c] * qdd[c];
    acc_z += m[i] * a;  // (velocity-product terms neglected: quasi-static)
  }
  pl.floor_fz = acc_z + (pl.m1 + pl.m2 + pl.m3) * kG - seat_fz - bar_fz;
  pl.cop_x = pl.floor_fz > 1.0 ? -tau_ankle_total / pl.floor_fz : 0.0;
  // semi-implicit Euler
  for (int c = 0; c < 3; ++c) {
    pl.qd[c] += h * qdd[c];
    pl.q[c] += h * pl.qd[c];
  }
  const Kin k2 = Kinematics(pl, pl.q);
  double nvx = 0, nvz = 0;
  for (int c = 0; c < 3; ++c) {
    nvx += k2.j[3][0][c] * pl.qd[c];
    nvz += k2.j[3][1][c] * pl.qd[c];
  }
  pl.hip_acc = {(nvx - pl.hip_vel[0]) / h, (nvz - pl.hip_vel[1]) / h};
  pl.hip_vel = {nvx, nvz};
}

// Sensor noise (seeded): pots +-2 counts, pads 5 N rms, air bags 0.5 kg rms, accelerometer
// 0.05 m/s^2 rms, current 0.1 A rms.
struct Noise {
  std::mt19937 rng{42};
  bool on = false;
  double Gauss(double sigma) {
    std::normal_distribution<double> n(0.0, sigma);
    return on ? n(rng) : 0.0;
  }
  int Counts() {
    std::uniform_int_distribution<int> u(-2, 2);
    return on ? u(rng) : 0;
  }
};

Inputs Measure(const Plant& pl, const Outputs& last, uint64_t t_us, const Params& p,
               Noise* noise) {
  Inputs in;
  in.t_us = t_us;
  const int idx[3] = {kAnkle, kKnee, kHip};
  for (int side = 0; side < 2; ++side) {
    for (int c = 0; c < 3; ++c) {
      const int j = JointIndex(side, idx[c]);
      in.power_unit[j].pot_counts =
          static_cast<uint16_t>(test::PotCounts(pl.q[c]) + noise->Counts());
      in.power_unit[j].current_A = static_cast<float>(
          (last.enable[j] ? last.torque_cmd_Nm[j] / p.torque_per_current_Nm_per_A[j] : 0.0F) +
          noise->Gauss(0.1));
      in.power_unit[j].status.enabled = last.enable[j];
      in.power_unit[j].fresh = true;
    }
    in.shoe[side].frf_N = test::PadForces(std::fmax(0.0, 0.5 * pl.floor_fz), pl.cop_x);
    for (float& f : in.shoe[side].frf_N) {
      f = static_cast<float>(std::fmax(0.0, f + noise->Gauss(5.0)));
    }
    in.shoe[side].airbag_kg = static_cast<float>(std::fmax(0.0, pl.bag_kg) + noise->Gauss(0.5));
    in.shoe[side].fresh = true;
  }
  const double phi = pl.q[0] - pl.q[1] + pl.q[2];
  const double vx = pl.hip_acc[0];
  const double vz = pl.hip_acc[1] + kG;
  in.accel.specific_force_mps2 = {
      static_cast<float>(std::cos(phi) * vx - std::sin(phi) * vz + noise->Gauss(0.05)),
      static_cast<float>(noise->Gauss(0.05)),
      static_cast<float>(std::sin(phi) * vx + std::cos(phi) * vz + noise->Gauss(0.05))};
  in.accel.fresh = true;
  return in;
}

// What one closed-loop run shows.
struct RunResult {
  double t_phase1 = -1, t_phase2 = -1, t_phase3 = -1, t_seated = -1;
  double push_at = -1;
  double cop_min = 1e9, cop_max = -1e9;
  uint32_t faults = 0;
  int transitions = 0;
  double final_hip_z = 0;
  double min_hip_z_in_hold = 1e9;
  double max_sink_mps = 0.0;  // fastest downward hip speed, m/s
  double hip_z_at_stop = -1.0;          // hip height when the E-stop was pressed, m
  double max_sink_in_hold_mps = 0.0;    // fastest downward hip speed while stopped, m/s
  bool phase_changed_in_hold = false;   // a phase other than 1 shown while stopped
  bool seating_shown = false;           // phase 4 (the torque decay) was shown
  double min_hip_z_descent = 1e9;       // lowest hip from the descent's start on, m
  double max_sink_descent_mps = 0.0;    // fastest downward hip speed from then on, m/s
  double t_unit_fault = -1.0;           // a UnitFault began, s
  double t_partial_torque = -1.0;       // bit 25 first latched, s
};

// One power unit delivering `fraction` of its command from `after_s` into `phase` on: its
// current either follows the torque it delivers (the current's channel sees it) or reads
// the command (the torque lost past the current sensor: only the motion shows it).
struct UnitFault {
  int joint = 0;
  double fraction = 0.5;
  bool current_follows = true;
  Phase phase = Phase::kStanding;
  double after_s = 1.0;
};

// The last part of the descent: the hip this close above the seat. There the feet cannot
// hold his CoM any more (it is behind the heels whatever the trunk does: the seat is behind
// the feet) and the seat takes him; the COP is checked above it, the sinking speed all the
// way (the emulator's oracle calls more than 0.5 m/s a fall), m.
constexpr double kSeatApproachM = 0.10;

// This plant's wearer does not brace on the bars (they only carry part of his weight), so
// his standing COP sits at the reference; the default 3.5 cm is set for the braced trial
// patient of worlds/ (docs/controller.md). The clinic sets it per wearer; here 5 cm.
Params AnalyticPlantParams() {
  Params p = DefaultParams();
  p.cop_ref_m = 0.05F;
  // (his pull fades as his hips come over his feet: the ankles keep their full CoM gain)
  p.rise_ankle_gain_fraction = 1.0F;
  return p;
}

// His push back on the bars to ask for the descent: enough to move the COP out of the
// reference region (~4 cm), not so much that the heel-limited ankles cannot hold him (80 N
// tipped him over his heels before the descent began; 40 N took the COP to the heel edge), N
constexpr double kAskToSitPushN = 25.0;

RunResult RunCycle(const Params& p, double push_after_standing_s, bool noisy = false,
                   double estop_after_rise_start_s = -1.0, double estop_hold_s = 3.0,
                   bool chair_taken_away = false, const UnitFault* unit_fault = nullptr) {
  RunResult r;
  Noise noise;
  noise.on = noisy;
  State s;
  if (Init(p, &s).status != ParamStatus::kOk) return r;
  Plant pl;
  Outputs out;
  const int sub = 10;
  const double h = 1e-3 / sub;
  uint64_t t_us = 1000000;
  Phase last_phase = Phase::kSitting;
  const bool trace = std::getenv("CL_TRACE") != nullptr;
  double t_fault_phase = -1.0;
  for (int i = 0; i < 30000 && r.transitions < 5; ++i) {
    const double t = i * 1e-3;
    const Phase now = out.telemetry.phase;
    // the wearer leans at 1.5 s and pulls himself forward on the bars
    if (t > 1.5 && now == Phase::kSitting && r.t_phase1 < 0) {
      pl.patient_lean_target = 0.45;
      pl.pull_forward_N = 40.0;
    }
    // he keeps his lean until his buttocks leave the seat, then lets the suit move his trunk
    if (now != Phase::kSitting && Kinematics(pl, pl.q).p[3][1] > pl.seat_z + 0.03) {
      pl.patient_lean_target = -1.0;
    }
    // during the transfers he pulls while his hips are behind his feet (less going down)
    if (now == Phase::kSitToStand || now == Phase::kStandToSit) {
      const double hip_x = Kinematics(pl, pl.q).p[3][0];
      const double most = now == Phase::kSitToStand ? 100.0 : 50.0;
      pl.pull_forward_N = most * std::fmin(1.0, std::fmax(0.0, -hip_x / 0.15));
    }
    if (now == Phase::kStanding || now == Phase::kSeating) pl.pull_forward_N = 0.0;
    // landing: he sits up again with his arms
    if (now == Phase::kSeating || (now == Phase::kSitting && r.t_phase3 > 0)) {
      pl.patient_lean_target = 0.1;
    }
    // standing: after a while he pushes back on the bars to ask for the descent
    const bool push = r.t_phase2 > 0 && t > r.t_phase2 + push_after_standing_s &&
                      now == Phase::kStanding;
    if (push && r.push_at < 0) r.push_at = t;
    pl.push_back_N = push ? kAskToSitPushN : 0.0;
    // the air bags follow the sole load with their lag
    const double sole_kg = std::fmax(0.0, 0.5 * pl.floor_fz) / kG;
    pl.bag_kg = pl.bag_kg < 0.0 ? sole_kg
                                : pl.bag_kg + (1.0 - std::exp(-1e-3 / pl.bag_time_constant_s)) *
                                                  (sole_kg - pl.bag_kg);
    // the unit fault: the torque the plant gets, and the current the unit reports
    Outputs applied = out;
    if (unit_fault != nullptr && now == unit_fault->phase && t_fault_phase < 0.0) t_fault_phase = t;
    if (unit_fault != nullptr && t_fault_phase >= 0.0 && t >= t_fault_phase + unit_fault->after_s) {
      if (r.t_unit_fault < 0.0) r.t_unit_fault = t;
      applied.torque_cmd_Nm[unit_fault->joint] *= static_cast<float>(unit_fault->fraction);
    }
    const bool follows = unit_fault == nullptr || unit_fault->current_follows;
    Inputs in = Measure(pl, follows ? applied : out, t_us, p, &noise);
    // optional: the therapist presses the E-stop during the rise, releases it, restarts
    if (estop_after_rise_start_s >= 0.0 && r.t_phase1 > 0) {
      const double since = t - r.t_phase1;
      in.estop = since > estop_after_rise_start_s && since < estop_after_rise_start_s + estop_hold_s;
      in.restart_request = since > estop_after_rise_start_s + estop_hold_s + 0.1 &&
                           since < estop_after_rise_start_s + estop_hold_s + 0.2;
      if (in.estop) {
        r.min_hip_z_in_hold = std::fmin(r.min_hip_z_in_hold, Kinematics(pl, pl.q).p[3][1]);
        r.max_sink_in_hold_mps = std::fmax(r.max_sink_in_hold_mps, -pl.hip_vel[1]);
        if (r.hip_z_at_stop < 0.0) r.hip_z_at_stop = Kinematics(pl, pl.q).p[3][1];
        if (out.telemetry.phase != Phase::kSitToStand) r.phase_changed_in_hold = true;
      }
    }
    out = Step(p, in, &s);
    t_us += 1000;
    applied = out;
    if (r.t_unit_fault >= 0.0) {
      applied.torque_cmd_Nm[unit_fault->joint] *= static_cast<float>(unit_fault->fraction);
    }
    for (int k = 0; k < sub; ++k) PlantStep(pl, applied, h);
    if ((out.telemetry.fault_bits & kFaultPartialTorque) != 0 && r.t_partial_torque < 0.0) {
      r.t_partial_torque = t;
    }
    // a unit fault's run ends 3 s after its onset (the stop holds him: no cycle to finish)
    if (r.t_unit_fault >= 0.0 && t > r.t_unit_fault + 3.0) break;
    const Phase ph = out.telemetry.phase;
    // W5: the chair is taken away while he stands
    if (chair_taken_away && ph == Phase::kStanding) pl.seat_present = false;
    if (ph == Phase::kSeating) r.seating_shown = true;
    if (r.t_phase3 > 0) {
      r.min_hip_z_descent = std::fmin(r.min_hip_z_descent, Kinematics(pl, pl.q).p[3][1]);
      r.max_sink_descent_mps = std::fmax(r.max_sink_descent_mps, -pl.hip_vel[1]);
    }
    // CL_TRACE=1 prints the run (diagnostics only)
    if (trace && i % 100 == 0) {
      const Kin kk = Kinematics(pl, pl.q);
      std::printf("t %5.2f ph %d hip x %6.3f z %6.3f q %6.3f %6.3f %6.3f fz %6.1f cop %6.3f "
                  "cmd %6.1f %6.1f %6.1f faults %x href %6.3f sat %d trim %6.3f\n",
                  t, static_cast<int>(ph), kk.p[3][0], kk.p[3][1], pl.q[0], pl.q[1], pl.q[2],
                  pl.floor_fz, pl.cop_x, out.torque_cmd_Nm[0], out.torque_cmd_Nm[1],
                  out.torque_cmd_Nm[2], out.telemetry.fault_bits, out.telemetry.hip_ref_rad[0],
                  int(out.telemetry.hip_ref_saturated[0]), out.telemetry.cop_trim_m);
    }
    if (ph != last_phase) {
      ++r.transitions;
      if (ph == Phase::kSitToStand) r.t_phase1 = t;
      if (ph == Phase::kStanding) r.t_phase2 = t;
      if (ph == Phase::kStandToSit) r.t_phase3 = t;
      if (ph == Phase::kSitting) r.t_seated = t;
      last_phase = ph;
    }
    r.max_sink_mps = std::fmax(r.max_sink_mps, -pl.hip_vel[1]);
    if ((ph == Phase::kSitToStand || ph == Phase::kStanding || ph == Phase::kStandToSit) &&
        pl.floor_fz > 100.0 && Kinematics(pl, pl.q).p[3][1] > pl.seat_z + kSeatApproachM) {
      r.cop_min = std::fmin(r.cop_min, pl.cop_x);
      r.cop_max = std::fmax(r.cop_max, pl.cop_x);
    }
    r.faults |= out.telemetry.fault_bits & ~static_cast<uint32_t>(kFaultEstop);
  }
  r.final_hip_z = Kinematics(pl, pl.q).p[3][1];
  return r;
}

TEST(ClosedLoop, DefaultParamsStandAMismatchedPlantUpAndSitHimDown) {
  // Table-1 model against de Leva plant: the full cycle, COP inside the feet, no fault
  const RunResult r = RunCycle(AnalyticPlantParams(), 2.0);
  EXPECT_EQ(r.faults, 0U);
  EXPECT_EQ(r.transitions, 5) << "0-1-2-3-4-0";
  EXPECT_GT(r.t_phase1, 1.5);
  ASSERT_GT(r.t_phase2, 0.0) << "never stood up";
  EXPECT_LT(r.t_phase2 - r.t_phase1, 8.0);
  // the COP stayed inside the feet (heel pad -0.05, toe pad 0.18) until the seat was near
  EXPECT_GT(r.cop_min, -0.05);
  EXPECT_LT(r.cop_max, 0.18);
  EXPECT_NEAR(r.final_hip_z, Plant{}.seat_z, 0.03) << "seated again";
  EXPECT_LT(r.max_sink_mps, 0.5) << "no drop onto the seat";
  // standing lasted at least the settle time (with this mismatch the COP drifts behind
  // the region and the descent may begin before he pushes: see docs/controller.md)
  ASSERT_GT(r.t_phase3, 0.0);
  EXPECT_GE(r.t_phase3 - r.t_phase2, 1.0);
}

TEST(ClosedLoop, WithStopLoweringAnEmergencyStopMidRiseLowersHimSlowly) {
  // (stop_lowers_rise on) E-stop 1.2 s into the rise (hip ~20 cm above the seat), released after 3 s, then a
  // restart: the stop lowers him back towards the seat, the hip height sinking at most at
  // stop_lowering_speed_mps along its plan (0.06 m/s; the oracle's fall is 0.15 m/s without
  // a sit commanded); no phase is taken while stopped; the restart continues as a descent
  Params p = AnalyticPlantParams();
  p.stop_lowers_rise = true;
  const RunResult r = RunCycle(p, 2.0, false, 1.2, 3.0);
  EXPECT_EQ(r.faults, 0U) << "no fault besides the E-stop";
  ASSERT_GT(r.hip_z_at_stop, Plant{}.seat_z + 0.10) << "stopped well above the seat";
  EXPECT_LT(r.min_hip_z_in_hold, r.hip_z_at_stop - 0.10) << "lowered";
  EXPECT_LT(r.max_sink_in_hold_mps, 0.15) << "slowly";
  EXPECT_FALSE(r.phase_changed_in_hold);
  // the restart continues as a descent: 1 -> 3 -> 4 -> 0
  EXPECT_LT(r.t_phase2, 0.0) << "no standing after a stop mid-rise";
  EXPECT_GT(r.t_phase3, 0.0);
  EXPECT_GT(r.t_seated, 0.0);
  EXPECT_NEAR(r.final_hip_z, Plant{}.seat_z, 0.03);
}

TEST(ClosedLoop, EmergencyStopMidRiseHoldsHimAndARestartSitsHimDown) {
  // E-stop 1.2 s into the rise (buttocks just off the seat), held 3 s, then a restart; the
  // hold variant (stop_lowers_rise off; the default lowers him: the test above)
  Params p = AnalyticPlantParams();
  p.stop_lowers_rise = false;
  const RunResult r = RunCycle(p, 2.0, false, 1.2, 3.0);
  EXPECT_EQ(r.faults, 0U) << "no fault besides the E-stop";
  // held: he did not sink back onto the seat while stopped
  EXPECT_GT(r.min_hip_z_in_hold, Plant{}.seat_z + 0.03);
  // the restart continues as a descent: 1 -> 3 -> 4 -> 0
  EXPECT_LT(r.t_phase2, 0.0) << "no standing after a stop mid-rise";
  EXPECT_GT(r.t_phase3, 0.0);
  EXPECT_GT(r.t_seated, 0.0);
  EXPECT_NEAR(r.final_hip_z, Plant{}.seat_z, 0.03);
}

TEST(ClosedLoop, WithSeatEvidenceChairTakenAwayNoDecayBeginsAndBit20Latches) {
  // W5 chair missing: the chair is taken away while he stands; the descent reaches the
  // seat's height with no seat under him. The torques must not decay (phase 4 never shown:
  // before the fix (6') declared the seat from the posture alone and phase 4 began) and
  // bit 20 latches (no seat where it should be). What this plant cannot show is a hold:
  // its unbraced wearer's CoM is behind his heels over the last 10 cm above the seat
  // (kSeatApproachM: the seat is behind the feet), where no ankle torque can keep him and
  // he tips back whatever the suit does; the braced trial patient of the emulator is held
  // (docs/faults.md, W5). So only the decision is asserted here.
  Params p = AnalyticPlantParams();
  p.seat_evidence_required = true;
  // (the posture alone, the default: phase 4 begins with no chair under him)
  const RunResult before = RunCycle(AnalyticPlantParams(), 2.0, false, -1.0, 3.0, true);
  EXPECT_TRUE(before.seating_shown);
  const RunResult r = RunCycle(p, 2.0, false, -1.0, 3.0, true);
  ASSERT_GT(r.t_phase3, 0.0) << "the descent began";
  EXPECT_FALSE(r.seating_shown) << "the torques decayed with no chair under him";
  EXPECT_NE(r.faults & kFaultDescentOverrun, 0U);
  // and with the chair the same descent seats him (the evidence is the seat, not a posture)
  const RunResult seated = RunCycle(p, 2.0);
  EXPECT_TRUE(seated.seating_shown);
  EXPECT_EQ(seated.transitions, 5) << "0-1-2-3-4-0";
  EXPECT_NEAR(seated.final_hip_z, Plant{}.seat_z, 0.03) << "seated again";
  EXPECT_EQ(seated.faults & kFaultDescentOverrun, 0U);
}

TEST(ClosedLoop, SensorNoiseCausesNoFalseStopAndTheCycleCompletes) {
  // S4 "no false stop in nominal runs": the same cycle with seeded sensor noise
  const RunResult r = RunCycle(AnalyticPlantParams(), 2.0, true);
  EXPECT_EQ(r.faults, 0U);
  EXPECT_EQ(r.transitions, 5);
  EXPECT_GT(r.cop_min, -0.05);
  EXPECT_LT(r.cop_max, 0.18);
  EXPECT_NEAR(r.final_hip_z, Plant{}.seat_z, 0.03);
  EXPECT_LT(r.max_sink_mps, 0.5) << "no drop onto the seat";
}

// A unit delivering half its command, in the rise (0.8 s after its start: off the seat),
// standing and in the descent (1 s in each). Bit 25 from the current's channel (50 ms once
// the command is at least 5 N m) when the current follows the torque; from the motion's
// (partial_torque_motion_*: 150 ms once the filtered shortfall is past the margin) when it
// reads the command, where the model judges (hips and ankles on his feet). The nominal
// cycles above (with and without noise) are the runs it must not trigger in.
struct PhaseCase {
  Phase phase;
  double after_s;
};
constexpr PhaseCase kPhases[] = {
    {Phase::kSitToStand, 0.4}, {Phase::kStanding, 1.0}, {Phase::kStandToSit, 1.0}};

double DetectionS(int joint, bool current_follows, const PhaseCase& c, double fraction = 0.5,
                  bool motion = true) {
  UnitFault f;
  f.joint = joint;
  f.fraction = fraction;
  f.current_follows = current_follows;
  f.phase = c.phase;
  f.after_s = c.after_s;
  Params p = AnalyticPlantParams();
  p.partial_torque_motion = motion;
  const RunResult r = RunCycle(p, 2.0, false, -1.0, 3.0, false, &f);
  if (r.t_unit_fault < 0.0) return -1.0;
  if (r.t_partial_torque < 0.0) return 1e9;
  return r.t_partial_torque - r.t_unit_fault;
}

TEST(ClosedLoop, TheMotionsChannelIsNotTriggeredByTheNominalCycles) {
  Params p = AnalyticPlantParams();
  p.partial_torque_motion = true;
  EXPECT_EQ(RunCycle(p, 2.0).faults, 0U);
  EXPECT_EQ(RunCycle(p, 2.0, true).faults, 0U) << "with sensor noise";
}

TEST(ClosedLoop, AKneeAtHalfTorqueIsSeenInItsCurrentInEachPhaseWithinTheStatedTime) {
  const Params p = DefaultParams();
  const double stated_s = p.partial_torque_debounce_us * 1e-6 + 2e-3;  // + the loop's periods
  for (const PhaseCase& c : kPhases) {
    const double s = DetectionS(JointIndex(kRight, kKnee), true, c);
    ASSERT_GE(s, 0.0) << "phase " << static_cast<int>(c.phase) << " never reached";
    EXPECT_LE(s, stated_s) << "phase " << static_cast<int>(c.phase);
  }
}

TEST(ClosedLoop, AHipGivingNothingWhileItsCurrentReadsTheCommandIsSeenOnlyInTheMotion) {
  // standing, the left hip's torque lost past its current sensor (a slipping transmission):
  // the current's channel cannot see it; the motion's does (partial_torque_motion). In this
  // plant the bars carry 150 N of his trunk, so the model's hip torque is more than his hip
  // needs and hides a partial loss: half a hip is not seen in any phase, nor a dead hip
  // rising or sitting down (docs/safety.md, "Partial torque loss in the motion")
  const PhaseCase standing{Phase::kStanding, 1.0};
  const int hip = JointIndex(kLeft, kHip);
  const double seen_s = DetectionS(hip, false, standing, 0.0, true);
  ASSERT_GE(seen_s, 0.0) << "never stood up";
  const Params p = DefaultParams();
  EXPECT_GE(seen_s, p.partial_torque_motion_debounce_us * 1e-6);
  EXPECT_LT(seen_s, 2.0) << "stated: 1.5 s in this plant";
  EXPECT_GT(DetectionS(hip, false, standing, 0.0, false), 3.0)
      << "without the motion's channel nothing sees it";
}

}  // namespace
}  // namespace halemu::fw
