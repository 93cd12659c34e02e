#include "target/robot/robot_model.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <tinyxml2.h>

namespace imp::robot {

Name::Name(std::string_view text) : size_(std::min(text.size(), kMaxNameLength)) {
  std::copy_n(text.data(), size_, chars_.data());
  chars_[size_] = '\0';
}

std::optional<std::size_t> RobotModel::joint_index(std::string_view name) const {
  for (std::size_t i = 0; i < num_joints_; ++i) {
    if (joint_name(i) == name) return i;
  }
  return std::nullopt;
}

std::optional<std::size_t> RobotModel::link_segment(std::string_view name) const {
  for (std::size_t s = 0; s < num_segments_; ++s) {
    if (segments_[s].link_name.view() == name) return s;
  }
  return std::nullopt;
}

namespace {

template <class Field>
JointVector collect(const RobotModel& model, Field field) {
  JointVector v(static_cast<Eigen::Index>(model.num_joints()));
  for (std::size_t i = 0; i < model.num_joints(); ++i) {
    v[static_cast<Eigen::Index>(i)] = field(model.limits(i));
  }
  return v;
}

}  // namespace

JointVector RobotModel::lower_limits_rad() const {
  return collect(*this, [](const JointLimits& l) { return l.lower_rad; });
}
JointVector RobotModel::upper_limits_rad() const {
  return collect(*this, [](const JointLimits& l) { return l.upper_rad; });
}
JointVector RobotModel::velocity_limits_rad_s() const {
  return collect(*this, [](const JointLimits& l) { return l.velocity_rad_s; });
}
JointVector RobotModel::effort_limits_nm() const {
  return collect(*this, [](const JointLimits& l) { return l.effort_nm; });
}

double RobotModel::moving_mass_kg() const {
  double m = 0.0;
  for (std::size_t s = 0; s < num_segments_; ++s)
    m += segments_[s].inertial.mass_kg;
  return m;
}

// =================================================================================================
// URDF parsing (configuration time)
// =================================================================================================

namespace {

struct LinkDesc {
  std::string name;
  int line = 0;
  Inertial inertial;
  int parent_joint = -1;  ///< index into the joint list, -1 for a root
};

struct JointDesc {
  std::string name;
  int line = 0;
  std::string type;
  std::string parent;
  std::string child;
  Eigen::Matrix3d R_parent_joint = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_parent_joint_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  JointLimits limits;
  JointDynamics dynamics;
};

/// Collects the first error; every helper returns false once it failed.
class Context {
 public:
  explicit Context(std::string_view source) : source_(source) {}

