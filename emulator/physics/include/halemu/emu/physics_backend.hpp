// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

/// The physics contract of the emulator (docs/conventions.md, "The physics contract").
/// Everything here is engine-neutral: the Bullet backend (and later ODE) implement
/// PhysicsBackend; nothing above this header may know which engine runs.
namespace halemu::emu {

/// Number of actuated joints (and power units): index = side * 3 + joint.
inline constexpr int kNumJoints = 6;
/// Number of FRF pads: index = side * 3 + pad (toe 0, ball 1, heel 2).
inline constexpr int kNumPads = 6;

/// What a body part's contact means for the oracle.
enum class ContactRole {
  kPad,     ///< an FRF sensor pad under a shoe; may touch the floor
  kSeat,    ///< buttocks / posterior thigh; may touch the chair seat
  kOther,   ///< any other body part; touching anything is a fall in the oracle's eyes
};

/// One collision shape on a link, in the link frame.
struct Collider {
  enum class Shape { kSphere, kBox };
  Shape shape = Shape::kSphere;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();      ///< centre in the link frame
  double radius_m = 0.0;                                      ///< sphere radius
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  ///< box half sizes
  ContactRole role = ContactRole::kOther;
  int pad_index = -1;  ///< 0..5 for a kPad collider, else -1
};

/// The moment law of a passive joint (the 3-D wearer's hip ab/adduction and rotation,
/// subtalar, arm joints: issue 18), applied by the engine itself every step, flexion-sign
/// convention of the joint's axis: M = -k (q - rest) - c qd, plus a one-sided end stop
/// beyond the link's lower_rad / upper_rad, M_stop = -k_stop (q - limit) - c_stop qd (only
/// while it pushes back). All zero: a free hinge. Not used for actuated joints (their
/// passive moments are computed above the interface).
struct PassiveJointLaw {
  double stiffness_Nm_per_rad = 0.0;
  double damping_Nms_per_rad = 0.0;
  double rest_rad = 0.0;
  double stop_stiffness_Nm_per_rad = 0.0;  ///< 0: no end stop
  double stop_damping_Nms_per_rad = 0.0;
};

/// One rigid link of the body tree. Link 0 is the root (pelvis + head-arms-trunk), attached
/// to the world by a planar joint (x, z, pitch) or fixed (test option).
struct Link {
  std::string name;
  std::string joint_name;  ///< the URDF joint that attaches it to its parent ("" for the root)
  int parent = -1;  ///< index of the parent link, -1 for the root
  /// Pose of this link's joint frame in the parent link frame (the link frame = joint frame).
  Eigen::Isometry3d joint_origin = Eigen::Isometry3d::Identity();
  bool revolute = true;  ///< false: rigidly fixed to the parent
  /// Joint axis in the link frame; the sign is chosen so a positive joint angle is
  /// anatomical flexion (docs/conventions.md).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
  double lower_rad = 0.0;  ///< anatomical end stop (enforced above the interface)
  double upper_rad = 0.0;
  int joint_index = -1;  ///< 0..5 for an actuated joint, else -1 (a passive joint)
  PassiveJointLaw passive;  ///< the law of a passive joint (joint_index -1, revolute)
  double mass_kg = 0.0;  ///< human segment + suit parts fixed on it, lumped
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();           ///< in the link frame
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Identity();  ///< about the COM, link axes
  std::vector<Collider> colliders;
};

/// The engine-neutral body description, built from the URDF.
struct BodyModel {
  std::vector<Link> links;
  /// Total mass (sum over links), kg.
  double TotalMass() const;
  /// Index of the link with this name, or -1.
  int FindLink(std::string_view name) const;
  /// Indices of the passive joint links (revolute, joint_index -1), in link order: the order
  /// of FloatingState::passive_q_rad. Empty for the planar body.
  std::vector<int> PassiveLinks() const;
};

/// Contact law shared by every engine: normal stiffness and damping, Coulomb friction.
struct ContactParams {
  double stiffness_N_per_m = 1e6;
  double damping_Ns_per_m = 2e3;
  double friction = 0.6;
};

/// The fixed world around the body.
struct Environment {
  double gravity_mps2 = 9.81;  ///< along -z
  double floor_z_m = 0.0;
  bool chair_present = true;
  Eigen::Vector3d seat_center_m{-0.25, 0.0, 0.42};      ///< seat block centre, world
  Eigen::Vector3d seat_half_extents_m{0.22, 0.25, 0.03};  ///< top face at the seat height
  ContactParams foot_floor;
  ContactParams body_chair{5e4, 2e3, 0.6};
};

/// How the root link is attached to the world.
enum class RootJoint {
  kPlanar,    ///< x, z and pitch: the sagittal model every user above the interface runs
  kFloating,  ///< 6 DOF (the 3-D wearer of issue 18): SetFloatingState / GetFloatingState;
              ///< GetState() is then the state's sagittal projection. Every engine
              ///< (docs/engines.md, "Floating root").
              ///< Only with it (or a pinned root of it) may the model have any number of
              ///< links, passive joints among them (the 3-D body, halemu/emu/body3d.hpp)
};

/// Options of one backend instance.
struct BackendOptions {
  double h_s = 0.001;       ///< fixed physics step
  bool fixed_root = false;  ///< pin the root to the world at its initial pose (tests)
  bool contacts = true;     ///< false: no collision at all (invariant tests)
  RootJoint root = RootJoint::kPlanar;  ///< ignored with fixed_root
};

/// Generalised state: planar root + six joints.
struct BodyState {
  double root_x_m = 0.0, root_z_m = 0.0, root_pitch_rad = 0.0;
  double root_vx_mps = 0.0, root_vz_mps = 0.0, root_pitch_rate_radps = 0.0;
  std::array<double, kNumJoints> q_rad{};
  std::array<double, kNumJoints> qd_radps{};
};

/// The 3-D state of a floating-root body: the root link frame's pose in the world, the
/// velocity of its origin and its angular velocity (world frame), and the six joints.
struct FloatingState {
  Eigen::Vector3d root_position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond root_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d root_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d root_angular_velocity_radps = Eigen::Vector3d::Zero();
  std::array<double, kNumJoints> q_rad{};
  std::array<double, kNumJoints> qd_radps{};
  /// The passive joints (BodyModel::PassiveLinks() order); empty or short: zero.
  std::vector<double> passive_q_rad;
  std::vector<double> passive_qd_radps;
};

/// Contact forces measured by the engine after the last step (world frame, force exerted
/// *on the body*).
struct ContactReport {
  /// floor on each pad (explicitly zeroed: Eigen's default constructor leaves values undefined)
  std::array<Eigen::Vector3d, kNumPads> pad_force_N{
      Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
      Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d seat_force_N = Eigen::Vector3d::Zero();  ///< chair on the body
  /// Names of links whose kOther colliders touched anything this step (oracle: fall).
  std::vector<std::string> other_contacts;
};

/// One physics engine. Construct through MakeBackend(). Not thread-safe; one per run.
/// The step loop never throws; construction throws std::runtime_error on a bad model.
class PhysicsBackend {
 public:
  virtual ~PhysicsBackend() = default;
  /// "bullet", "ode" or "mujoco".
  virtual std::string_view Name() const = 0;
  /// Fixed step h in seconds.
  virtual double TimeStep() const = 0;
  /// Teleports the body to a state (positions and velocities); clears contacts.
  virtual void SetState(const BodyState& state) = 0;
  virtual BodyState GetState() const = 0;
  /// Teleports a floating-root body (RootJoint::kFloating) to a 3-D state; clears contacts.
  /// Only a backend built with a floating root has one: the others throw std::logic_error.
  virtual void SetFloatingState(const FloatingState& state);
  /// The 3-D state of a floating-root body (std::logic_error without a floating root).
  virtual FloatingState GetFloatingState() const;
  /// Joint torques (N m, flexion positive) applied during the next Step() only.
  virtual void SetJointTorques(const std::array<double, kNumJoints>& tau_Nm) = 0;
  /// External force on a link at a world point, during the next Step() only (accumulates).
  virtual void AddExternalForce(int link, const Eigen::Vector3d& point_W,
                                const Eigen::Vector3d& force_W) = 0;
  /// Advances one fixed step h.
  virtual void Step() = 0;
  virtual ContactReport Contacts() const = 0;
  /// Pose of a link frame in the world.
  virtual Eigen::Isometry3d LinkPose(int link) const = 0;
  /// Linear velocity of a link's origin and its angular velocity, world frame.
  virtual Eigen::Vector3d LinkLinearVelocity(int link) const = 0;
  virtual Eigen::Vector3d LinkAngularVelocity(int link) const = 0;
  /// Whole-body centre of mass, world frame.
  virtual Eigen::Vector3d CenterOfMass() const = 0;
};

/// Creates the named engine ("bullet", "ode" or "mujoco"). Throws std::invalid_argument
/// naming the allowed engines for an unknown name.
std::unique_ptr<PhysicsBackend> MakeBackend(std::string_view engine, const BodyModel& body,
                                            const Environment& env, const BackendOptions& opt);

}  // namespace halemu::emu
