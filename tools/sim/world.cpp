#include "tools/sim/world.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "target/robot/robot_model.hpp"

namespace imp::sim {
namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

Eigen::Isometry3d pose_of(const mjtNum* pos, const mjtNum* mat9) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mat9);
  return T;
}

}  // namespace

struct World::Impl {
  std::unique_ptr<mjModel, ModelDeleter> m;
  std::unique_ptr<mjData, DataDeleter> d;
  std::string urdf;
  std::int64_t timestep_ns = 1'000'000;
  std::int64_t steps = 0;
  int tool_body = -1;
  double tip_radius_m = 0.0;
  std::vector<std::string> joint_names;
  std::vector<int> qpos_adr;
  std::vector<int> dof_adr;
  std::vector<double> limits_nm;
  std::vector<double> tau_nm;
  mutable std::vector<double> q;   // copies in joint order (MuJoCo's order may differ in general)
  mutable std::vector<double> qd;

  void refresh_kinematics() {
    mj_kinematics(m.get(), d.get());
    mj_comPos(m.get(), d.get());
    mj_comVel(m.get(), d.get());
    for (std::size_t j = 0; j < qpos_adr.size(); ++j) {
      q[j] = d->qpos[qpos_adr[j]];
      qd[j] = d->qvel[dof_adr[j]];
    }
  }

  // [angular; linear] velocity at the tool_tip origin, base frame.
  void tip_twist(Eigen::Vector3d& w_rad_s, Eigen::Vector3d& v_m_s) const {
    mjtNum v[6];
    mj_objectVelocity(m.get(), d.get(), mjOBJ_BODY, tool_body, v, 0);
    w_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
    v_m_s = Eigen::Vector3d(v[3], v[4], v[5]);
  }
  Eigen::Vector3d tip_velocity() const {
    Eigen::Vector3d w_rad_s, v_m_s;
    tip_twist(w_rad_s, v_m_s);
    return v_m_s;
  }
  // The tip ball: radius tip_radius_m, its front point at the tool_tip origin, so its centre
  // lies tip_radius_m behind the origin along the tool axis (z of tool_tip points out of it).
  Eigen::Vector3d ball_center(const Eigen::Isometry3d& T_base_tool) const {
    return T_base_tool * Eigen::Vector3d(0.0, 0.0, -tip_radius_m);
  }
  // The contact of the ball with the balloon at the current state.
  ContactState contact_at(const Balloon& balloon, double t_s) const {
    const Eigen::Isometry3d T = tip_pose();
    Eigen::Vector3d w_rad_s, v_m_s;
    tip_twist(w_rad_s, v_m_s);
    const Eigen::Vector3d c = ball_center(T);
    return balloon.contact(c, v_m_s + w_rad_s.cross(c - T.translation()), t_s);
  }

  Eigen::Isometry3d tip_pose() const {
    return pose_of(d->xpos + 3 * tool_body, d->xmat + 9 * tool_body);
  }
};