  bool fail(const tinyxml2::XMLElement* element, const std::string& message) {
    if (!error_.empty()) return false;
    error_ = source_;
    if (element != nullptr) {
      error_ += ":" + std::to_string(element->GetLineNum()) + ": <" + element->Name();
      if (const char* name = element->Attribute("name")) {
        error_ += std::string(" name=\"") + name + "\"";
      }
      error_ += ">";
    }
    error_ += ": " + message;
    return false;
  }
  bool fail(const std::string& message) { return fail(nullptr, message); }

  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::string error_;
};

/// Parses exactly `count` finite numbers separated by white space.
bool parse_numbers(std::string_view text, double* out, std::size_t count) {
  const char* p = text.data();
  const char* end = text.data() + text.size();
  auto skip_space = [&] {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r'))
      ++p;
  };
  for (std::size_t i = 0; i < count; ++i) {
    skip_space();
    if (p < end && *p == '+') ++p;  // from_chars does not accept a leading '+'
    const auto [next, ec] = std::from_chars(p, end, out[i]);
    if (ec != std::errc() || !std::isfinite(out[i])) return false;
    p = next;
  }
  skip_space();
  return p == end;
}

bool read_numbers(Context& ctx, const tinyxml2::XMLElement* element, const char* attribute,
                  double* out, std::size_t count, bool required) {
  const char* text = element->Attribute(attribute);
  if (text == nullptr) {
    if (!required) return true;
    return ctx.fail(element, std::string("missing attribute '") + attribute + "'");
  }
  if (!parse_numbers(text, out, count)) {
    return ctx.fail(element, std::string("attribute '") + attribute + "' is \"" + text +
                                 "\", expected " + std::to_string(count) + " finite number" +
                                 (count > 1 ? "s" : ""));
  }
  return true;
}

bool read_vector3(Context& ctx, const tinyxml2::XMLElement* element, const char* attribute,
                  Eigen::Vector3d& out, bool required) {
  double v[3] = {out.x(), out.y(), out.z()};
  if (!read_numbers(ctx, element, attribute, v, 3, required)) return false;
  out = Eigen::Vector3d(v[0], v[1], v[2]);
  return true;
}

bool read_number(Context& ctx, const tinyxml2::XMLElement* element, const char* attribute,
                 double& out, bool required) {
  return read_numbers(ctx, element, attribute, &out, 1, required);
}

/// URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z: R = Rz·Ry·Rx.
Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// <origin xyz rpy> (optional element; both attributes default to zero).
bool read_origin(Context& ctx, const tinyxml2::XMLElement* parent, Eigen::Matrix3d& R,
                 Eigen::Vector3d& p) {
  R.setIdentity();
  p.setZero();
  const tinyxml2::XMLElement* origin = parent->FirstChildElement("origin");
  if (origin == nullptr) return true;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (!read_vector3(ctx, origin, "xyz", p, false)) return false;
  if (!read_vector3(ctx, origin, "rpy", rpy, false)) return false;
  R = rpy_to_matrix(rpy);
  return true;
}

bool read_link(Context& ctx, const tinyxml2::XMLElement* element, LinkDesc& link) {
  link.line = element->GetLineNum();
  const tinyxml2::XMLElement* inertial = element->FirstChildElement("inertial");
  if (inertial == nullptr) return true;  // a massless link
  Eigen::Matrix3d R_link_inertial;
  Eigen::Vector3d com;
  if (!read_origin(ctx, inertial, R_link_inertial, com)) return false;

  const tinyxml2::XMLElement* mass = inertial->FirstChildElement("mass");
  if (mass == nullptr) return ctx.fail(inertial, "missing <mass>");
  double m = 0.0;
  if (!read_number(ctx, mass, "value", m, true)) return false;
  if (m < 0.0) return ctx.fail(mass, "mass " + std::to_string(m) + " kg is negative");

  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  if (const tinyxml2::XMLElement* inertia = inertial->FirstChildElement("inertia")) {
    double ixx = 0, ixy = 0, ixz = 0, iyy = 0, iyz = 0, izz = 0;
    if (!read_number(ctx, inertia, "ixx", ixx, true) ||
        !read_number(ctx, inertia, "ixy", ixy, false) ||
        !read_number(ctx, inertia, "ixz", ixz, false) ||
        !read_number(ctx, inertia, "iyy", iyy, true) ||
        !read_number(ctx, inertia, "iyz", iyz, false) ||
        !read_number(ctx, inertia, "izz", izz, true)) {
      return false;
    }
    if (ixx < 0.0 || iyy < 0.0 || izz < 0.0) {
      return ctx.fail(inertia, "principal moments ixx, iyy, izz must not be negative");
    }
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  } else if (m > 0.0) {
    return ctx.fail(inertial, "missing <inertia> for a link with mass");
  }
  link.inertial.mass_kg = m;
  link.inertial.com_link_m = com;
  link.inertial.inertia_link_kgm2 = R_link_inertial * I * R_link_inertial.transpose();
  return true;
}

bool read_joint(Context& ctx, const tinyxml2::XMLElement* element, JointDesc& joint) {
  joint.line = element->GetLineNum();
  const char* type = element->Attribute("type");
  if (type == nullptr) return ctx.fail(element, "missing attribute 'type'");
  joint.type = type;
  if (joint.type != "revolute" && joint.type != "fixed") {
    return ctx.fail(element, "joint type '" + joint.type +
                                 "' is not supported (only 'revolute' and 'fixed' are)");
  }
  for (const char* role : {"parent", "child"}) {
    const tinyxml2::XMLElement* e = element->FirstChildElement(role);
    const char* link = e != nullptr ? e->Attribute("link") : nullptr;
    if (link == nullptr || *link == '\0') {
      return ctx.fail(element, std::string("missing <") + role + " link=\"...\">");
    }
    (std::string_view(role) == "parent" ? joint.parent : joint.child) = link;
  }
  if (!read_origin(ctx, element, joint.R_parent_joint, joint.p_parent_joint_m)) return false;
  if (joint.type == "fixed") return true;

  if (element->FirstChildElement("mimic") != nullptr) {
    return ctx.fail(element, "<mimic> joints are not supported");
  }
  if (const tinyxml2::XMLElement* axis = element->FirstChildElement("axis")) {
    if (!read_vector3(ctx, axis, "xyz", joint.axis, true)) return false;
    const double norm = joint.axis.norm();
    if (norm < 1e-9) return ctx.fail(axis, "axis xyz is the zero vector");
    joint.axis /= norm;
  }
  const tinyxml2::XMLElement* limit = element->FirstChildElement("limit");
  if (limit == nullptr) return ctx.fail(element, "a revolute joint needs <limit>");
  JointLimits& l = joint.limits;
  if (!read_number(ctx, limit, "lower", l.lower_rad, true) ||
      !read_number(ctx, limit, "upper", l.upper_rad, true) ||
      !read_number(ctx, limit, "effort", l.effort_nm, true) ||
      !read_number(ctx, limit, "velocity", l.velocity_rad_s, true)) {
    return false;
  }
  if (!(l.lower_rad < l.upper_rad)) {
    return ctx.fail(limit, "lower " + std::to_string(l.lower_rad) + " must be below upper " +
                               std::to_string(l.upper_rad));
  }
  if (!(l.effort_nm > 0.0) || !(l.velocity_rad_s > 0.0)) {
    return ctx.fail(limit, "effort and velocity must be positive");
  }
  if (const tinyxml2::XMLElement* dynamics = element->FirstChildElement("dynamics")) {
    JointDynamics& d = joint.dynamics;
    if (!read_number(ctx, dynamics, "damping", d.damping_nm_s_per_rad, false) ||
        !read_number(ctx, dynamics, "friction", d.friction_nm, false)) {
      return false;
    }
    if (d.damping_nm_s_per_rad < 0.0 || d.friction_nm < 0.0) {
      return ctx.fail(dynamics, "damping and friction must not be negative");
    }
  }
  return true;
}

/// Adds inertial `b` (given in a frame at pose (R_a_b, p_a_b) in frame a) to inertial `a`.
void lump(Inertial& a, const Inertial& b, const Eigen::Matrix3d& R_a_b,
          const Eigen::Vector3d& p_a_b) {
  const double m = a.mass_kg + b.mass_kg;
  if (b.mass_kg <= 0.0) return;
  const Eigen::Vector3d c_b = R_a_b * b.com_link_m + p_a_b;
  const Eigen::Vector3d c = (a.mass_kg * a.com_link_m + b.mass_kg * c_b) / m;
  auto shifted = [&c](double mass, const Eigen::Vector3d& com) {
    const Eigen::Vector3d d = com - c;
    return (mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose())).eval();
  };
  const Eigen::Matrix3d I = a.inertia_link_kgm2 + shifted(a.mass_kg, a.com_link_m) +
                            R_a_b * b.inertia_link_kgm2 * R_a_b.transpose() +
                            shifted(b.mass_kg, c_b);
  a.mass_kg = m;
  a.com_link_m = c;
  a.inertia_link_kgm2 = I;
}

}  // namespace

