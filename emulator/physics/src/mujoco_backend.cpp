// SPDX-License-Identifier: MIT
// MuJoCo 2.2.2 backend. Built from the same BodyModel and Environment as the Bullet and ODE
// backends through MJCF text (mujoco_mjcf.cpp) compiled from a virtual file; the choices it
// makes are listed in docs/engines.md ("MuJoCo backend"): the shared contact law as per-pair
// solref/solimp (the exact map below), per-step torques, contact forces from
// mj_contactForce per pad geom, the step split into mj_step2 + mj_step1 so every query after
// Step() sees the new state, determinism (warmstart cleared on SetState).
#include "mujoco_backend.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mujoco_mjcf.hpp"
#include "backend_common.hpp"
#include "halemu/emu/body3d.hpp"

namespace halemu::emu {
namespace {

// What a MuJoCo geom is.
struct GeomRef {
  int link = -1;
  int collider = -1;
  EnvKind env = EnvKind::kNone;
};

/// The contact law of the other engines, f = K p_{n+1} - D v_{n+1} on the penetration p at
/// the end of the step (ODE's ERP/CFM, Bullet's contact stiffness and damping: an implicit
/// Euler spring-damper), as MuJoCo's soft constraint. MuJoCo's normal force solves
/// (A + R) f = a_ref - a0 with a_ref = -b v - k d r (r = signed distance, d = the impedance
/// from solimp, R = (1 - d)/d * A0, A0 = efc_diagApprox = the bodies' invweight0). The
/// implicit spring gives, with v_{n+1} = v_n + h (a0 + A f):
///   J v_{n+1} = -(ERP/h) r_n - CFM f,  ERP = h K/(h K + D),  CFM = 1/(h K + D),
/// i.e. MuJoCo's equation with R = CFM/h, b = 1/h, k d = ERP/h^2. So: a constant impedance
/// d = A0/(A0 + CFM/h) (solimp = d, d, width, midpoint, power: dmin = dmax gives a flat
/// impedance), and solref in MuJoCo's direct form (-stiffness, -damping) with
/// k = -solref[0]/dmax^2, b = -solref[1]/dmax: solref = (-d ERP/h^2, -d/h). Exact, not an
/// approximation, as long as d stays inside MuJoCo's [mjMINIMP, mjMAXIMP].
struct MujocoContactLaw {
  std::array<double, mjNREF> solref{};
  std::array<double, mjNIMP> solimp{};
};

MujocoContactLaw MapContactLaw(const ContactParams& law, double h_s, double a0_inv_kg,
                               const std::string& what) {
  const double denom = h_s * law.stiffness_N_per_m + law.damping_Ns_per_m;
  const double erp = h_s * law.stiffness_N_per_m / denom;
  const double cfm = 1.0 / denom;
  const double r_target = cfm / h_s;
  const double d = a0_inv_kg / (a0_inv_kg + r_target);
  if (!(d >= mjMINIMP && d <= mjMAXIMP)) {
    throw std::runtime_error("mujoco backend: the contact law of " + what + " (stiffness " +
                             std::to_string(law.stiffness_N_per_m) + " N/m, damping " +
                             std::to_string(law.damping_Ns_per_m) +
                             " N s/m) needs an impedance " + std::to_string(d) +
                             " outside MuJoCo's [0.0001, 0.9999]");
  }
  MujocoContactLaw out;
  out.solref = {-d * erp / (h_s * h_s), -d / h_s};
  out.solimp = {d, d, 0.001, 0.5, 2.0};
  return out;
}

// The compiled model and its data, released by MuJoCo's own functions.
struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// Compiles MJCF text through a one-file virtual file system (mjVFS is ~2 MB: on the heap).
mjModel* CompileMjcf(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kFile = "halemu-body.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kFile, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("mujoco backend: cannot create the virtual MJCF file");
  }
  const int index = mj_findFileVFS(vfs.get(), kFile);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(kFile, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (m == nullptr) {
    throw std::runtime_error(std::string("mujoco backend: MuJoCo refused the body model: ") +
                             error);
  }
  return m;
}

class MujocoBackend final : public PhysicsBackend {
 public:
  MujocoBackend(const BodyModel& body, const Environment& env, const BackendOptions& opt)
      : model_(body), env_(env), opt_(opt) {
    Validate();
    ext_force_.assign(model_.links.size(), Eigen::Vector3d::Zero());
    ext_torque_.assign(model_.links.size(), Eigen::Vector3d::Zero());
    m_.reset(CompileMjcf(mjcf::BuildMjcf(model_, env_, opt_)));
    d_.reset(mj_makeData(m_.get()));
    if (!d_) throw std::runtime_error("mujoco backend: mj_makeData failed");
    MapIds();
    SetContactLaws();
    SetState(BodyState{});
  }

