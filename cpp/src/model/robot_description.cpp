// URDF -> RobotDescription. urdfdom parses the standard elements; a tinyxml2 pass over
// the same text supplies what urdfdom drops: line numbers, the document order of the
// joints (the q order) and the <spidar_rotor> extension elements.
#include "spidar/model/robot_description.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>

#include <Eigen/Eigenvalues>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

namespace spidar {
namespace {

// Collects urdfdom's error messages so that they end up in the exception.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

struct XmlFacts {
  std::map<std::string, int> link_line, joint_line;
  std::vector<std::string> joint_order;  // document order
  struct RotorParams {
    int line = 0;
    double max_thrust = -1.0, time_constant = 0.0, noise = 0.0;
  };
  std::map<std::string, RotorParams> rotor_params;  // by thrust frame name
};

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  std::ostringstream os;
  os << source;
  if (line > 0) os << ":" << line;
  os << ": " << what;
  throw ModelError(os.str());
}

double number_attribute(const tinyxml2::XMLElement* e, const char* name, double fallback,
                        bool required, const std::string& source) {
  const char* text = e->Attribute(name);
  if (!text) {
    if (required)
      fail(source, e->GetLineNum(),
           std::string("<") + e->Name() + "> needs the attribute '" + name + "'");
    return fallback;
  }
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    fail(source, e->GetLineNum(),
         std::string("<") + e->Name() + "> attribute '" + name + "' is not a finite number: '" +
             text + "'");
  return v;
}

// Every number of the standard elements, parsed strictly from the text (urdfdom drops an
// element it cannot parse, or keeps NaN) and checked to be physical.
class StrictNumbers {
 public:
  explicit StrictNumbers(const std::string& source) : source_(source) {}