/// Builds a RobotModel from the parsed links and joints (friend of RobotModel).
struct ModelBuilder {
  static bool build(Context& ctx, const std::vector<LinkDesc>& links,
                    const std::vector<JointDesc>& joints, const std::map<std::string, int>& link_id,
                    const ParseOptions& options, RobotModel& model) {
    const auto base_it = link_id.find(options.base_link);
    if (base_it == link_id.end()) {
      return ctx.fail("base link '" + options.base_link + "' is not defined");
    }
    const auto tip_it = link_id.find(options.tip_link);
    if (tip_it == link_id.end()) {
      return ctx.fail("tip link '" + options.tip_link + "' is not defined");
    }
    if (options.base_link == options.tip_link) {
      return ctx.fail("tip link and base link are both '" + options.base_link + "'");
    }
    if (options.base_link.size() > kMaxNameLength || options.tip_link.size() > kMaxNameLength) {
      return ctx.fail("link names longer than " + std::to_string(kMaxNameLength) + " characters");
    }
    if (!options.gravity_base_m_s2.allFinite()) return ctx.fail("gravity is not finite");

    // Walk up from the tip to the base: the chain, tip first.
    std::vector<int> chain;  // joint indices
    std::vector<bool> on_chain(links.size(), false);
    int link = tip_it->second;
    on_chain[static_cast<std::size_t>(link)] = true;
    while (link != base_it->second) {
      const int j = links[static_cast<std::size_t>(link)].parent_joint;
      if (j < 0) {
        return ctx.fail("tip link '" + options.tip_link + "' is not a descendant of base link '" +
                        options.base_link + "'");
      }
      chain.push_back(j);
      link = link_id.at(joints[static_cast<std::size_t>(j)].parent);
      on_chain[static_cast<std::size_t>(link)] = true;
    }
    std::reverse(chain.begin(), chain.end());
    if (chain.size() > kMaxSegments) {
      return ctx.fail("the chain " + options.base_link + " -> " + options.tip_link + " has " +
                      std::to_string(chain.size()) + " joints, more than the " +
                      std::to_string(kMaxSegments) + " this build holds");
    }

    // Every revolute joint must be on the chain: a moving side branch is not modelled.
    std::vector<bool> joint_on_chain(joints.size(), false);
    for (const int j : chain)
      joint_on_chain[static_cast<std::size_t>(j)] = true;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].type != "fixed" && !joint_on_chain[j]) {
        return ctx.fail("line " + std::to_string(joints[j].line) + ": revolute joint '" +
                        joints[j].name + "' is not on the chain " + options.base_link + " -> " +
                        options.tip_link + " (only fixed joints may branch off it)");
      }
    }

    model.source_ =
        Name(ctx.source().size() > kMaxNameLength
                 ? std::string_view(ctx.source()).substr(ctx.source().size() - kMaxNameLength)
                 : std::string_view(ctx.source()));
    model.base_link_ = Name(options.base_link);
    model.tip_link_ = Name(options.tip_link);
    model.gravity_base_m_s2_ = options.gravity_base_m_s2;
    model.num_segments_ = chain.size();
    model.num_joints_ = 0;
    std::vector<int> segment_of_link(links.size(), -1);
    for (std::size_t s = 0; s < chain.size(); ++s) {
      const JointDesc& jd = joints[static_cast<std::size_t>(chain[s])];
      if (jd.name.size() > kMaxNameLength || jd.child.size() > kMaxNameLength) {
        return ctx.fail("line " + std::to_string(jd.line) + ": joint or link name longer than " +
                        std::to_string(kMaxNameLength) + " characters");
      }
      Segment& seg = model.segments_[s];
      seg.joint_name = Name(jd.name);
      seg.link_name = Name(jd.child);
      seg.R_parent_joint = jd.R_parent_joint;
      seg.p_parent_joint_m = jd.p_parent_joint_m;
      seg.axis_joint = jd.axis;
      const int child = link_id.at(jd.child);
      seg.inertial = links[static_cast<std::size_t>(child)].inertial;
      segment_of_link[static_cast<std::size_t>(child)] = static_cast<int>(s);
      if (jd.type == "revolute") {
        if (model.num_joints_ == kMaxJoints) {
          return ctx.fail("more than " + std::to_string(kMaxJoints) +
                          " revolute joints on the chain (proto::kMaxJoints)");
        }
        seg.type = JointType::kRevolute;
        seg.joint_index = static_cast<int>(model.num_joints_);
        model.joint_segment_[model.num_joints_] = s;
        model.limits_[model.num_joints_] = jd.limits;
        model.dynamics_[model.num_joints_] = jd.dynamics;
        ++model.num_joints_;
      } else {
        seg.type = JointType::kFixed;
        seg.joint_index = -1;
      }
    }
    if (model.num_joints_ == 0) {
      return ctx.fail("the chain " + options.base_link + " -> " + options.tip_link +
                      " has no revolute joint");
    }

    // Lump every link off the chain (reached through fixed joints only) into the chain link it
    // hangs from. Links that do not hang from the chain (e.g. a `world` above the base) are
    // ignored: they do not move with any joint.
    for (std::size_t l = 0; l < links.size(); ++l) {
      if (on_chain[l]) continue;
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // pose of link l in the current ancestor
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      int ancestor = static_cast<int>(l);
      std::size_t steps = 0;
      while (!on_chain[static_cast<std::size_t>(ancestor)]) {
        const int j = links[static_cast<std::size_t>(ancestor)].parent_joint;
        if (j < 0 || ++steps > links.size()) break;
        const JointDesc& jd = joints[static_cast<std::size_t>(j)];
        p = jd.R_parent_joint * p + jd.p_parent_joint_m;
        R = jd.R_parent_joint * R;
        ancestor = link_id.at(jd.parent);
      }
      if (!on_chain[static_cast<std::size_t>(ancestor)]) continue;
      const int s = segment_of_link[static_cast<std::size_t>(ancestor)];
      if (s < 0) continue;  // hangs from the base link: fixed to the world
      lump(model.segments_[static_cast<std::size_t>(s)].inertial, links[l].inertial, R, p);
    }
    return true;
  }
};