  std::string_view Name() const override { return "mujoco"; }
  double TimeStep() const override { return opt_.h_s; }

  void SetState(const BodyState& s) override {
    mjData* d = d_.get();
    const mjModel* m = m_.get();
    // a fresh start: no warmstart from the last solve (the same inputs give the same bits
    // after a teleport as in a new backend), time and contacts forgotten
    mj_resetData(m, d);
    if (opt_.fixed_root) {
      fixed_root_state_ = s;
      fixed_root_state_.root_vx_mps = fixed_root_state_.root_vz_mps = 0.0;
      fixed_root_state_.root_pitch_rate_radps = 0.0;
      const int mocap = m->body_mocapid[body_id_[0]];
      d->mocap_pos[3 * mocap + 0] = s.root_x_m;
      d->mocap_pos[3 * mocap + 1] = 0.0;
      d->mocap_pos[3 * mocap + 2] = s.root_z_m;
      // a pure pitch about +y: q = (cos p/2, 0, sin p/2, 0)
      d->mocap_quat[4 * mocap + 0] = std::cos(0.5 * s.root_pitch_rad);
      d->mocap_quat[4 * mocap + 1] = 0.0;
      d->mocap_quat[4 * mocap + 2] = std::sin(0.5 * s.root_pitch_rad);
      d->mocap_quat[4 * mocap + 3] = 0.0;
    } else if (Floating()) {
      // the sagittal state as a 3-D one: a pure pitch, no y motion
      WriteFloatingRoot(Eigen::Vector3d(s.root_x_m, 0.0, s.root_z_m),
                        Eigen::Quaterniond(Eigen::AngleAxisd(s.root_pitch_rad, Eigen::Vector3d::UnitY())),
                        Eigen::Vector3d(s.root_vx_mps, 0.0, s.root_vz_mps),
                        Eigen::Vector3d(0.0, s.root_pitch_rate_radps, 0.0));
    } else {
      d->qpos[root_qpos_ + 0] = s.root_x_m;
      d->qpos[root_qpos_ + 1] = s.root_z_m;
      d->qpos[root_qpos_ + 2] = s.root_pitch_rad;
      d->qvel[root_dof_ + 0] = s.root_vx_mps;
      d->qvel[root_dof_ + 1] = s.root_vz_mps;
      d->qvel[root_dof_ + 2] = s.root_pitch_rate_radps;
    }
    WriteJoints(s.q_rad, s.qd_radps);
    // positions and velocities of the new state: kinematics, contacts for the next step
    mj_step1(m, d);
    ClearReport();
  }

  void SetFloatingState(const FloatingState& s) override {
    if (opt_.root != RootJoint::kFloating) PhysicsBackend::SetFloatingState(s);  // throws
    mj_resetData(m_.get(), d_.get());
    if (opt_.fixed_root) {
      // a pinned root: its mocap pose (w x y z), at rest
      const int mocap = m_->body_mocapid[body_id_[0]];
      const Eigen::Quaterniond q = s.root_orientation.normalized();
      for (int a = 0; a < 3; ++a) d_->mocap_pos[3 * mocap + a] = s.root_position_m[a];
      d_->mocap_quat[4 * mocap + 0] = q.w();
      d_->mocap_quat[4 * mocap + 1] = q.x();
      d_->mocap_quat[4 * mocap + 2] = q.y();
      d_->mocap_quat[4 * mocap + 3] = q.z();
    } else {
      WriteFloatingRoot(s.root_position_m, s.root_orientation, s.root_velocity_mps,
                        s.root_angular_velocity_radps);
    }
    WriteJoints(s.q_rad, s.qd_radps);
    WritePassive(s.passive_q_rad, s.passive_qd_radps);
    mj_step1(m_.get(), d_.get());
    ClearReport();
  }