World::World(const Scenario& scenario)
    : impl_(std::make_unique<Impl>()), balloon_(scenario.object) {
  Impl& w = *impl_;
  w.urdf = resolved_urdf_path(scenario.robot);
  char error[1000] = {0};
  w.m.reset(mj_loadXML(w.urdf.c_str(), nullptr, error, sizeof(error)));
  if (!w.m) throw std::runtime_error("MuJoCo cannot load '" + w.urdf + "': " + error);
  mjModel* m = w.m.get();

  // Physics options.
  w.timestep_ns = std::llround(scenario.physics.timestep_s * 1e9);
  m->opt.timestep = 1e-9 * static_cast<double>(w.timestep_ns);
  m->opt.integrator = mjINT_EULER;  // semi-implicit Euler, joint damping integrated implicitly
  for (int i = 0; i < 3; ++i) m->opt.gravity[i] = scenario.physics.gravity_m_s2[static_cast<std::size_t>(i)];
  m->opt.disableflags |= mjDSBL_CONTACT;  // the balloon contact is ours; no self-collision
  if (!scenario.physics.joint_damping) {
    for (int i = 0; i < m->nv; ++i) m->dof_damping[i] = 0.0;
  }
  if (!scenario.physics.joint_friction) {
    for (int i = 0; i < m->nv; ++i) m->dof_frictionloss[i] = 0.0;
  }
  const auto& armature = scenario.physics.joint_armature_kg_m2;
  if (!armature.empty()) {
    if (armature.size() != static_cast<std::size_t>(m->nv)) {
      throw std::runtime_error("physics.joint_armature_kg_m2 has " +
                               std::to_string(armature.size()) + " entries but '" + w.urdf +
                               "' has " + std::to_string(m->nv) + " joints");
    }
    for (int i = 0; i < m->nv; ++i) m->dof_armature[i] = armature[static_cast<std::size_t>(i)];
  }

  w.tool_body = mj_name2id(m, mjOBJ_BODY, "tool_tip");
  if (w.tool_body < 0) {
    throw std::runtime_error("'" + w.urdf +
                             "' has no body 'tool_tip' (keep it with <compiler fusestatic=\"false\"/>)");
  }
  w.tip_radius_m = scenario.object.contact.tip_radius_m;

  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE) {
      throw std::runtime_error("'" + w.urdf + "': joint " + std::to_string(j) +
                               " is not revolute; the simulator supports revolute joints only");
    }
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    w.joint_names.emplace_back(name ? name : "");
    w.qpos_adr.push_back(m->jnt_qposadr[j]);
    w.dof_adr.push_back(m->jnt_dofadr[j]);
  }
  const std::size_t n = w.joint_names.size();
  if (n == 0 || n > kMaxJoints) {
    throw std::runtime_error("'" + w.urdf + "' has " + std::to_string(n) +
                             " joints; the simulator supports 1.." + std::to_string(kMaxJoints));
  }
  for (int g = 0; g < m->ngeom; ++g) {
    const int t = m->geom_type[g];
    if (t != mjGEOM_CYLINDER && t != mjGEOM_CAPSULE && t != mjGEOM_SPHERE && t != mjGEOM_BOX) {
      throw std::runtime_error("'" + w.urdf + "': collision geometry " + std::to_string(g) +
                               " is neither a cylinder, capsule, sphere nor box; the renderer "
                               "draws only those");
    }
  }

  // Torque limits: the scenario's, else the URDF's effort limits (MuJoCo does not import them).
  if (!scenario.robot.torque_limits_nm.empty()) {
    if (scenario.robot.torque_limits_nm.size() != n) {
      throw std::runtime_error("robot.torque_limits_nm has " +
                               std::to_string(scenario.robot.torque_limits_nm.size()) +
                               " entries but '" + w.urdf + "' has " + std::to_string(n) +
                               " joints");
    }
    w.limits_nm = scenario.robot.torque_limits_nm;
  }
  const robot::ParseResult parsed = robot::parse_urdf_file(w.urdf);
  if (!parsed.model) throw std::runtime_error(parsed.error);
  const robot::RobotModel& model = *parsed.model;
  if (model.num_joints() != n) {
    throw std::runtime_error("'" + w.urdf + "': MuJoCo sees " + std::to_string(n) +
                             " joints, the robot model " + std::to_string(model.num_joints()));
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (model.joint_name(j) != w.joint_names[j]) {
      throw std::runtime_error("'" + w.urdf + "': joint order differs between MuJoCo ('" +
                               w.joint_names[j] + "') and the robot model ('" +
                               std::string(model.joint_name(j)) + "')");
    }
  }
  if (w.limits_nm.empty()) {
    for (std::size_t j = 0; j < n; ++j) w.limits_nm.push_back(model.limits(j).effort_nm);
  }

  w.d.reset(mj_makeData(m));
  if (!w.d) throw std::runtime_error("MuJoCo cannot allocate data for '" + w.urdf + "'");
  w.tau_nm.assign(n, 0.0);
  w.q.assign(n, 0.0);
  w.qd.assign(n, 0.0);

  // Initial joints.
  std::vector<double> q0(n, 0.0);
  if (scenario.robot.initial == InitialPose::kJoints) {
    if (scenario.robot.initial_joints_rad.size() != n) {
      throw std::runtime_error("robot.initial_joints_rad has " +
                               std::to_string(scenario.robot.initial_joints_rad.size()) +
                               " entries but '" + w.urdf + "' has " + std::to_string(n) +
                               " joints");
    }
    q0 = scenario.robot.initial_joints_rad;
  } else {
    // Tool tip ik_offset_m above the pole at t = 0, tool axis pointing down into the balloon.
    const Eigen::Vector3d c = balloon_.center_base_m();
    const Eigen::Vector3d target =
        c + Eigen::Vector3d(0.0, 0.0, balloon_.radius_m(0.0) + scenario.robot.ik_offset_m);
    robot::RobotWorkspace ws(model);
    robot::JointVector seed = robot::JointVector::Zero(static_cast<Eigen::Index>(n));
    seed[0] = std::atan2(c.y(), c.x());
    const robot::IkResult ik =
        robot::solve_tool_ik(model, target, -Eigen::Vector3d::UnitZ(), seed, ws);
    if (!ik.converged || ik.position_error_m > 1e-6 || ik.direction_error_rad > 1e-6) {
      throw std::runtime_error("robot.initial = ik: no joint solution puts the tool tip " +
                               std::to_string(scenario.robot.ik_offset_m) +
                               " m above the pole (position error " +
                               std::to_string(ik.position_error_m) + " m)");
    }
    for (std::size_t j = 0; j < n; ++j) q0[j] = ik.q_rad[static_cast<Eigen::Index>(j)];
  }
  std::vector<double> zeros(n, 0.0);
  set_joint_state(q0, zeros);
  last_.t_ns = 0;
  last_.radius_m = balloon_.radius_m(0.0);
  last_.joint_count = n;
}