namespace {

ParseResult parse_document(tinyxml2::XMLDocument& doc, Context& ctx, const ParseOptions& options) {
  ParseResult result;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) {
    ctx.fail("no <robot> root element");
    result.error = ctx.error();
    return result;
  }
  std::vector<LinkDesc> links;
  std::vector<JointDesc> joints;
  std::map<std::string, int> link_id;
  std::map<std::string, int> joint_id;
  bool ok = true;
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement("link"); ok && e != nullptr;
       e = e->NextSiblingElement("link")) {
    const char* name = e->Attribute("name");
    if (name == nullptr || *name == '\0') {
      ok = ctx.fail(e, "missing attribute 'name'");
      break;
    }
    if (link_id.count(name) != 0) {
      ok = ctx.fail(e, "duplicate link name");
      break;
    }
    LinkDesc link;
    link.name = name;
    ok = read_link(ctx, e, link);
    link_id[name] = static_cast<int>(links.size());
    links.push_back(std::move(link));
  }
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement("joint"); ok && e != nullptr;
       e = e->NextSiblingElement("joint")) {
    const char* name = e->Attribute("name");
    if (name == nullptr || *name == '\0') {
      ok = ctx.fail(e, "missing attribute 'name'");
      break;
    }
    if (joint_id.count(name) != 0) {
      ok = ctx.fail(e, "duplicate joint name");
      break;
    }
    JointDesc joint;
    joint.name = name;
    if (!(ok = read_joint(ctx, e, joint))) break;
    const auto parent = link_id.find(joint.parent);
    const auto child = link_id.find(joint.child);
    if (parent == link_id.end()) {
      ok = ctx.fail(e, "parent link '" + joint.parent + "' is not defined");
    } else if (child == link_id.end()) {
      ok = ctx.fail(e, "child link '" + joint.child + "' is not defined");
    } else if (links[static_cast<std::size_t>(child->second)].parent_joint >= 0) {
      ok = ctx.fail(e, "link '" + joint.child + "' already has a parent joint");
    } else if (parent->second == child->second) {
      ok = ctx.fail(e, "a joint cannot connect link '" + joint.child + "' to itself");
    } else {
      links[static_cast<std::size_t>(child->second)].parent_joint = static_cast<int>(joints.size());
      joint_id[name] = static_cast<int>(joints.size());
      joints.push_back(std::move(joint));
    }
  }
  // A loop would make every link in it have a parent; detect it by walking up from each link.
  for (std::size_t l = 0; ok && l < links.size(); ++l) {
    int link = static_cast<int>(l);
    for (std::size_t steps = 0; link >= 0; ++steps) {
      if (steps > links.size()) {
        ok = ctx.fail("the joints form a loop through link '" + links[l].name + "'");
        break;
      }
      const int j = links[static_cast<std::size_t>(link)].parent_joint;
      link = j < 0 ? -1 : link_id.at(joints[static_cast<std::size_t>(j)].parent);
    }
  }
  if (ok) {
    RobotModel model;
    if (ModelBuilder::build(ctx, links, joints, link_id, options, model)) {
      result.model = model;
      return result;
    }
  }
  result.error = ctx.error();
  return result;
}

}  // namespace