  FloatingState GetFloatingState() const override {
    if (opt_.root != RootJoint::kFloating) return PhysicsBackend::GetFloatingState();  // throws
    FloatingState s;
    if (opt_.fixed_root) {
      const Eigen::Isometry3d pose = LinkPose(0);
      s.root_position_m = pose.translation();
      s.root_orientation = Eigen::Quaterniond(pose.linear()).normalized();
    } else {
      const mjtNum* q = d_->qpos + root_qpos_;
      const mjtNum* v = d_->qvel + root_dof_;
      s.root_position_m = Eigen::Vector3d(q[0], q[1], q[2]);
      s.root_orientation = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
      s.root_velocity_mps = Eigen::Vector3d(v[0], v[1], v[2]);
      // MuJoCo's free joint keeps the angular velocity in the body frame
      s.root_angular_velocity_radps = s.root_orientation * Eigen::Vector3d(v[3], v[4], v[5]);
    }
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const int j = model_.links[i].joint_index;
      if (j < 0) {
        s.passive_q_rad.push_back(d_->qpos[qpos_[i]]);
        s.passive_qd_radps.push_back(d_->qvel[dof_[i]]);
        continue;
      }
      s.q_rad[j] = d_->qpos[qpos_[i]];
      s.qd_radps[j] = d_->qvel[dof_[i]];
    }
    return s;
  }

  BodyState GetState() const override {
    const mjData* d = d_.get();
    BodyState s;
    if (opt_.fixed_root) {
      s = fixed_root_state_;
    } else if (Floating()) {
      ProjectRootOntoSagittalPlane(GetFloatingState(), &s);
    } else {
      s.root_x_m = d->qpos[root_qpos_ + 0];
      s.root_z_m = d->qpos[root_qpos_ + 1];
      s.root_pitch_rad = d->qpos[root_qpos_ + 2];
      s.root_vx_mps = d->qvel[root_dof_ + 0];
      s.root_vz_mps = d->qvel[root_dof_ + 1];
      s.root_pitch_rate_radps = d->qvel[root_dof_ + 2];
    }
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const int j = model_.links[i].joint_index;
      if (j < 0) continue;  // a passive joint: not in the sagittal state
      s.q_rad[j] = d->qpos[qpos_[i]];
      s.qd_radps[j] = d->qvel[dof_[i]];
    }
    return s;
  }

  void SetJointTorques(const std::array<double, kNumJoints>& tau_Nm) override { tau_ = tau_Nm; }

  void AddExternalForce(int link, const Eigen::Vector3d& point_W,
                        const Eigen::Vector3d& force_W) override {
    if (link < 0 || link >= static_cast<int>(model_.links.size())) return;  // never throws
    if (opt_.fixed_root && link == 0) return;  // the pinned root ignores forces
    // MuJoCo's xfrc_applied acts at the body's CoM: move the force there
    const mjtNum* com = d_->xipos + 3 * body_id_[link];
    ext_force_[link] += force_W;
    ext_torque_[link] += (point_W - Eigen::Vector3d(com[0], com[1], com[2])).cross(force_W);
  }

