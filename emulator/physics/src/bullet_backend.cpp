// SPDX-License-Identifier: MIT
// Bullet 3.24 btMultiBody backend (double precision). The pitfalls it handles are listed in
// docs/model.md ("Bullet backend"): precision, per-step torques, fixed step, no joint
// damping, contact forces from applied impulses, self-collision, sleeping, default damping.
// The floating root's multibody (the 3-D body) is built in bullet_floating.cpp.
#include "bullet_backend.hpp"
#include "backend_common.hpp"
#include "bullet_frames.hpp"

#include <BulletCollision/CollisionDispatch/btSphereBoxCollisionAlgorithm.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace halemu::emu {
namespace {

using bullet::Bt;
using bullet::Eg;
using bullet::FromBulletWorld;
using bullet::ToBulletWorld;

// Collision groups: the body only collides with the environment (no self-collision).
constexpr int kBodyGroup = 1 << 6;
constexpr int kEnvGroup = 1 << 7;
// Sequential-impulse iterations (no warm start: Bullet leaves SOLVER_USE_ARTICULATED_WARMSTARTING
// off, and turning it on moves the answer itself, 1.3 N RMS / 34 N peak on the seat drop
// whatever the count). 15 since session 10 (30 since session 4, 50 before): against 200
// iterations, the seat drop's pad sum is within 0.10 N RMS (30: 0.08 N), its seat force
// 0.08 N (0.07), the root 2.6 um (1.6); the stand-up's pad sum 0.04 N RMS (0.01); every
// conformance check passes, the clinical trial runs the same phases as at 200 iterations
// within 20 ms (as 30 does) and passes every verdict; 10 is where the error grows (seat drop
// 0.25 N, worst pad 3.9 N, stand-up 0.43 N RMS / 14 N peak). A step costs 0.75x the
// instructions of 30 (docs/model.md, docs/performance.md, session 10). The residual never
// falls below a useful early-exit threshold (1e-9: no gain; 1e-7: 18 % seated), so the count
// is fixed and every iteration runs.
constexpr int kSolverIterations = 15;
// The 3-D body's iterations (two friction rows per contact, clamped to the cone). The 3-D
// physics checks give the same figures at 15, 30 and 100; the 3-D clinical trial asks to sit
// at 18.002 s at 15, 17.902 s at 30 and 17.922 s at 60 (ODE 17.882 s), every verdict passing
// at each: 30 is where the closed loop stops moving (docs/engines.md, "Floating root on
// Bullet").
constexpr int kFloatingSolverIterations = 30;
// Collision margin of boxes (Bullet rounds box edges by the margin; keep it small).
constexpr double kBoxMargin_m = 0.001;
// The root's prismatic x and z helper links carry no mass (the articulated inertia of the
// whole body behind them keeps the recursion regular); a tiny rotational inertia is a floor
// for degenerate principal moments.
constexpr double kHelperInertia = 1e-6;
constexpr double kHelperMass_kg = 0.0;

// Bullet's world is the model's turned (up +y): bullet_frames.hpp, ModelToBullet().

btVector3 Diagonal(const Eigen::Matrix3d& inertia) {
  // Bullet takes principal inertia in the link axes. All joint axes are parallel to y and
  // the root is planar, so only I_yy enters the motion; Ixz (suit parts off-axis) is dropped
  // without changing the dynamics. Ixy and Iyz are zero in a y-symmetric link.
  return btVector3(std::max(inertia(0, 0), kHelperInertia), std::max(inertia(1, 1), kHelperInertia),
                   std::max(inertia(2, 2), kHelperInertia));
}

// Which environment object a collision object is.

class BulletBackend final : public PhysicsBackend {
 public:
  BulletBackend(const BodyModel& body, const Environment& env, const BackendOptions& opt)
      : model_(body), env_(env), opt_(opt) {
    Validate();
    // Eigen vectors are not zero-initialised by {}: clear the accumulators explicitly
    ext_force_.assign(model_.links.size(), Eigen::Vector3d::Zero());
    ext_torque_.assign(model_.links.size(), Eigen::Vector3d::Zero());
    // world: the multibody solver, double precision, fixed step
    config_ = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
    // sphere against box (every pad and seat sphere against the floor and the seat) by the
    // closed form (closest point on the box, both rounded by their margins) rather than the
    // default GJK between two convex shapes: the same distance, normal and point, ~0.1x the
    // instructions (docs/performance.md, "What a Bullet step costs")
    sphere_box_ = std::make_unique<btSphereBoxCollisionAlgorithm::CreateFunc>();
    box_sphere_ = std::make_unique<btSphereBoxCollisionAlgorithm::CreateFunc>();
    box_sphere_->m_swapped = true;
    dispatcher_->registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE,
                                             sphere_box_.get());
    dispatcher_->registerCollisionCreateFunc(BOX_SHAPE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE,
                                             box_sphere_.get());
    broadphase_ = std::make_unique<btDbvtBroadphase>();
    solver_ = std::make_unique<btMultiBodyConstraintSolver>();
    world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                        solver_.get(), config_.get());
    world_->setGravity(ToBulletWorld(Eigen::Vector3d(0.0, 0.0, -env_.gravity_mps2)));
    btContactSolverInfo& info = world_->getSolverInfo();
    info.m_numIterations = kSolverIterations;
    info.m_splitImpulse = 0;  // the penetration term must be a real force (spring law)
    // one friction direction, x (the turned world above): the planar friction law; in 3-D
    // both, clamped together to the cone |f_t| <= mu N (Bullet's implicit cone friction)
    if (Floating3d()) {
      info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
      info.m_numIterations = kFloatingSolverIterations;
    } else {
      info.m_solverMode &= ~SOLVER_USE_2_FRICTION_DIRECTIONS;
    }
    info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;            // determinism
    info.m_globalCfm = 0;
    info.m_linearSlop = 0;
    info.m_restitution = 0;
    info.m_leastSquaresResidualThreshold = 0;  // always run every iteration