ParseResult parse_urdf_file(const std::string& path, const ParseOptions& options) {
  Context ctx(path);
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    ParseResult result;
    const char* detail = doc.ErrorStr();
    result.error = path + ": cannot read the URDF: " + (detail != nullptr ? detail : "unknown");
    return result;
  }
  return parse_document(doc, ctx, options);
}

ParseResult parse_urdf_string(std::string_view xml, std::string_view source_name,
                              const ParseOptions& options) {
  Context ctx(source_name);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    ParseResult result;
    const char* detail = doc.ErrorStr();
    result.error = std::string(source_name) +
                   ": not well-formed XML: " + (detail != nullptr ? detail : "unknown");
    return result;
  }
  return parse_document(doc, ctx, options);
}

// =================================================================================================
// Real-time queries
// =================================================================================================

std::string_view to_string(RobotStatus status) {
  switch (status) {
    case RobotStatus::kOk:
      return "ok";
    case RobotStatus::kWrongSize:
      return "joint vector has the wrong size";
    case RobotStatus::kNonFinite:
      return "joint vector is not finite";
    case RobotStatus::kNotComputed:
      return "forward kinematics not computed";
  }
  return "unknown";
}

RobotWorkspace::RobotWorkspace(const RobotModel& model) {
  const auto n = static_cast<Eigen::Index>(model.num_joints());
  q_rad = JointVector::Zero(n);
  T_base_link.fill(Eigen::Isometry3d::Identity());
  axis_base.fill(Eigen::Vector3d::UnitZ());
  p_joint_base_m.fill(Eigen::Vector3d::Zero());
  J_base_tool = Jacobian::Zero(6, n);
  tau_gravity_nm = JointVector::Zero(n);
}