  /// The whitespace-separated numbers of attribute `name` (exactly `count` of them).
  std::vector<double> list(const tinyxml2::XMLElement* e, const char* name, size_t count, const std::string& where) {
    const char* text = e->Attribute(name);
    std::vector<double> out;
    if (!text) return out;
    const char* p = text;
    while (true) {
      while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
      if (*p == '\0') break;
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v) || (*end != '\0' && *end != ' ' && *end != '\t' && *end != '\n'))
        bad(e, name, text, where, "must be finite numbers");
      out.push_back(v);
      p = end;
    }
    if (out.size() != count) {
      std::ostringstream allowed;
      allowed << "must be " << count << " number" << (count > 1 ? "s" : "");
      bad(e, name, text, where, allowed.str());
    }
    return out;
  }
  double one(const tinyxml2::XMLElement* e, const char* name, const std::string& where, bool required = true) {
    if (!e->Attribute(name)) {
      if (required) bad(e, name, "", where, "is missing");
      return 0.0;
    }
    return list(e, name, 1, where)[0];
  }
  [[noreturn]] void bad(const tinyxml2::XMLElement* e, const char* name, const char* value, const std::string& where,
                        const std::string& allowed) {
    fail(source_, e->GetLineNum(),
         where + " <" + e->Name() + " " + name + "=\"" + value + "\">: " + name + " " + allowed);
  }
  void origin(const tinyxml2::XMLElement* parent, const std::string& where) {
    if (const auto* o = parent->FirstChildElement("origin")) {
      list(o, "xyz", 3, where);
      list(o, "rpy", 3, where);
    }
  }

  void link(const tinyxml2::XMLElement* l) {
    const std::string where = std::string("link '") + (l->Attribute("name") ? l->Attribute("name") : "?") + "'";
    if (const auto* in = l->FirstChildElement("inertial")) {
      origin(in, where);
      const auto* m = in->FirstChildElement("mass");
      if (!m) fail(source_, in->GetLineNum(), where + " <inertial> has no <mass>");
      const double mass = one(m, "value", where);
      if (!(mass > 0.0)) bad(m, "value", m->Attribute("value"), where, "must be > 0 (kg)");
      const auto* i = in->FirstChildElement("inertia");
      if (!i) fail(source_, in->GetLineNum(), where + " <inertial> has no <inertia>");
      Eigen::Matrix3d I;
      const char* names[] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
      double v[6];
      for (int k = 0; k < 6; ++k) v[k] = one(i, names[k], where);
      I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
      // Physical: positive definite, and each principal moment at most the sum of the others.
      const Eigen::Vector3d p = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
      const double tol = 1e-9 * std::max(p.cwiseAbs().maxCoeff(), 1e-12);
      if (!(p.minCoeff() > 0.0) || p[2] > p[0] + p[1] + tol) {
        std::ostringstream os;
        os << where << " <inertia ixx=\"" << v[0] << "\" iyy=\"" << v[3] << "\" izz=\"" << v[5]
           << "\" ...>: not a physical inertia (principal moments " << p.transpose()
           << " kg m^2 must be > 0 and each at most the sum of the others)";
        fail(source_, i->GetLineNum(), os.str());
      }
    }
    for (const char* tag : {"visual", "collision"})
      for (const auto* c = l->FirstChildElement(tag); c; c = c->NextSiblingElement(tag)) {
        origin(c, where);
        const auto* g = c->FirstChildElement("geometry");
        if (!g) continue;
        auto positive = [&](const tinyxml2::XMLElement* e, const char* name, size_t n) {
          for (double x : list(e, name, n, where))
            if (!(x > 0.0)) bad(e, name, e->Attribute(name), where, "must be > 0 (m)");
        };
        if (const auto* b = g->FirstChildElement("box")) positive(b, "size", 3);
        if (const auto* y = g->FirstChildElement("cylinder")) {
          positive(y, "radius", 1);
          positive(y, "length", 1);
        }
        if (const auto* sph = g->FirstChildElement("sphere")) positive(sph, "radius", 1);
      }
  }

  void joint(const tinyxml2::XMLElement* j) {
    const std::string where = std::string("joint '") + (j->Attribute("name") ? j->Attribute("name") : "?") + "'";
    origin(j, where);
    if (const auto* a = j->FirstChildElement("axis")) {
      const std::vector<double> v = list(a, "xyz", 3, where);
      if (v.size() == 3 && std::hypot(v[0], v[1], v[2]) < 1e-12)
        bad(a, "xyz", a->Attribute("xyz"), where, "must not be the zero vector");
    }
    if (const auto* lim = j->FirstChildElement("limit")) {
      const bool has_range = lim->Attribute("lower") || lim->Attribute("upper");
      const double lo = one(lim, "lower", where, false), hi = one(lim, "upper", where, false);
      if (has_range && lo > hi) {
        std::ostringstream os;
        os << where << " <limit lower=\"" << lo << "\" upper=\"" << hi << "\">: lower must be <= upper";
        fail(source_, lim->GetLineNum(), os.str());
      }
      for (const char* name : {"effort", "velocity"})
        if (lim->Attribute(name) && !(one(lim, name, where) >= 0.0))
          bad(lim, name, lim->Attribute(name), where, "must be >= 0");
    }
  }

 private:
  const std::string& source_;
};

XmlFacts scan_xml(const std::string& xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    fail(source, doc.ErrorLineNum(), std::string("malformed XML: ") + doc.ErrorStr());
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) fail(source, 0, "no <robot> element");

  XmlFacts facts;
  StrictNumbers strict(source);
  for (auto* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    const char* name = e->Attribute("name");
    if (tag == "link") strict.link(e);
    if (tag == "joint") strict.joint(e);
    if (tag == "link" && name) {
      facts.link_line[name] = e->GetLineNum();
    } else if (tag == "joint" && name) {
      facts.joint_line[name] = e->GetLineNum();
      facts.joint_order.emplace_back(name);
    } else if (tag == "spidar_rotor") {
      const char* frame = e->Attribute("frame");
      if (!frame) fail(source, e->GetLineNum(), "<spidar_rotor> needs the attribute 'frame'");
      XmlFacts::RotorParams p;
      p.line = e->GetLineNum();
      p.max_thrust = number_attribute(e, "max_thrust", -1.0, true, source);
      p.time_constant = number_attribute(e, "time_constant", 0.0, false, source);
      p.noise = number_attribute(e, "thrust_noise_std", 0.0, false, source);
      if (p.max_thrust <= 0.0)
        fail(source, p.line, "<spidar_rotor frame=\"" + std::string(frame) +
                                 "\"> max_thrust must be positive, got " + e->Attribute("max_thrust"));
      if (p.time_constant < 0.0 || p.noise < 0.0)
        fail(source, p.line, "<spidar_rotor frame=\"" + std::string(frame) +
                                 "\"> time_constant and thrust_noise_std must be >= 0");
      facts.rotor_params[frame] = p;
    }
  }
  return facts;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                  pose.rotation.z).normalized().toRotationMatrix();
  return X;
}