  void Step() override {
    const mjModel* m = m_.get();
    mjData* d = d_.get();
    // this step's joint torques and external wrenches, then cleared (per-step inputs)
    mju_zero(d->qfrc_applied, m->nv);
    mju_zero(d->xfrc_applied, 6 * m->nbody);
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const Link& l = model_.links[i];
      // a passive joint's own law on this step's angle and rate (explicit, as every engine)
      d->qfrc_applied[dof_[i]] = l.joint_index >= 0 ? tau_[l.joint_index]
                                                    : PassiveJointMoment(l, d->qpos[qpos_[i]],
                                                                         d->qvel[dof_[i]]);
    }
    for (size_t i = 0; i < model_.links.size(); ++i) {
      mjtNum* x = d->xfrc_applied + 6 * body_id_[i];
      for (int a = 0; a < 3; ++a) {
        x[a] = ext_force_[i][a];
        x[3 + a] = ext_torque_[i][a];
      }
      ext_force_[i].setZero();
      ext_torque_[i].setZero();
    }
    tau_.fill(0.0);
    // the constraint solve and the integration of the state mj_step1 prepared; the forces of
    // this step are read before mj_step1 prepares the new state (and its contacts)
    mj_step2(m, d);
    CollectContacts();
    mj_step1(m, d);
  }

  ContactReport Contacts() const override { return report_; }

  Eigen::Isometry3d LinkPose(int link) const override {
    if (link < 0 || link >= static_cast<int>(model_.links.size())) {
      return Eigen::Isometry3d::Identity();
    }
    const int b = body_id_[link];
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) pose.linear()(r, c) = d_->xmat[9 * b + 3 * r + c];
      pose.translation()[r] = d_->xpos[3 * b + r];
    }
    return pose;
  }

  Eigen::Vector3d LinkLinearVelocity(int link) const override {
    if (link < 0 || link >= static_cast<int>(model_.links.size())) return Eigen::Vector3d::Zero();
    mjtNum v[6];
    mj_objectVelocity(m_.get(), d_.get(), mjOBJ_XBODY, body_id_[link], v, 0);
    return Eigen::Vector3d(v[3], v[4], v[5]);
  }

  Eigen::Vector3d LinkAngularVelocity(int link) const override {
    if (link < 0 || link >= static_cast<int>(model_.links.size())) return Eigen::Vector3d::Zero();
    mjtNum v[6];
    mj_objectVelocity(m_.get(), d_.get(), mjOBJ_XBODY, body_id_[link], v, 0);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  }

  Eigen::Vector3d CenterOfMass() const override {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double mass = 0.0;
    for (size_t i = 0; i < model_.links.size(); ++i) {
      const mjtNum* c = d_->xipos + 3 * body_id_[i];
      sum += model_.links[i].mass_kg * Eigen::Vector3d(c[0], c[1], c[2]);
      mass += model_.links[i].mass_kg;
    }
    return sum / mass;
  }

 private:
  bool Floating() const { return opt_.root == RootJoint::kFloating && !opt_.fixed_root; }

  // The free joint: position, orientation (w x y z), the origin's velocity (world) and the
  // angular velocity (MuJoCo keeps it in the body frame).
  void WriteFloatingRoot(const Eigen::Vector3d& p, const Eigen::Quaterniond& orientation,
                         const Eigen::Vector3d& v, const Eigen::Vector3d& omega_W) {
    const Eigen::Quaterniond q = orientation.normalized();
    mjtNum* qpos = d_->qpos + root_qpos_;
    mjtNum* qvel = d_->qvel + root_dof_;
    const Eigen::Vector3d omega_B = q.conjugate() * omega_W;
    for (int a = 0; a < 3; ++a) {
      qpos[a] = p[a];
      qvel[a] = v[a];
      qvel[3 + a] = omega_B[a];
    }
    qpos[3] = q.w();
    qpos[4] = q.x();
    qpos[5] = q.y();
    qpos[6] = q.z();
  }

  void WriteJoints(const std::array<double, kNumJoints>& q, const std::array<double, kNumJoints>& qd) {
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const int j = model_.links[i].joint_index;
      if (j < 0) continue;  // passive: WritePassive
      d_->qpos[qpos_[i]] = q[j];
      d_->qvel[dof_[i]] = qd[j];
    }
  }

  // The passive joints' angles and rates (BodyModel::PassiveLinks() order; missing: 0).
  void WritePassive(const std::vector<double>& q, const std::vector<double>& qd) {
    size_t k = 0;
    for (size_t i = 1; i < model_.links.size(); ++i) {
      if (model_.links[i].joint_index >= 0) continue;
      d_->qpos[qpos_[i]] = k < q.size() ? q[k] : 0.0;
      d_->qvel[dof_[i]] = k < qd.size() ? qd[k] : 0.0;
      ++k;
    }
  }

  void Validate() const {
    ValidateBackendInput("mujoco", model_, env_, opt_);
  }

  void MapIds() {
    const mjModel* m = m_.get();
    const size_t n = model_.links.size();
    body_id_.assign(n, -1);
    qpos_.assign(n, -1);
    dof_.assign(n, -1);
    for (size_t i = 0; i < n; ++i) {
      body_id_[i] = mj_name2id(m, mjOBJ_BODY, mjcf::BodyName(static_cast<int>(i)).c_str());
      if (body_id_[i] < 0) throw std::runtime_error("mujoco backend: body of a link is missing");
      const int jnt = m->body_jntadr[body_id_[i]];
      if (i == 0) {
        if (!opt_.fixed_root) {
          root_qpos_ = m->jnt_qposadr[jnt];
          root_dof_ = m->jnt_dofadr[jnt];
        }
        continue;
      }
      qpos_[i] = m->jnt_qposadr[jnt];
      dof_[i] = m->jnt_dofadr[jnt];
    }
    geom_refs_.assign(m->ngeom, GeomRef{});
    for (size_t i = 0; i < n; ++i) {
      for (size_t c = 0; c < model_.links[i].colliders.size(); ++c) {
        const int g = mj_name2id(
            m, mjOBJ_GEOM, mjcf::GeomName(static_cast<int>(i), static_cast<int>(c)).c_str());
        if (g >= 0) geom_refs_[g] = {static_cast<int>(i), static_cast<int>(c), EnvKind::kNone};
      }
    }
    const int floor = mj_name2id(m, mjOBJ_GEOM, mjcf::kFloorGeom);
    const int chair = mj_name2id(m, mjOBJ_GEOM, mjcf::kChairGeom);
    if (floor >= 0) geom_refs_[floor].env = EnvKind::kFloor;
    if (chair >= 0) geom_refs_[chair].env = EnvKind::kChair;
  }

  // Every pair gets the exact MuJoCo form of its surface's contact law (MapContactLaw): the
  // impedance depends on the body's invweight0, known only after compilation.
  void SetContactLaws() {
    mjModel* m = m_.get();
    for (int p = 0; p < m->npair; ++p) {
      int body_geom = m->pair_geom1[p];
      int env_geom = m->pair_geom2[p];
      if (geom_refs_[body_geom].link < 0) std::swap(body_geom, env_geom);
      const bool floor = geom_refs_[env_geom].env == EnvKind::kFloor;
      const int weld = m->body_weldid[m->geom_bodyid[body_geom]];
      const double a0 = m->body_invweight0[2 * weld];  // the environment's is 0 (world)
      const MujocoContactLaw law =
          MapContactLaw(floor ? env_.foot_floor : env_.body_chair, opt_.h_s, a0,
                        std::string(floor ? "the floor" : "the chair") + " with link '" +
                            model_.links[geom_refs_[body_geom].link].name + "'");
      std::copy(law.solref.begin(), law.solref.end(), m->pair_solref + mjNREF * p);
      std::copy(law.solimp.begin(), law.solimp.end(), m->pair_solimp + mjNIMP * p);
    }
  }

  void ClearReport() {
    report_.pad_force_N.fill(Eigen::Vector3d::Zero());  // Eigen's {} leaves them undefined
    report_.seat_force_N.setZero();
    report_.other_contacts.clear();
  }

  void CollectContacts() {
    // per pad / seat: each contact's force in its frame (normal, tangent 1, tangent 2) turned
    // into the world; MuJoCo's force acts on geom2 along the normal (geom1 -> geom2)
    ClearReport();
    const mjModel* m = m_.get();
    const mjData* d = d_.get();
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      if (c.efc_address < 0) continue;  // not in the solver: no force
      const bool body_is_2 = geom_refs_[c.geom2].link >= 0;
      const GeomRef& body = geom_refs_[body_is_2 ? c.geom2 : c.geom1];
      const GeomRef& env = geom_refs_[body_is_2 ? c.geom1 : c.geom2];
      if (body.link < 0 || env.env == EnvKind::kNone) continue;
      mjtNum f[6];
      mj_contactForce(m, d, i, f);
      Eigen::Vector3d force = Eigen::Vector3d::Zero();
      for (int a = 0; a < 3; ++a) {
        force += f[a] * Eigen::Vector3d(c.frame[3 * a], c.frame[3 * a + 1], c.frame[3 * a + 2]);
      }
      if (!body_is_2) force = -force;
      BookContact(model_.links[body.link].colliders[body.collider], env.env,
                  model_.links[body.link].name, force, &report_);
    }
  }

  BodyModel model_;
  Environment env_;
  BackendOptions opt_;
  std::unique_ptr<mjModel, ModelDeleter> m_;
  std::unique_ptr<mjData, DataDeleter> d_;
  std::vector<int> body_id_;  // per model link
  std::vector<int> qpos_;     // per model link (index 0: unused)
  std::vector<int> dof_;
  int root_qpos_ = 0;
  int root_dof_ = 0;
  std::vector<GeomRef> geom_refs_;  // per MuJoCo geom

  std::array<double, kNumJoints> tau_{};
  std::vector<Eigen::Vector3d> ext_force_;  // per model link
  std::vector<Eigen::Vector3d> ext_torque_;
  BodyState fixed_root_state_;
  ContactReport report_;
};

}  // namespace

std::unique_ptr<PhysicsBackend> MakeMujocoBackend(const BodyModel& body, const Environment& env,
                                                  const BackendOptions& opt) {
  return std::make_unique<MujocoBackend>(body, env, opt);
}

}  // namespace halemu::emu