RobotStatus forward_kinematics(const RobotModel& model, const JointVector& q_rad,
                               RobotWorkspace& ws) {
  ws.kinematics_valid = false;
  ws.jacobian_valid = false;
  ws.gravity_valid = false;
  if (static_cast<std::size_t>(q_rad.size()) != model.num_joints()) return RobotStatus::kWrongSize;
  if (!q_rad.allFinite()) return RobotStatus::kNonFinite;

  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // pose of the current parent link
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (std::size_t s = 0; s < model.num_segments(); ++s) {
    const Segment& seg = model.segment(s);
    p += R * seg.p_parent_joint_m;
    R = R * seg.R_parent_joint;  // now the joint frame
    if (seg.type == JointType::kRevolute) {
      const auto j = static_cast<std::size_t>(seg.joint_index);
      ws.axis_base[j] = R * seg.axis_joint;
      ws.p_joint_base_m[j] = p;
      R = R *
          Eigen::AngleAxisd(q_rad[static_cast<Eigen::Index>(j)], seg.axis_joint).toRotationMatrix();
    }
    Eigen::Isometry3d& T = ws.T_base_link[s];
    T.linear() = R;
    T.translation() = p;
  }
  ws.T_base_tool = ws.T_base_link[model.num_segments() - 1];
  ws.q_rad = q_rad;
  ws.kinematics_valid = true;
  return RobotStatus::kOk;
}

RobotStatus geometric_jacobian(const RobotModel& model, RobotWorkspace& ws) {
  if (!ws.kinematics_valid) return RobotStatus::kNotComputed;
  const std::size_t n = model.num_joints();
  ws.J_base_tool.resize(6, static_cast<Eigen::Index>(n));
  const Eigen::Vector3d p_tool = ws.T_base_tool.translation();
  for (std::size_t j = 0; j < n; ++j) {
    const auto c = static_cast<Eigen::Index>(j);
    ws.J_base_tool.col(c).head<3>() = ws.axis_base[j].cross(p_tool - ws.p_joint_base_m[j]);
    ws.J_base_tool.col(c).tail<3>() = ws.axis_base[j];
  }
  ws.jacobian_valid = true;
  return RobotStatus::kOk;
}

