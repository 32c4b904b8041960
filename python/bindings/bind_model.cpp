// Bindings of model/: RobotModel (immutable, from a URDF), RobotState, ModelData.
// Python conventions: quaternions [x, y, z, w]; per-item vectors as rows, e.g.
// rotor positions have shape (N_r, 3).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>

#include "bindings.hpp"
#include "conversions.hpp"
#include "spidar/model/robot_model.hpp"

namespace py = pybind11;

namespace spidar::python {

namespace {
// A state's vector keeps its size: a wrong one is refused when it is set, not later.
void assign_sized(Eigen::VectorXd& to, const Eigen::VectorXd& v, const char* field, const char* size_name) {
  if (to.size() != 0 && v.size() != to.size()) {
    std::ostringstream os;
    os << "RobotState." << field << " has " << to.size() << " entries (" << size_name << "), got " << v.size();
    throw ModelError(os.str());
  }
  to = v;
}
}  // namespace
namespace {

Eigen::Matrix4d homogeneous(const Eigen::Isometry3d& X) { return X.matrix(); }

}  // namespace

void bind_model(py::module_& m) {
  m.attr("GRAVITY") = kGravity;

  py::class_<RobotState>(m, "RobotState",
                         "Configuration: base pose in the world plus all joint angles.\n\n"
                         "base_position (3,) in W; base_orientation (4,) quaternion [x, y, z, w] of B in W;\n"
                         "q (N_J,) leg joints in URDF order; phi, theta (N_r,) vectoring roll/pitch by rotor.")
      .def(py::init([](const Eigen::VectorXd& base_position, const Eigen::VectorXd& base_orientation,
                       const Eigen::VectorXd& q, const Eigen::VectorXd& phi, const Eigen::VectorXd& theta) {
             RobotState s;
             s.p_WB = vector3(base_position, "base_position");
             s.R_WB = quaternion_xyzw(base_orientation, "base_orientation");
             s.q = q;
             s.phi = phi;
             s.theta = theta;
             return s;
           }),
           py::arg("base_position"), py::arg("base_orientation"), py::arg("q"), py::arg("phi"),
           py::arg("theta"))
      .def_property(
          "base_position", [](const RobotState& s) { return Eigen::Vector3d(s.p_WB); },
          [](RobotState& s, const Eigen::VectorXd& v) { s.p_WB = vector3(v, "base_position"); },
          "(3,) base origin in W [m]")
      .def_property(
          "base_orientation", [](const RobotState& s) { return to_xyzw(s.R_WB); },
          [](RobotState& s, const Eigen::VectorXd& v) { s.R_WB = quaternion_xyzw(v, "base_orientation"); },
          "(4,) quaternion [x, y, z, w] of B in W")
      // Writable views (state.q[1] = -0.3 changes the state), assignable as a whole too, at
      // the size the state has (a state from model.neutral_state() has the model's sizes).
      .def_property(
          "q", [](RobotState& s) -> Eigen::VectorXd& { return s.q; },
          [](RobotState& s, const Eigen::VectorXd& v) { assign_sized(s.q, v, "q", "N_J"); },
          py::return_value_policy::reference_internal, "(N_J,) leg joint angles [rad], URDF order")
      .def_property(
          "phi", [](RobotState& s) -> Eigen::VectorXd& { return s.phi; },
          [](RobotState& s, const Eigen::VectorXd& v) { assign_sized(s.phi, v, "phi", "N_r"); },
          py::return_value_policy::reference_internal, "(N_r,) vectoring roll angles [rad]")
      .def_property(
          "theta", [](RobotState& s) -> Eigen::VectorXd& { return s.theta; },
          [](RobotState& s, const Eigen::VectorXd& v) { assign_sized(s.theta, v, "theta", "N_r"); },
          py::return_value_policy::reference_internal, "(N_r,) vectoring pitch angles [rad]")
      .def("copy", [](const RobotState& s) { return RobotState(s); })
      .def("__copy__", [](const RobotState& s) { return RobotState(s); })
      .def("__deepcopy__", [](const RobotState& s, py::dict) { return RobotState(s); }, py::arg("memo"))
      .def(py::pickle(
          [](const RobotState& s) {
            return py::make_tuple(Eigen::Vector3d(s.p_WB), to_xyzw(s.R_WB), s.q, s.phi, s.theta);
          },
          [](const py::tuple& t) {
            if (t.size() != 5) throw ModelError("RobotState: a pickled state has 5 fields");
            RobotState s;
            s.p_WB = vector3(t[0].cast<Eigen::VectorXd>(), "base_position");
            s.R_WB = quaternion_xyzw(t[1].cast<Eigen::VectorXd>(), "base_orientation");
            s.q = t[2].cast<Eigen::VectorXd>();
            s.phi = t[3].cast<Eigen::VectorXd>();
            s.theta = t[4].cast<Eigen::VectorXd>();
            return s;
          }))
      .def("__repr__", [](const RobotState& s) {
        std::ostringstream os;
        os.precision(4);
        os << "RobotState(base_position=[" << s.p_WB.transpose() << "], N_J=" << s.q.size() << ", N_r=" << s.phi.size()
           << ")";
        return os.str();
      });

  py::class_<ModelData>(m, "ModelData",
                        "Model quantities for one state (RobotModel.compute). Arrays are copies;\n"
                        "everything is in CoG-frame axes (= baselink axes) unless the name ends in _world.")
      .def("__repr__", [](const ModelData& d) {
        std::ostringstream os;
        os.precision(4);
        os << "ModelData(cog_world=[" << d.p_WC.transpose() << "])";
        return os.str();
      })
      .def_property_readonly("cog_world", [](const ModelData& d) { return Eigen::Vector3d(d.p_WC); },
                             "(3,) whole-body CoG in W [m]")
      .def_property_readonly("cog_base", [](const ModelData& d) { return Eigen::Vector3d(d.p_BC); },
                             "(3,) CoG in the baselink frame [m]")
      .def_property_readonly("rotation_world_base", [](const ModelData& d) { return Eigen::Matrix3d(d.R_WB); },
                             "(3, 3) R_WB = R_WC")
      .def_property_readonly("inertia", [](const ModelData& d) { return Eigen::Matrix3d(d.inertia); },
                             "(3, 3) I_Sigma about the CoG, CoG axes [kg m^2]")
      .def_property_readonly("gravity", [](const ModelData& d) { return Eigen::Vector3d(d.gravity); },
                             "(3,) gravity vector in CoG axes [m/s^2]")
      .def_property_readonly("rotor_position", [](const ModelData& d) { return rows(d.rotor_position); },
                             "(N_r, 3) p_i: rotor frame origins from the CoG")
      .def_property_readonly("thrust_direction", [](const ModelData& d) { return rows(d.thrust_direction); },
                             "(N_r, 3) u_i: unit thrust directions (eq 2)")
      .def_property_readonly("rotation_cog_link", [](const ModelData& d) { return d.R_CL; },
                             "list of N_r (3, 3): R_CL_i, link frame L_i of each rotor in CoG axes")
      .def_property_readonly("Q", [](const ModelData& d) { return Eigen::MatrixXd(d.Q); },
                             "(6, N_r) wrench map of eq 4: [u_i; p_i x u_i]")
      .def_property_readonly("Q_link", [](const ModelData& d) { return Eigen::MatrixXd(d.Q_link); },
                             "(6, 3 N_r) blocks Q_i of eq 17: [E; [p_i x]] R_CL_i")
      .def_property_readonly("contact_position", [](const ModelData& d) { return rows(d.contact_position); },
                             "(N_c, 3) foot contact points (sphere bottoms) from the CoG")
      .def_property_readonly("contact_position_world", [](const ModelData& d) { return rows(d.contact_position_W); },
                             "(N_c, 3) foot contact points in W")
      .def_property_readonly("segment_com", [](const ModelData& d) { return rows(d.segment_com); },
                             "(N_s, 3) segment CoGs from the whole-body CoG")
      .def_property_readonly("J_contact", [](const ModelData& d) { return d.J_contact; },
                             "(3 N_c, N_J) translational Jacobians of the contact points w.r.t. q")
      .def_property_readonly("J_rotor", [](const ModelData& d) { return d.J_rotor; },
                             "(3 N_r, N_J) translational Jacobians of the rotor points p_i w.r.t. q")
      .def_property_readonly("J_segment", [](const ModelData& d) { return d.J_segment; },
                             "(3 N_s, N_J) translational Jacobians of the segment CoGs w.r.t. q")
      .def_property_readonly("J_cog", [](const ModelData& d) { return d.J_cog; },
                             "(3, N_J) Jacobian of the whole-body CoG w.r.t. q (base fixed)")
      .def_property_readonly("gravity_torque", [](const ModelData& d) { return d.gravity_torque; },
                             "(N_J,) sum_s J_si^T m_si g (last term of eq 10)")
      .def("link_pose_world", [](const ModelData& d, int link) { return homogeneous(d.X_WL(link)); },
           py::arg("link"), "(4, 4) pose of link index `link` in W (see RobotModel.link_names)")
      .def("link_pose_base", [](const ModelData& d, int link) { return homogeneous(d.X_BL.at(link)); },
           py::arg("link"), "(4, 4) pose of link index `link` in B");

  // The description as parsed (read-only): what the viewer and the environments read instead of
  // parsing the URDF again.
  py::class_<CollisionShape>(m, "Shape", "A primitive of a link's <visual> or <collision> element.")
      .def_property_readonly("type", [](const CollisionShape& s) {
        return s.type == CollisionShape::Type::Box ? "box" : s.type == CollisionShape::Type::Cylinder ? "cylinder"
                                                                                                       : "sphere";
      }, "'box', 'cylinder' (along its z) or 'sphere'")
      .def_property_readonly("size", [](const CollisionShape& s) -> py::tuple {
        if (s.type == CollisionShape::Type::Box) return py::make_tuple(s.size.x(), s.size.y(), s.size.z());
        if (s.type == CollisionShape::Type::Cylinder) return py::make_tuple(s.radius, s.length);
        return py::make_tuple(s.radius);
      }, "box: the 3 edge lengths; cylinder: (radius, length); sphere: (radius,) [m]")
      .def_property_readonly("pose", [](const CollisionShape& s) { return homogeneous(s.X_LS); },
                             "(4, 4) pose in the link frame")
      .def_property_readonly("rgba", [](const CollisionShape& s) { return Eigen::Vector4d(s.rgba); },
                             "(4,) colour of a visual (its material's)");
  py::class_<LinkDescription>(m, "LinkDescription", "A link of the description (links are parent before child).")
      .def_readonly("name", &LinkDescription::name)
      .def_readonly("parent_joint", &LinkDescription::parent_joint, "index into joints (-1 for the root)")
      .def_readonly("visuals", &LinkDescription::visuals, "list of Shape")
      .def_readonly("collisions", &LinkDescription::collisions, "list of Shape");
  py::class_<JointDescription>(m, "JointDescription", "A joint of the description.")
      .def_readonly("name", &JointDescription::name)
      .def_property_readonly("fixed", [](const JointDescription& j) { return j.type == JointType::Fixed; })
      .def_readonly("parent_link", &JointDescription::parent_link)
      .def_readonly("child_link", &JointDescription::child_link)
      .def_property_readonly("origin", [](const JointDescription& j) { return homogeneous(j.X_PJ); },
                             "(4, 4) joint frame in the parent link")
      .def_readonly("lower", &JointDescription::lower, "[rad]")
      .def_readonly("upper", &JointDescription::upper, "[rad]")
      .def_readonly("effort", &JointDescription::effort, "[N m]")
      .def_readonly("velocity", &JointDescription::velocity, "[rad/s]");
  py::class_<RotorDescription>(m, "RotorDescription", "A rotor module of the description.")
      .def_readonly("number", &RotorDescription::number, "i of thrust{i}")
      .def_readonly("link", &RotorDescription::link)
      .def_readonly("roll_joint", &RotorDescription::roll_joint, "index into joints")
      .def_readonly("pitch_joint", &RotorDescription::pitch_joint, "index into joints")
      .def_readonly("thrust_link", &RotorDescription::thrust_link);
  py::class_<RobotDescription>(m, "RobotDescription", "What the URDF says, parsed once (read-only).")
      .def_readonly("source", &RobotDescription::source)
      .def_readonly("name", &RobotDescription::name)
      .def_readonly("links", &RobotDescription::links, "list of LinkDescription, parent before child")
      .def_readonly("joints", &RobotDescription::joints, "list of JointDescription")
      .def_readonly("rotors", &RobotDescription::rotors, "list of RotorDescription, by rotor number");

  py::class_<RobotModel>(m, "RobotModel",
                         "The multibody model of SPIDAR-family robots, built once from a URDF.\n\n"
                         "Immutable; `compute(state)` returns a ModelData. See urdf/README.md for the\n"
                         "naming convention (leg joints, gimbal{i}_roll/pitch, thrust{i}, foot{k}).")
      .def("__repr__", [](const RobotModel& r) {
        std::ostringstream os;
        os.precision(5);
        os << "RobotModel('" << r.description().name << "' from " << r.description().source << ": " << r.total_mass()
           << " kg, " << r.num_joints() << " joints, " << r.num_rotors() << " rotors, " << r.num_feet() << " feet)";
        return os.str();
      })
      .def(py::init([](const std::string& urdf_path) { return RobotModel::from_urdf_file(urdf_path); }),
           py::arg("urdf_path"), "Load a URDF file. Raises FileNotFoundError or spidar.ModelError.")
      .def_static("from_string",
                  [](const std::string& xml, const std::string& source) {
                    return RobotModel(parse_urdf_string(xml, source));
                  },
                  py::arg("xml"), py::arg("source") = "<string>", "Build from URDF text.")
      .def_property_readonly("description", &RobotModel::description, py::return_value_policy::reference_internal,
                             "the RobotDescription the model was built from (read-only)")
      .def_property_readonly("source", [](const RobotModel& r) { return r.description().source; })
      .def_property_readonly("name", [](const RobotModel& r) { return r.description().name; })
      .def_property_readonly("num_joints", &RobotModel::num_joints, "N_J, leg joints")
      .def_property_readonly("num_rotors", &RobotModel::num_rotors, "N_r, rotor modules")
      .def_property_readonly("num_feet", &RobotModel::num_feet, "N_c, feet")
      .def_property_readonly("num_segments", &RobotModel::num_segments, "N_s, links with mass")
      .def_property_readonly("total_mass", &RobotModel::total_mass, "m_Sigma [kg]")
      .def_property_readonly("joint_names", &RobotModel::joint_names, "leg joints in q order")
      .def_property_readonly("rotor_names", &RobotModel::rotor_names, "thrust frames in rotor order")
      .def_property_readonly("foot_names", &RobotModel::foot_names)
      .def_property_readonly("segment_names", &RobotModel::segment_names)
      .def_property_readonly("segment_mass", &RobotModel::segment_mass, "(N_s,) [kg]")
      .def_property_readonly("link_names", [](const RobotModel& r) {
        std::vector<std::string> names;
        for (const auto& l : r.description().links) names.push_back(l.name);
        return names;
      }, "all links, parent before child (indices of ModelData.link_pose_*)")
      .def_property_readonly("inner_rotors", &RobotModel::inner_rotors,
                             "0-based rotors on the first link of each leg (eqs 27-28)")
      .def_property_readonly("joint_lower", &RobotModel::joint_lower, "(N_J,) [rad]")
      .def_property_readonly("joint_upper", &RobotModel::joint_upper, "(N_J,) [rad]")
      .def_property_readonly("joint_max_torque", &RobotModel::joint_max_torque, "(N_J,) [Nm]")
      .def_property_readonly("joint_max_velocity", &RobotModel::joint_max_velocity, "(N_J,) [rad/s]")
      .def_property_readonly("max_thrust", &RobotModel::max_thrust, "(N_r,) lambda_bar [N]")
      .def("neutral_state", &RobotModel::neutral_state, "Base at the origin, all angles zero.")
      .def("compute",
           [](const RobotModel& r, const RobotState& s) {
             ModelData d(r);
             update(r, s, d);
             return d;
           },
           py::arg("state"), "FK, CoG, inertia, Q, Jacobians for `state`. Raises ModelError on bad sizes/NaN.")
      .def("standing_joint_angles",
           [](const RobotModel& r, double inner_pitch, double outer_pitch) {
             return standing_joint_angles(r, inner_pitch, outer_pitch);
           },
           py::arg("inner_pitch") = -0.3, py::arg("outer_pitch") = 1.5,
           "Joint angles (N_J,) of a standing pose: inner_pitch on the first link of every leg,\n"
           "outer_pitch on the others, yaw 0 (the paper's standing pose, Sec. V-B).")
      .def("static_joint_torques",
           [](const RobotModel& r, const ModelData& d, const RowMatrix& rotor_forces, const RowMatrix& contact_forces) {
             return static_joint_torques(d, columns(rotor_forces, r.num_rotors(), "rotor_forces"),
                                         columns(contact_forces, r.num_feet(), "contact_forces"));
           },
           py::arg("data"), py::arg("rotor_forces"), py::arg("contact_forces"),
           "Eq 18: joint torques (N_J,) holding the pose for rotor forces (N_r, 3) and contact\n"
           "forces (N_c, 3), both in CoG axes.")
      .def("joint_inertia_matrix",
           [](const RobotModel& r, const ModelData& d) {
             Eigen::MatrixXd M;
             joint_inertia_matrix(r, d, M);
             return M;
           },
           py::arg("data"),
           "(N_J, N_J) joint-space inertia of the leg joints with the base held fixed, at the\n"
           "state of `data` [kg m^2]: M qdd is the torque a joint acceleration needs beyond eq 18.")
      .def("link_point_jacobian",
           [](const RobotModel& r, const ModelData& d, const std::string& link, const Eigen::Vector3d& point) {
             const int index = r.description().link_index(link);
             if (index < 0) throw ModelError("link_point_jacobian: no link '" + link + "' in " + r.description().source);
             Eigen::MatrixXd J;
             link_point_jacobian(r, d, index, point, J);
             return J;
           },
           py::arg("data"), py::arg("link"), py::arg("point") = Eigen::Vector3d::Zero(),
           "(3, N_J) translational Jacobian, CoG-frame axes, of `point` fixed on `link` (link frame).")
      .def("centroidal_momentum_matrix",
           [](const RobotModel& r, const ModelData& d) {
             Eigen::MatrixXd A;
             centroidal_momentum_matrix(r, d, A);
             return A;
           },
           py::arg("data"),
           "(6, N_J) A_G, CoG-frame axes: [m v_CoG; L_CoG] = A_G qdot with the base held still.");
}

}  // namespace spidar::python