bool all_finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

// `prefix{N}suffix` -> N, or -1.
int numbered(const std::string& name, const std::regex& pattern) {
  std::smatch m;
  return std::regex_match(name, m, pattern) ? std::stoi(m[1].str()) : -1;
}

}  // namespace

int RobotDescription::link_index(const std::string& n) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return -1;
}

int RobotDescription::joint_index(const std::string& n) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return -1;
}

RobotDescription load_urdf_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileNotFound(path + ": URDF file not found or not readable");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_urdf_string(buffer.str(), path);
}

RobotDescription parse_urdf_string(const std::string& xml, const std::string& source) {
  const XmlFacts facts = scan_xml(xml, source);

  // Standard elements through urdfdom, its complaints captured for the message.
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr urdf_model;
  try {
    urdf_model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.messages += e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!urdf_model) fail(source, 0, "not a valid URDF: " + handler.messages);

  auto link_line = [&](const std::string& n) {
    auto it = facts.link_line.find(n);
    return it == facts.link_line.end() ? 0 : it->second;
  };
  auto joint_line = [&](const std::string& n) {
    auto it = facts.joint_line.find(n);
    return it == facts.joint_line.end() ? 0 : it->second;
  };
  std::map<std::string, int> doc_rank;
  for (size_t i = 0; i < facts.joint_order.size(); ++i) doc_rank[facts.joint_order[i]] = int(i);

  RobotDescription d;
  d.source = source;
  d.name = urdf_model->getName();

  // Depth-first from the root, children in document order of their joints: parents first.
  struct Pending {
    urdf::LinkConstSharedPtr link;
    int parent_joint;
  };
  std::vector<Pending> stack{{urdf_model->getRoot(), -1}};
  while (!stack.empty()) {
    Pending item = stack.back();
    stack.pop_back();
    const urdf::Link& ul = *item.link;
    LinkDescription link;
    link.name = ul.name;
    link.parent_joint = item.parent_joint;
    link.line = link_line(ul.name);
    if (ul.inertial) {
      const urdf::Inertial& in = *ul.inertial;
      const Eigen::Isometry3d X = to_isometry(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      link.inertial.mass = in.mass;
      link.inertial.com = X.translation();
      link.inertial.inertia = X.linear() * I * X.linear().transpose();
      if (!std::isfinite(in.mass) || in.mass < 0.0 || !I.allFinite() || !all_finite(X))
        fail(source, link.line, "link '" + ul.name + "': <inertial> has a negative or non-finite value");
    }
    // Primitives of <collision> and <visual> elements (meshes are skipped: feet and rods
    // are primitives, and the downwash model needs only the primitives' outlines).
    auto read_shapes = [&](const auto& elements, const char* tag, std::vector<CollisionShape>& out) {
      for (const auto& c : elements) {
        if (!c || !c->geometry) continue;
        CollisionShape s;
        s.X_LS = to_isometry(c->origin);
        switch (c->geometry->type) {
          case urdf::Geometry::SPHERE:
            s.type = CollisionShape::Type::Sphere;
            s.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
            break;
          case urdf::Geometry::CYLINDER: {
            const auto& g = static_cast<const urdf::Cylinder&>(*c->geometry);
            s.type = CollisionShape::Type::Cylinder;
            s.radius = g.radius;
            s.length = g.length;
            break;
          }
          case urdf::Geometry::BOX: {
            const auto& g = static_cast<const urdf::Box&>(*c->geometry);
            s.type = CollisionShape::Type::Box;
            s.size << g.dim.x, g.dim.y, g.dim.z;
            break;
          }
          default:
            continue;
        }
        if (s.radius < 0.0 || s.length < 0.0 || (s.size.array() < 0.0).any() || !all_finite(s.X_LS))
          fail(source, link.line, "link '" + ul.name + "': <" + tag + "> has a negative or non-finite size");
        out.push_back(s);
      }
    };
    read_shapes(ul.collision_array, "collision", link.collisions);
    read_shapes(ul.visual_array, "visual", link.visuals);
    // Colours of the visuals (the ones read above, in order: meshes were skipped).
    size_t shown = 0;
    for (const auto& v : ul.visual_array) {
      if (!v || !v->geometry || shown >= link.visuals.size()) continue;
      const auto type = v->geometry->type;
      if (type != urdf::Geometry::SPHERE && type != urdf::Geometry::CYLINDER && type != urdf::Geometry::BOX) continue;
      urdf::MaterialSharedPtr m = v->material;
      if ((!m || m->color.a == 0.0f) && !v->material_name.empty()) m = urdf_model->getMaterial(v->material_name);
      if (m) link.visuals[shown].rgba << m->color.r, m->color.g, m->color.b, m->color.a;
      ++shown;
    }
    const int link_index = static_cast<int>(d.links.size());
    if (item.parent_joint >= 0) d.joints[item.parent_joint].child_link = link_index;
    d.links.push_back(link);

    // Children: push in reverse document order so that the first is visited first.
    std::vector<urdf::JointSharedPtr> child_joints(ul.child_joints.begin(), ul.child_joints.end());
    std::sort(child_joints.begin(), child_joints.end(),
              [&](const auto& a, const auto& b) { return doc_rank[a->name] > doc_rank[b->name]; });
    for (const auto& uj : child_joints) {
      JointDescription j;
      j.name = uj->name;
      j.line = joint_line(uj->name);
      j.parent_link = link_index;
      j.X_PJ = to_isometry(uj->parent_to_joint_origin_transform);
      if (!all_finite(j.X_PJ)) fail(source, j.line, "joint '" + j.name + "': non-finite <origin>");
      switch (uj->type) {
        case urdf::Joint::FIXED:
          j.type = JointType::Fixed;
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: {
          j.type = JointType::Revolute;
          Eigen::Vector3d axis(uj->axis.x, uj->axis.y, uj->axis.z);
          if (!axis.allFinite() || axis.norm() < 1e-9)
            fail(source, j.line, "joint '" + j.name + "': <axis> must be a non-zero vector");
          j.axis = axis.normalized();
          const bool limited = uj->type == urdf::Joint::REVOLUTE && uj->limits;
          j.lower = limited ? uj->limits->lower : -M_PI * 1e3;
          j.upper = limited ? uj->limits->upper : M_PI * 1e3;
          j.effort = uj->limits ? uj->limits->effort : 0.0;
          j.velocity = uj->limits ? uj->limits->velocity : 0.0;
          if (!(j.effort > 0.0) || !(j.velocity > 0.0))
            fail(source, j.line, "joint '" + j.name +
                                     "': <limit> needs positive effort and velocity (servo limits)");
          if (!(j.lower <= j.upper))
            fail(source, j.line, "joint '" + j.name + "': <limit> lower > upper");
          break;
        }
        default:
          fail(source, j.line, "joint '" + j.name +
                                   "': only revolute, continuous and fixed joints are supported");
      }
      const int joint_index = static_cast<int>(d.joints.size());
      d.joints.push_back(j);
      stack.push_back({urdf_model->getLink(uj->child_link_name), joint_index});
    }
  }

  // Roles by name (urdf/README.md): gimbal{i}_roll, gimbal{i}_pitch; any other movable
  // joint is a leg joint, in document order.
  const std::regex roll_re("gimbal([0-9]+)_roll"), pitch_re("gimbal([0-9]+)_pitch");
  const std::regex thrust_re("thrust([0-9]+)"), foot_re("foot([0-9]+)");
  std::map<int, int> roll_of, pitch_of;  // rotor number -> joint index
  for (size_t i = 0; i < d.joints.size(); ++i) {
    JointDescription& j = d.joints[i];
    if (j.type == JointType::Fixed) continue;
    if (int n = numbered(j.name, roll_re); n >= 0) {
      j.role = JointRole::GimbalRoll;
      roll_of[n] = int(i);
    } else if (int n = numbered(j.name, pitch_re); n >= 0) {
      j.role = JointRole::GimbalPitch;
      pitch_of[n] = int(i);
    } else {
      j.role = JointRole::Leg;
    }
  }
  for (const std::string& name : facts.joint_order) {
    const int i = d.joint_index(name);
    if (i >= 0 && d.joints[i].role == JointRole::Leg) d.leg_joints.push_back(i);
  }

  // Rotor modules: link L_i -> gimbal{i}_roll -> roll module -> gimbal{i}_pitch -> thrust{i}.
  for (const auto& [n, roll] : roll_of) {
    const std::string id = std::to_string(n);
    const JointDescription& r = d.joints[roll];
    auto p = pitch_of.find(n);
    if (p == pitch_of.end())
      fail(source, r.line, "rotor module " + id + ": joint 'gimbal" + id +
                               "_roll' has no matching joint 'gimbal" + id + "_pitch'");
    const JointDescription& pj = d.joints[p->second];
    if (pj.parent_link != r.child_link)
      fail(source, pj.line, "rotor module " + id + ": 'gimbal" + id +
                                "_pitch' must be the child of the link moved by 'gimbal" + id + "_roll'");
    if (numbered(d.links[pj.child_link].name, thrust_re) != n)
      fail(source, pj.line, "rotor module " + id + ": the child link of 'gimbal" + id +
                                "_pitch' must be named 'thrust" + id + "', found '" +
                                d.links[pj.child_link].name + "'");
    RotorDescription rotor;
    rotor.number = n;
    rotor.link = r.parent_link;
    rotor.roll_joint = roll;
    rotor.pitch_joint = p->second;
    rotor.thrust_link = pj.child_link;
    auto params = facts.rotor_params.find("thrust" + id);
    if (params == facts.rotor_params.end())
      fail(source, link_line("thrust" + id), "rotor module " + id +
                                                 ": missing <spidar_rotor frame=\"thrust" + id +
                                                 "\" max_thrust=\"...\"/>");
    rotor.max_thrust = params->second.max_thrust;
    rotor.time_constant = params->second.time_constant;
    rotor.thrust_noise_std = params->second.noise;
    d.rotors.push_back(rotor);
  }
  for (const auto& [n, pitch] : pitch_of)
    if (!roll_of.count(n))
      fail(source, d.joints[pitch].line, "rotor module " + std::to_string(n) + ": joint '" +
                                             d.joints[pitch].name + "' has no matching gimbal roll joint");
  for (const auto& [frame, params] : facts.rotor_params)
    if (numbered(frame, thrust_re) < 0 || !roll_of.count(numbered(frame, thrust_re)))
      fail(source, params.line, "<spidar_rotor frame=\"" + frame + "\"> names no rotor module");

  // Feet: links foot{k} with a sphere collision.
  std::map<int, FootDescription> feet;
  for (size_t i = 0; i < d.links.size(); ++i) {
    const int n = numbered(d.links[i].name, foot_re);
    if (n < 0) continue;
    const CollisionShape* sphere = nullptr;
    for (const auto& c : d.links[i].collisions)
      if (c.type == CollisionShape::Type::Sphere) sphere = &c;
    if (!sphere)
      fail(source, d.links[i].line, "foot link '" + d.links[i].name + "' needs a <collision> sphere");
    FootDescription f;
    f.number = n;
    f.link = int(i);
    f.center = sphere->X_LS.translation();
    f.radius = sphere->radius;
    feet[n] = f;
  }
  for (auto& [n, f] : feet) d.feet.push_back(f);

  if (d.leg_joints.empty()) fail(source, 0, "no leg joints (revolute joints other than gimbals)");
  if (d.rotors.empty()) fail(source, 0, "no rotor modules (gimbal{i}_roll / gimbal{i}_pitch / thrust{i})");
  return d;
}

}  // namespace spidar