RobotStatus gravity_torques(const RobotModel& model, RobotWorkspace& ws) {
  if (!ws.kinematics_valid) return RobotStatus::kNotComputed;
  ws.tau_gravity_nm.resize(static_cast<Eigen::Index>(model.num_joints()));
  const Eigen::Vector3d minus_g = -model.gravity_base_m_s2();
  // Walk from the tip to the base, accumulating the mass M and first moment Σ m c (base frame)
  // of everything a joint carries; τ_j = a_j · ((Σ m c − M p_j) × (−g)).
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  for (std::size_t s = model.num_segments(); s-- > 0;) {
    const Segment& seg = model.segment(s);
    if (seg.inertial.mass_kg > 0.0) {
      mass += seg.inertial.mass_kg;
      first_moment += seg.inertial.mass_kg * (ws.T_base_link[s] * seg.inertial.com_link_m);
    }
    if (seg.type == JointType::kRevolute) {
      const auto j = static_cast<std::size_t>(seg.joint_index);
      ws.tau_gravity_nm[static_cast<Eigen::Index>(j)] =
          ws.axis_base[j].dot((first_moment - mass * ws.p_joint_base_m[j]).cross(minus_g));
    }
  }
  ws.gravity_valid = true;
  return RobotStatus::kOk;
}

double gravity_potential_j(const RobotModel& model, const RobotWorkspace& ws) {
  if (!ws.kinematics_valid) return std::numeric_limits<double>::quiet_NaN();
  double u = 0.0;
  for (std::size_t s = 0; s < model.num_segments(); ++s) {
    const Inertial& in = model.segment(s).inertial;
    u -= in.mass_kg * model.gravity_base_m_s2().dot(ws.T_base_link[s] * in.com_link_m);
  }
  return u;
}

bool within_position_limits(const RobotModel& model, const JointVector& q_rad, double margin_rad) {
  if (static_cast<std::size_t>(q_rad.size()) != model.num_joints()) return false;
  for (std::size_t i = 0; i < model.num_joints(); ++i) {
    const double q = q_rad[static_cast<Eigen::Index>(i)];
    const JointLimits& l = model.limits(i);
    // Written so that NaN is outside.
    if (!(q >= l.lower_rad + margin_rad && q <= l.upper_rad - margin_rad)) return false;
  }
  return true;
}

void clamp_to_position_limits(const RobotModel& model, JointVector& q_rad) {
  const std::size_t n = std::min(model.num_joints(), static_cast<std::size_t>(q_rad.size()));
  for (std::size_t i = 0; i < n; ++i) {
    double& q = q_rad[static_cast<Eigen::Index>(i)];
    q = std::clamp(q, model.limits(i).lower_rad, model.limits(i).upper_rad);
  }
}

// =================================================================================================
// Inverse kinematics (configuration time)
// =================================================================================================

namespace {

using TaskVector = Eigen::Matrix<double, 5, 1>;
using TaskJacobian = Eigen::Matrix<double, 5, Eigen::Dynamic, Eigen::ColMajor, 5, kMaxJoints>;

/// A unit vector perpendicular to unit vector z.
Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& z) {
  const Eigen::Vector3d helper =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return z.cross(helper).normalized();
}