    BuildMultiBody();
    if (opt_.contacts) BuildEnvironment();
    // start at the model's zero posture, root at the origin
    SetState(BodyState{});
  }

  ~BulletBackend() override {
    // remove in the reverse order of creation, before the world goes
    for (auto& col : colliders_) world_->removeCollisionObject(col.get());
    for (auto& obj : env_objects_) world_->removeCollisionObject(obj.get());
    world_->removeMultiBody(mb_.get());
  }

  std::string_view Name() const override { return "bullet"; }
  double TimeStep() const override { return opt_.h_s; }

  void SetState(const BodyState& s) override {
    if (Floating3d()) {
      SetFloatingState(SagittalAsFloating(s));
      return;
    }
    // root: planar joint coordinates, or the fixed base pose
    if (opt_.fixed_root) {
      fixed_root_state_ = s;
      fixed_root_state_.root_vx_mps = fixed_root_state_.root_vz_mps = 0.0;
      fixed_root_state_.root_pitch_rate_radps = 0.0;
      const Eigen::Isometry3d t_root =
          Eigen::Translation3d(s.root_x_m, 0.0, s.root_z_m) *
          Eigen::AngleAxisd(s.root_pitch_rad, Eigen::Vector3d::UnitY());
      btTransform tr;
      tr.setIdentity();
      const Eigen::Quaterniond q(t_root.linear());
      tr.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
      tr.setOrigin(Bt(t_root * model_.links[0].com_m));
      mb_->setBaseWorldTransform(ToBulletWorld(tr));
      mb_->setBaseVel(btVector3(0, 0, 0));
      mb_->setBaseOmega(btVector3(0, 0, 0));
    } else {
      mb_->setJointPos(0, s.root_x_m);
      mb_->setJointPos(1, s.root_z_m);
      mb_->setJointPos(2, s.root_pitch_rad);
      mb_->setJointVel(0, s.root_vx_mps);
      mb_->setJointVel(1, s.root_vz_mps);
      mb_->setJointVel(2, s.root_pitch_rate_radps);
    }
    // joints
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const int j = model_.links[i].joint_index;
      mb_->setJointPos(BtLink(static_cast<int>(i)), s.q_rad[j]);
      mb_->setJointVel(BtLink(static_cast<int>(i)), s.qd_radps[j]);
    }
    AfterTeleport();
  }

  void SetFloatingState(const FloatingState& s) override {
    if (!Floating3d()) PhysicsBackend::SetFloatingState(s);  // throws
    bullet::WriteFloatingState(model_, principal_, s, opt_.fixed_root, mb_.get());
    AfterTeleport();
  }

  FloatingState GetFloatingState() const override {
    if (!Floating3d()) return PhysicsBackend::GetFloatingState();  // throws
    FloatingState s;
    const Eigen::Isometry3d pose = LinkPose(0);
    s.root_position_m = pose.translation();
    s.root_orientation = Eigen::Quaterniond(pose.linear()).normalized();
    s.root_velocity_mps = LinkLinearVelocity(0);
    s.root_angular_velocity_radps = LinkAngularVelocity(0);
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const int j = model_.links[i].joint_index;
      const int bt = BtLink(static_cast<int>(i));
      if (j < 0) {
        s.passive_q_rad.push_back(mb_->getJointPos(bt));
        s.passive_qd_radps.push_back(mb_->getJointVel(bt));
        continue;
      }
      s.q_rad[j] = mb_->getJointPos(bt);
      s.qd_radps[j] = mb_->getJointVel(bt);
    }
    return s;
  }

  BodyState GetState() const override {
    BodyState s;
    if (Floating3d()) {
      const FloatingState f = GetFloatingState();
      ProjectRootOntoSagittalPlane(f, &s);
      s.q_rad = f.q_rad;
      s.qd_radps = f.qd_radps;
      if (opt_.fixed_root) s.root_vx_mps = s.root_vz_mps = s.root_pitch_rate_radps = 0.0;
      return s;
    }
    if (opt_.fixed_root) {
      s = fixed_root_state_;
    } else {
      s.root_x_m = mb_->getJointPos(0);
      s.root_z_m = mb_->getJointPos(1);
      s.root_pitch_rad = mb_->getJointPos(2);
      s.root_vx_mps = mb_->getJointVel(0);
      s.root_vz_mps = mb_->getJointVel(1);
      s.root_pitch_rate_radps = mb_->getJointVel(2);
    }
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const int j = model_.links[i].joint_index;
      s.q_rad[j] = mb_->getJointPos(BtLink(static_cast<int>(i)));
      s.qd_radps[j] = mb_->getJointVel(BtLink(static_cast<int>(i)));
    }
    return s;
  }

  void SetJointTorques(const std::array<double, kNumJoints>& tau_Nm) override { tau_ = tau_Nm; }

  void AddExternalForce(int link, const Eigen::Vector3d& point_W,
                        const Eigen::Vector3d& force_W) override {
    if (link < 0 || link >= static_cast<int>(model_.links.size())) return;  // never throws
    const Eigen::Vector3d com_W = link_poses_[link] * model_.links[link].com_m;
    ext_force_[link] += force_W;
    ext_torque_[link] += (point_W - com_W).cross(force_W);
  }

  void Step() override {
    // torques and external wrenches are cleared by Bullet after every step: apply them now
    if (Floating3d()) {
      bullet::AddFloatingJointTorques(model_, mb_.get(), tau_);
    } else {
      for (size_t i = 1; i < model_.links.size(); ++i) {
        mb_->addJointTorque(BtLink(static_cast<int>(i)), tau_[model_.links[i].joint_index]);
      }
    }
    for (size_t i = 0; i < model_.links.size(); ++i) {
      const int bt = BtLink(static_cast<int>(i));
      if (bt < 0 && Floating3d() && !opt_.fixed_root) {
        mb_->addBaseForce(ToBulletWorld(ext_force_[i]));  // the floating base
        mb_->addBaseTorque(ToBulletWorld(ext_torque_[i]));
        ext_force_[i].setZero();
        ext_torque_[i].setZero();
      }
      if (bt < 0) continue;  // fixed base: nothing moves it
      mb_->addLinkForce(bt, ToBulletWorld(ext_force_[i]));
      mb_->addLinkTorque(bt, ToBulletWorld(ext_torque_[i]));
      ext_force_[i].setZero();
      ext_torque_[i].setZero();
    }
    if (opt_.fixed_root) {
      ext_force_[0].setZero();
      ext_torque_[0].setZero();
    }
    tau_.fill(0.0);
    // exactly one internal step of h: maxSubSteps = 0 means "step by timeStep, no
    // interpolation"
    world_->stepSimulation(opt_.h_s, 0, opt_.h_s);
    UpdateKinematics();
    CollectContacts();
  }

  ContactReport Contacts() const override { return report_; }

  Eigen::Isometry3d LinkPose(int link) const override {
    if (link < 0 || link >= static_cast<int>(link_poses_.size())) {
      return Eigen::Isometry3d::Identity();
    }
    return link_poses_[link];
  }

  Eigen::Vector3d LinkLinearVelocity(int link) const override {
    if (link < 0 || link >= static_cast<int>(model_.links.size())) return Eigen::Vector3d::Zero();
    const int k = BtLink(link) + 1;  // compTreeLinkVelocities index (0 = base)
    const Eigen::Matrix3d& r_bt = bt_rotation_[link];  // Bullet's link frame in the world
    const Eigen::Vector3d omega_W = r_bt * Eg(omega_[k]);
    const Eigen::Vector3d v_com_W = r_bt * Eg(vel_[k]);
    // the link frame origin sits at -com from the CoM
    return v_com_W + omega_W.cross(link_poses_[link].linear() * -model_.links[link].com_m);
  }

  Eigen::Vector3d LinkAngularVelocity(int link) const override {
    if (link < 0 || link >= static_cast<int>(model_.links.size())) return Eigen::Vector3d::Zero();
    return bt_rotation_[link] * Eg(omega_[BtLink(link) + 1]);
  }

  Eigen::Vector3d CenterOfMass() const override {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double m = 0.0;
    for (size_t i = 0; i < model_.links.size(); ++i) {
      sum += model_.links[i].mass_kg * (link_poses_[i] * model_.links[i].com_m);
      m += model_.links[i].mass_kg;
    }
    return sum / m;
  }

 private:
  // Where a Bullet collider child shape comes from.
  struct ChildRef {
    int link;      // model link
    int collider;  // index in model link colliders
  };

  void Validate() const { ValidateBackendInput("bullet", model_, env_, opt_); }

  // The body teleported: kinematics, collider poses, no cached contacts, an empty report.
  void AfterTeleport() {
    UpdateKinematics();
    mb_->updateCollisionObjectWorldTransforms(scratch_q_, scratch_v_);
    // forget cached contacts: the body teleported
    for (auto& col : colliders_) {
      if (col->getBroadphaseHandle()) {
        world_->getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(
            col->getBroadphaseHandle(), dispatcher_.get());
      }
    }
    report_ = ContactReport{};
    report_.pad_force_N.fill(Eigen::Vector3d::Zero());  // Eigen's {} leaves them undefined
    report_.seat_force_N.setZero();
  }

  // The 3-D body (a floating root, free or pinned): bullet_floating.cpp's multibody.
  bool Floating3d() const { return opt_.root == RootJoint::kFloating; }

  // The sagittal state as a 3-D one: a pure pitch, no y motion, passive joints at 0.
  FloatingState SagittalAsFloating(const BodyState& s) const {
    FloatingState f;
    f.root_position_m = Eigen::Vector3d(s.root_x_m, 0.0, s.root_z_m);
    f.root_orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(s.root_pitch_rad, Eigen::Vector3d::UnitY()));
    f.root_velocity_mps = Eigen::Vector3d(s.root_vx_mps, 0.0, s.root_vz_mps);
    f.root_angular_velocity_radps = Eigen::Vector3d(0.0, s.root_pitch_rate_radps, 0.0);
    f.q_rad = s.q_rad;
    f.qd_radps = s.qd_radps;
    return f;
  }

  // Bullet link index of a model link (-1 = the base).
  int BtLink(int model_link) const {
    if (opt_.fixed_root || Floating3d()) return model_link - 1;
    return model_link + 2;  // links 0, 1: prismatic x, z helpers; 2: the pelvis (pitch)
  }

  void BuildMultiBody() {
    if (Floating3d()) {
      bullet::FloatingTree tree = bullet::BuildFloatingTree(model_, opt_.fixed_root);
      mb_ = std::move(tree.multibody);
      principal_ = std::move(tree.principal);
    } else {
      BuildPlanarMultiBody();
    }
    // no default damping, no sleeping, no self-collision, generous velocity clamp
    mb_->setLinearDamping(0.0);
    mb_->setAngularDamping(0.0);
    mb_->setCanSleep(false);
    mb_->setHasSelfCollision(false);
    mb_->setUseGyroTerm(true);
    mb_->setMaxCoordinateVelocity(1e3);
    world_->addMultiBody(mb_.get(), kBodyGroup, kEnvGroup);
    BuildColliders();
  }

  void BuildPlanarMultiBody() {
    const int helpers = opt_.fixed_root ? 0 : 3;
    const int n_links = helpers + kNumJoints;
    const Link& root = model_.links[0];
    if (opt_.fixed_root) {
      // the pelvis is the fixed base
      mb_ = std::make_unique<btMultiBody>(n_links, root.mass_kg, Diagonal(root.inertia_kgm2), true,
                                          false);
    } else {
      // massless fixed base at the world origin; x slider, z slider, pitch hinge = pelvis
      mb_ = std::make_unique<btMultiBody>(n_links, 0.0, btVector3(0, 0, 0), true, false);
      const btVector3 tiny(kHelperInertia, kHelperInertia, kHelperInertia);
      const btQuaternion id = btQuaternion::getIdentity();
      mb_->setupPrismatic(0, kHelperMass_kg, tiny, -1, id, btVector3(1, 0, 0), btVector3(0, 0, 0),
                          btVector3(0, 0, 0), true);
      mb_->setupPrismatic(1, kHelperMass_kg, tiny, 0, id, btVector3(0, 0, 1), btVector3(0, 0, 0),
                          btVector3(0, 0, 0), true);
      mb_->setupRevolute(2, root.mass_kg, Diagonal(root.inertia_kgm2), 1, id, btVector3(0, 1, 0),
                         btVector3(0, 0, 0), Bt(root.com_m), true);
    }
    mb_->setBaseWorldTransform(ToBulletWorld(btTransform::getIdentity()));
    // the six joints: Bullet frames sit at each link's CoM with the link's axes
    for (size_t i = 1; i < model_.links.size(); ++i) {
      const Link& l = model_.links[i];
      const Link& parent = model_.links[l.parent];
      const Eigen::Quaterniond q_parent_link(l.joint_origin.linear());
      const Eigen::Quaterniond q_link_parent = q_parent_link.conjugate();
      mb_->setupRevolute(
          BtLink(static_cast<int>(i)), l.mass_kg, Diagonal(l.inertia_kgm2), BtLink(l.parent),
          btQuaternion(q_link_parent.x(), q_link_parent.y(), q_link_parent.z(), q_link_parent.w()),
          Bt(l.axis), Bt(l.joint_origin.translation() - parent.com_m), Bt(l.com_m), true);
    }
    mb_->finalizeMultiDof();
  }

  void BuildColliders() {
    // one compound collider per model link with colliders
    child_refs_.assign(model_.links.size(), {});
    for (size_t i = 0; i < model_.links.size(); ++i) {
      const Link& l = model_.links[i];
      if (l.colliders.empty() || !opt_.contacts) continue;
      auto compound = std::make_unique<btCompoundShape>(false);
      for (size_t c = 0; c < l.colliders.size(); ++c) {
        const Collider& col = l.colliders[c];
        std::unique_ptr<btCollisionShape> shape;
        if (col.shape == Collider::Shape::kSphere) {
          shape = std::make_unique<btSphereShape>(col.radius_m);
        } else {
          shape = std::make_unique<btBoxShape>(Bt(col.half_extents_m));
          shape->setMargin(kBoxMargin_m);
        }
        btTransform local;
        local.setIdentity();
        if (Floating3d()) {
          // Bullet's link frame: the principal axes at the CoM
          const Eigen::Matrix3d to_bt = principal_[i].transpose();
          local.setBasis(bullet::BtBasis(to_bt));
          local.setOrigin(Bt(to_bt * (col.position_m - l.com_m)));
        } else {
          local.setOrigin(Bt(col.position_m - l.com_m));  // Bullet link frame = CoM frame
        }
        compound->addChildShape(local, shape.get());
        child_refs_[i].push_back({static_cast<int>(i), static_cast<int>(c)});
        shapes_.push_back(std::move(shape));
      }
      const int bt = BtLink(static_cast<int>(i));
      auto collider = std::make_unique<btMultiBodyLinkCollider>(mb_.get(), bt);
      collider->setCollisionShape(compound.get());
      collider->setFriction(1.0);  // combined friction = product: the environment's value
      collider->setRestitution(0.0);
      collider->setRollingFriction(0.0);
      collider->setSpinningFriction(0.0);
      // combined stiffness = series (1/(1/k0 + 1/k1)), damping = sum: the env's law
      collider->setContactStiffnessAndDamping(BT_LARGE_FLOAT, 0.0);
      collider->setActivationState(DISABLE_DEACTIVATION);
      world_->addCollisionObject(collider.get(), kBodyGroup, kEnvGroup);
      if (bt < 0) {
        mb_->setBaseCollider(collider.get());
      } else {
        mb_->getLink(bt).m_collider = collider.get();
      }
      collider_link_.push_back(static_cast<int>(i));
      colliders_.push_back(std::move(collider));
      shapes_.push_back(std::move(compound));
    }
  }

  void AddEnvBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half,
                 const ContactParams& law, EnvKind kind) {
    auto shape = std::make_unique<btBoxShape>(Bt(half));
    shape->setMargin(kBoxMargin_m);
    auto obj = std::make_unique<btCollisionObject>();
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(Bt(center));
    obj->setWorldTransform(ToBulletWorld(tr));
    obj->setCollisionShape(shape.get());
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    obj->setFriction(law.friction);
    obj->setRestitution(0.0);
    obj->setContactStiffnessAndDamping(law.stiffness_N_per_m, law.damping_Ns_per_m);
    world_->addCollisionObject(obj.get(), kEnvGroup, kBodyGroup);
    env_kind_.push_back({obj.get(), kind});
    env_objects_.push_back(std::move(obj));
    shapes_.push_back(std::move(shape));
  }

  void BuildEnvironment() {
    // floor: a thick box whose top face is floor_z (box-sphere gives one exact point)
    AddEnvBox({0.0, 0.0, env_.floor_z_m - 0.5}, {50.0, 50.0, 0.5}, env_.foot_floor,
              EnvKind::kFloor);
    if (env_.chair_present) {
      AddEnvBox(env_.seat_center_m, env_.seat_half_extents_m, env_.body_chair, EnvKind::kChair);
    }
  }

  EnvKind KindOf(const btCollisionObject* obj) const {
    for (const auto& [o, kind] : env_kind_) {
      if (o == obj) return kind;
    }
    return EnvKind::kNone;
  }

  int ModelLinkOf(const btCollisionObject* obj) const {
    for (size_t c = 0; c < colliders_.size(); ++c) {
      if (colliders_[c].get() == obj) return collider_link_[c];
    }
    return -1;
  }

  void UpdateKinematics() {
    // Bullet only refreshes its cached link transforms at the start of a step
    mb_->forwardKinematics(scratch_q_, scratch_v_);
    link_poses_.resize(model_.links.size());
    bt_rotation_.resize(model_.links.size());
    for (size_t i = 0; i < model_.links.size(); ++i) {
      const int bt = BtLink(static_cast<int>(i));
      const btTransform t_com =
          bt < 0 ? mb_->getBaseWorldTransform() : mb_->getLink(bt).m_cachedWorldTransform;
      Eigen::Isometry3d pose = Eg(FromBulletWorld(t_com));
      bt_rotation_[i] = pose.linear();
      // the 3-D body's Bullet frames are principal axes: back to the model's link axes
      if (Floating3d()) pose.linear() = bt_rotation_[i] * principal_[i].transpose();
      pose.translation() -= pose.linear() * model_.links[i].com_m;
      link_poses_[i] = pose;
    }
    omega_.resize(mb_->getNumLinks() + 1);
    vel_.resize(mb_->getNumLinks() + 1);
    mb_->compTreeLinkVelocities(omega_.data(), vel_.data());
  }

  void CollectContacts() {
    // per pad / seat: sum the impulses of every point of every manifold, divide by h
    report_.pad_force_N.fill(Eigen::Vector3d::Zero());
    report_.seat_force_N.setZero();
    report_.other_contacts.clear();
    const double inv_h = 1.0 / opt_.h_s;
    const int n = dispatcher_->getNumManifolds();
    for (int m = 0; m < n; ++m) {
      const btPersistentManifold* man = dispatcher_->getManifoldByIndexInternal(m);
      const btCollisionObject* b0 = man->getBody0();
      const btCollisionObject* b1 = man->getBody1();
      int link = ModelLinkOf(b0);
      bool body_is_0 = true;
      if (link < 0) {
        link = ModelLinkOf(b1);
        body_is_0 = false;
      }
      const EnvKind kind = KindOf(body_is_0 ? b1 : b0);
      if (link < 0 || kind == EnvKind::kNone) continue;
      for (int p = 0; p < man->getNumContacts(); ++p) {
        const btManifoldPoint& pt = man->getContactPoint(p);
        const int child = body_is_0 ? pt.m_index0 : pt.m_index1;
        const auto& refs = child_refs_[link];
        if (child < 0 || child >= static_cast<int>(refs.size())) continue;
        const Collider& col = model_.links[link].colliders[refs[child].collider];
        // impulse on body 0 along the normal on B and the friction direction (the planar
        // body never solves the second one: its impulse stays 0; the 3-D body solves both)
        btVector3 impulse_on_0 = pt.m_normalWorldOnB * pt.getAppliedImpulse() +
                                 pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1;
        if (Floating3d()) impulse_on_0 += pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
        const Eigen::Vector3d force_on_body =
            (body_is_0 ? 1.0 : -1.0) * inv_h * FromBulletWorld(impulse_on_0);
        const bool touching = pt.getDistance() <= 0.0 || pt.getAppliedImpulse() > 0.0;
        BookContact(col, kind, model_.links[link].name, force_on_body, &report_, touching);
      }
    }
  }

  BodyModel model_;
  Environment env_;
  BackendOptions opt_;

  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btCollisionAlgorithmCreateFunc> sphere_box_;
  std::unique_ptr<btCollisionAlgorithmCreateFunc> box_sphere_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btMultiBody> mb_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<int> collider_link_;                 // model link of each collider
  std::vector<std::vector<ChildRef>> child_refs_;  // per model link: compound children
  std::vector<std::unique_ptr<btCollisionObject>> env_objects_;
  std::vector<std::pair<const btCollisionObject*, EnvKind>> env_kind_;

  std::array<double, kNumJoints> tau_{};
  std::vector<Eigen::Vector3d> ext_force_;  // per model link
  std::vector<Eigen::Vector3d> ext_torque_;
  std::vector<Eigen::Matrix3d> principal_;  // the 3-D body: Bullet link axes -> link axes
  BodyState fixed_root_state_;
  ContactReport report_;
  std::vector<Eigen::Isometry3d> link_poses_;
  std::vector<Eigen::Matrix3d> bt_rotation_;  // per model link: Bullet's link frame in the world
  std::vector<btVector3> omega_, vel_;
  btAlignedObjectArray<btQuaternion> scratch_q_;
  btAlignedObjectArray<btVector3> scratch_v_;
};

}  // namespace

std::unique_ptr<PhysicsBackend> MakeBulletBackend(const BodyModel& body, const Environment& env,
                                                  const BackendOptions& opt) {
  return std::make_unique<BulletBackend>(body, env, opt);
}

}  // namespace halemu::emu