World::~World() = default;

std::int64_t World::now_ns() const { return impl_->steps * impl_->timestep_ns; }
std::int64_t World::timestep_ns() const { return impl_->timestep_ns; }
std::size_t World::joint_count() const { return impl_->joint_names.size(); }
const std::vector<std::string>& World::joint_names() const { return impl_->joint_names; }
std::span<const double> World::joint_torques() const { return impl_->tau_nm; }
std::span<const double> World::torque_limits_nm() const { return impl_->limits_nm; }
std::span<const double> World::joint_positions() const { return impl_->q; }
std::span<const double> World::joint_velocities() const { return impl_->qd; }

void World::set_joint_torques(std::span<const double> tau_nm) {
  Impl& w = *impl_;
  if (tau_nm.size() != w.tau_nm.size()) {
    throw std::invalid_argument("set_joint_torques: " + std::to_string(tau_nm.size()) +
                                " torques for " + std::to_string(w.tau_nm.size()) + " joints");
  }
  for (std::size_t j = 0; j < tau_nm.size(); ++j) {
    if (!std::isfinite(tau_nm[j])) {
      throw std::invalid_argument("set_joint_torques: torque of joint " + w.joint_names[j] +
                                  " is not finite");
    }
    w.tau_nm[j] = std::clamp(tau_nm[j], -w.limits_nm[j], w.limits_nm[j]);
  }
}

void World::set_joint_state(std::span<const double> q_rad, std::span<const double> qd_rad_s) {
  Impl& w = *impl_;
  if (q_rad.size() != w.q.size() || qd_rad_s.size() != w.q.size()) {
    throw std::invalid_argument("set_joint_state: wrong number of joints");
  }
  for (std::size_t j = 0; j < q_rad.size(); ++j) {
    w.d->qpos[w.qpos_adr[j]] = q_rad[j];
    w.d->qvel[w.dof_adr[j]] = qd_rad_s[j];
  }
  w.refresh_kinematics();
}