/// The five-constraint error e = [p_target − p_tool; components of the rotation vector that
/// turns z_tool onto z_target on a basis (a, b) ⊥ z_tool] and its Jacobian de/dq = −J_task.
/// Returns false when the kinematics fail.
bool task_error(const RobotModel& model, const JointVector& q, const Eigen::Vector3d& p_target,
                const Eigen::Vector3d& z_target, RobotWorkspace& ws, TaskVector& e,
                TaskJacobian* J_task, double& angle) {
  if (forward_kinematics(model, q, ws) != RobotStatus::kOk) return false;
  const Eigen::Vector3d z = ws.T_base_tool.linear().col(2);
  const Eigen::Vector3d cross = z.cross(z_target);
  const double s = cross.norm();
  const double c = z.dot(z_target);
  angle = std::atan2(s, c);
  const Eigen::Vector3d a = any_perpendicular(z);
  const Eigen::Vector3d b = z.cross(a);
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  if (s > 1e-14) {
    w = cross * (angle / s);
  } else if (c < 0.0) {
    w = angle * a;  // antiparallel: any perpendicular axis works
  }
  e.head<3>() = p_target - ws.T_base_tool.translation();
  e[3] = a.dot(w);
  e[4] = b.dot(w);
  if (J_task != nullptr) {
    if (geometric_jacobian(model, ws) != RobotStatus::kOk) return false;
    const auto n = static_cast<Eigen::Index>(model.num_joints());
    J_task->resize(5, n);
    J_task->topRows<3>() = ws.J_base_tool.topRows<3>();
    J_task->row(3) = a.transpose() * ws.J_base_tool.bottomRows<3>();
    J_task->row(4) = b.transpose() * ws.J_base_tool.bottomRows<3>();
  }
  return true;
}

}  // namespace

IkResult solve_tool_ik(const RobotModel& model, const Eigen::Vector3d& p_base_target_m,
                       const Eigen::Vector3d& z_base_target, const JointVector& q_seed,
                       RobotWorkspace& ws, const IkOptions& options) {
  IkResult result;
  result.q_rad = q_seed;
  result.residual = std::numeric_limits<double>::infinity();
  result.position_error_m = result.residual;
  result.direction_error_rad = result.residual;
  const double z_norm = z_base_target.norm();
  if (static_cast<std::size_t>(q_seed.size()) != model.num_joints() || !q_seed.allFinite() ||
      !p_base_target_m.allFinite() || !(z_norm > 1e-12) || !z_base_target.allFinite()) {
    return result;
  }
  const Eigen::Vector3d z_target = z_base_target / z_norm;
  JointVector q = q_seed;
  if (options.respect_joint_limits) clamp_to_position_limits(model, q);

  TaskVector e;
  TaskJacobian J;
  double angle = 0.0;
  if (!task_error(model, q, p_base_target_m, z_target, ws, e, &J, angle)) return result;
  double error = e.norm();
  double lambda = options.initial_damping;
  int iteration = 0;
  for (; iteration < options.max_iterations && error > options.tolerance; ++iteration) {
    // Levenberg–Marquardt step dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e, limited to max_step_rad.
    const Eigen::Matrix<double, 5, 5> A =
        J * J.transpose() + lambda * lambda * Eigen::Matrix<double, 5, 5>::Identity();
    JointVector dq = J.transpose() * A.ldlt().solve(e);
    const double step = dq.cwiseAbs().maxCoeff();
    if (step > options.max_step_rad) dq *= options.max_step_rad / step;
    JointVector q_try = q + dq;
    if (options.respect_joint_limits) clamp_to_position_limits(model, q_try);
    TaskVector e_try;
    double angle_try = 0.0;
    if (task_error(model, q_try, p_base_target_m, z_target, ws, e_try, nullptr, angle_try) &&
        e_try.norm() < error) {
      q = q_try;
      lambda = std::max(lambda / 3.0, 1e-12);
      if (!task_error(model, q, p_base_target_m, z_target, ws, e, &J, angle)) break;
      error = e.norm();
    } else {
      lambda *= 4.0;
      if (lambda > 1e6) break;  // no descent direction left (stuck at a limit or singular)
    }
  }
  // Leave the workspace at the returned configuration.
  (void)task_error(model, q, p_base_target_m, z_target, ws, e, nullptr, angle);
  result.q_rad = q;
  result.iterations = iteration;
  result.position_error_m = e.head<3>().norm();
  result.direction_error_rad = angle;
  result.residual = std::hypot(result.position_error_m, angle);
  result.converged = result.residual <= options.tolerance;
  result.within_limits = within_position_limits(model, q);
  return result;
}

}  // namespace imp::robot