void World::step() {
  Impl& w = *impl_;
  mjModel* m = w.m.get();
  mjData* d = w.d.get();
  const std::size_t n = w.q.size();
  for (std::size_t j = 0; j < n; ++j) d->qfrc_applied[w.dof_adr[j]] = w.tau_nm[j];

  // Position and velocity stages at the state of now; the contact force from the same state.
  mj_step1(m, d);
  const std::int64_t t_ns = now_ns();
  const double t_s = 1e-9 * static_cast<double>(t_ns);
  last_.t_ns = t_ns;
  last_.radius_m = balloon_.radius_m(t_s);
  last_.joint_count = n;
  for (std::size_t j = 0; j < n; ++j) {
    last_.q_rad[j] = d->qpos[w.qpos_adr[j]];
    last_.qd_rad_s[j] = d->qvel[w.dof_adr[j]];
    last_.tau_nm[j] = w.tau_nm[j];
  }
  last_.T_base_tool = w.tip_pose();
  last_.v_tool_base_m_s = w.tip_velocity();
  last_.contact = w.contact_at(balloon_, t_s);
  // xfrc_applied is [force; torque] at the body's centre of mass, which for tool_tip is its
  // origin; the force acts at the ball's centre, hence the moment of the offset.
  const Eigen::Vector3d lever = w.ball_center(last_.T_base_tool) - last_.T_base_tool.translation();
  const Eigen::Vector3d torque = lever.cross(last_.contact.force_base_n);
  mjtNum* f = d->xfrc_applied + 6 * w.tool_body;
  for (int i = 0; i < 3; ++i) {
    f[i] = last_.contact.force_base_n[i] + external_force_n_[i];
    f[3 + i] = torque[i];
  }

  mj_step2(m, d);
  ++w.steps;
  if (d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQPOS].number > 0 ||
      d->warning[mjWARN_BADQVEL].number > 0) {
    throw std::runtime_error("MuJoCo: the simulation became unstable at t = " +
                             std::to_string(now_s()) + " s (non-finite state)");
  }
  w.refresh_kinematics();
}

void World::set_tool_external_force(const Eigen::Vector3d& force_base_n) {
  if (!force_base_n.allFinite()) {
    throw std::invalid_argument("World::set_tool_external_force: non-finite force");
  }
  external_force_n_ = force_base_n;
}

Eigen::Isometry3d World::tool_pose() const { return impl_->tip_pose(); }
Eigen::Vector3d World::tool_velocity() const { return impl_->tip_velocity(); }

ContactState World::contact_now() const { return impl_->contact_at(balloon_, now_s()); }

void World::scene_state(SceneState& out) const {
  const Impl& w = *impl_;
  const mjModel* m = w.m.get();
  const mjData* d = w.d.get();
  out.t_ns = now_ns();
  out.radius_m = balloon_.radius_m(now_s());
  out.dent = balloon_.dent(contact_now(), out.radius_m);
  out.robot.cylinders.clear();
  out.robot.spheres.clear();
  out.robot.boxes.clear();
  for (int g = 0; g < m->ngeom; ++g) {
    const Eigen::Isometry3d T = pose_of(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g);
    const mjtNum* size = m->geom_size + 3 * g;
    switch (m->geom_type[g]) {
      case mjGEOM_CYLINDER:
        out.robot.cylinders.push_back({T, size[0], size[1]});
        break;
      case mjGEOM_CAPSULE:
        out.robot.cylinders.push_back({T, size[0], size[1]});
        out.robot.spheres.push_back({T * Eigen::Vector3d(0.0, 0.0, size[1]), size[0]});
        out.robot.spheres.push_back({T * Eigen::Vector3d(0.0, 0.0, -size[1]), size[0]});
        break;
      case mjGEOM_SPHERE:
        out.robot.spheres.push_back({T.translation(), size[0]});
        break;
      case mjGEOM_BOX:
        out.robot.boxes.push_back({T, Eigen::Vector3d(size[0], size[1], size[2])});
        break;
      default:
        break;  // rejected at construction
    }
  }
  out.robot.spheres.push_back({w.ball_center(w.tip_pose()), w.tip_radius_m});
}

void World::render(Renderer& renderer, std::uint64_t sequence, host::RgbdFrame& frame,
                   FrameGroundTruth& truth) const {
  thread_local SceneState scene;
  scene_state(scene);
  renderer.render(scene, sequence, frame, truth);
}

}  // namespace imp::sim
