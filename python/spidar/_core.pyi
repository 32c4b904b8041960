"""
SPIDAR testbed core: model, allocation, control, gait and Bullet simulation (C++).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['ActiveSetReuse', 'AllocationConfig', 'AllocationMode', 'AllocationResult', 'AllocationSolver', 'AllocationStatus', 'Allocator', 'AngleHold', 'CentroidalGains', 'CentroidalTarget', 'ClosedLoop', 'ClosedLoopGains', 'ClosedLoopTarget', 'Control', 'ControlTick', 'DynamixelServo', 'EnvAction', 'EnvBatch', 'EnvRandomization', 'EnvSettings', 'EnvTask', 'EstimatorConfig', 'ExternalWrench', 'FlyTo', 'FootContacts', 'GRAVITY', 'GaitConfig', 'Hover', 'JointDescription', 'Land', 'LegLift', 'LinkDescription', 'LoopBusyError', 'ModelData', 'ModelError', 'Phase', 'RobotDescription', 'RobotModel', 'RobotState', 'RotorDescription', 'RotorMotor', 'Scenario', 'SensorReadings', 'ServoGains', 'Shape', 'Simulation', 'SimulationConfig', 'SimulationError', 'SimulationState', 'Stand', 'Takeoff', 'TaskEnv', 'Terrain', 'TerrainBox', 'TerrainHeightfield', 'TerrainMap', 'TerrainRough', 'TerrainSample', 'TerrainSlope', 'TerrainStairs', 'TerrainSteppingStones', 'Transform', 'VectoringTolerance', 'Walk', 'Yaw', 'base_height_on_ground', 'base_height_on_terrain', 'force_from_vectoring', 'gravity_compensation_wrench', 'ground_effect_ratio', 'log_signals', 'run_scenario', 'standing_pose', 'terrestrial_allocation_config', 'terrestrial_torque_bound', 'torso_altitude_force', 'validate_mission', 'vectoring_from_force']
class ModelError(ValueError):
    pass
class LoopBusyError(RuntimeError):
    pass
class RobotState:
    """
    Configuration: base pose in the world plus all joint angles.
    
    base_position (3,) in W; base_orientation (4,) quaternion [x, y, z, w] of B in W;
    q (N_J,) leg joints in URDF order; phi, theta (N_r,) vectoring roll/pitch by rotor.
    """
    def __copy__(self) -> RobotState:
        ...
    def __deepcopy__(self, memo: dict) -> RobotState:
        ...
    def __getstate__(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        ...
    def __init__(self, base_position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], base_orientation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], phi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def copy(self) -> RobotState:
        ...
    @property
    def base_orientation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        (4,) quaternion [x, y, z, w] of B in W
        """
    @base_orientation.setter
    def base_orientation(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def base_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) base origin in W [m]
        """
    @base_position.setter
    def base_position(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def phi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring roll angles [rad]
        """
    @phi.setter
    def phi(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) leg joint angles [rad], URDF order
        """
    @q.setter
    def q(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring pitch angles [rad]
        """
    @theta.setter
    def theta(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
class ModelData:
    """
    Model quantities for one state (RobotModel.compute). Arrays are copies;
    everything is in CoG-frame axes (= baselink axes) unless the name ends in _world.
    """
    def __repr__(self) -> str:
        ...
    def link_pose_base(self, link: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        (4, 4) pose of link index `link` in B
        """
    def link_pose_world(self, link: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        (4, 4) pose of link index `link` in W (see RobotModel.link_names)
        """
    @property
    def J_cog(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (3, N_J) Jacobian of the whole-body CoG w.r.t. q (base fixed)
        """
    @property
    def J_contact(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (3 N_c, N_J) translational Jacobians of the contact points w.r.t. q
        """
    @property
    def J_rotor(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (3 N_r, N_J) translational Jacobians of the rotor points p_i w.r.t. q
        """
    @property
    def J_segment(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (3 N_s, N_J) translational Jacobians of the segment CoGs w.r.t. q
        """
    @property
    def Q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (6, N_r) wrench map of eq 4: [u_i; p_i x u_i]
        """
    @property
    def Q_link(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (6, 3 N_r) blocks Q_i of eq 17: [E; [p_i x]] R_CL_i
        """
    @property
    def cog_base(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) CoG in the baselink frame [m]
        """
    @property
    def cog_world(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) whole-body CoG in W [m]
        """
    @property
    def contact_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_c, 3) foot contact points (sphere bottoms) from the CoG
        """
    @property
    def contact_position_world(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_c, 3) foot contact points in W
        """
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) gravity vector in CoG axes [m/s^2]
        """
    @property
    def gravity_torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) sum_s J_si^T m_si g (last term of eq 10)
        """
    @property
    def inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        (3, 3) I_Sigma about the CoG, CoG axes [kg m^2]
        """
    @property
    def rotation_cog_link(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]]:
        """
        list of N_r (3, 3): R_CL_i, link frame L_i of each rotor in CoG axes
        """
    @property
    def rotation_world_base(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        (3, 3) R_WB = R_WC
        """
    @property
    def rotor_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_r, 3) p_i: rotor frame origins from the CoG
        """
    @property
    def segment_com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_s, 3) segment CoGs from the whole-body CoG
        """
    @property
    def thrust_direction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_r, 3) u_i: unit thrust directions (eq 2)
        """
class Shape:
    """
    A primitive of a link's <visual> or <collision> element.
    """
    @property
    def pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        (4, 4) pose in the link frame
        """
    @property
    def rgba(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        (4,) colour of a visual (its material's)
        """
    @property
    def size(self) -> tuple:
        """
        box: the 3 edge lengths; cylinder: (radius, length); sphere: (radius,) [m]
        """
    @property
    def type(self) -> str:
        """
        'box', 'cylinder' (along its z) or 'sphere'
        """
class LinkDescription:
    """
    A link of the description (links are parent before child).
    """
    @property
    def collisions(self) -> list[Shape]:
        """
        list of Shape
        """
    @property
    def name(self) -> str:
        ...
    @property
    def parent_joint(self) -> int:
        """
        index into joints (-1 for the root)
        """
    @property
    def visuals(self) -> list[Shape]:
        """
        list of Shape
        """
class JointDescription:
    """
    A joint of the description.
    """
    @property
    def child_link(self) -> int:
        ...
    @property
    def effort(self) -> float:
        """
        [N m]
        """
    @property
    def fixed(self) -> bool:
        ...
    @property
    def lower(self) -> float:
        """
        [rad]
        """
    @property
    def name(self) -> str:
        ...
    @property
    def origin(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        (4, 4) joint frame in the parent link
        """
    @property
    def parent_link(self) -> int:
        ...
    @property
    def upper(self) -> float:
        """
        [rad]
        """
    @property
    def velocity(self) -> float:
        """
        [rad/s]
        """
class RotorDescription:
    """
    A rotor module of the description.
    """
    @property
    def link(self) -> int:
        ...
    @property
    def number(self) -> int:
        """
        i of thrust{i}
        """
    @property
    def pitch_joint(self) -> int:
        """
        index into joints
        """
    @property
    def roll_joint(self) -> int:
        """
        index into joints
        """
    @property
    def thrust_link(self) -> int:
        ...
class RobotDescription:
    """
    What the URDF says, parsed once (read-only).
    """
    @property
    def joints(self) -> list[JointDescription]:
        """
        list of JointDescription
        """
    @property
    def links(self) -> list[LinkDescription]:
        """
        list of LinkDescription, parent before child
        """
    @property
    def name(self) -> str:
        ...
    @property
    def rotors(self) -> list[RotorDescription]:
        """
        list of RotorDescription, by rotor number
        """
    @property
    def source(self) -> str:
        ...
class RobotModel:
    """
    The multibody model of SPIDAR-family robots, built once from a URDF.
    
    Immutable; `compute(state)` returns a ModelData. See urdf/README.md for the
    naming convention (leg joints, gimbal{i}_roll/pitch, thrust{i}, foot{k}).
    """
    @staticmethod
    def from_string(xml: str, source: str = '<string>') -> RobotModel:
        """
        Build from URDF text.
        """
    def __init__(self, urdf_path: str) -> None:
        """
        Load a URDF file. Raises FileNotFoundError or spidar.ModelError.
        """
    def __repr__(self) -> str:
        ...
    def centroidal_momentum_matrix(self, data: ModelData) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (6, N_J) A_G, CoG-frame axes: [m v_CoG; L_CoG] = A_G qdot with the base held still.
        """
    def compute(self, state: RobotState) -> ModelData:
        """
        FK, CoG, inertia, Q, Jacobians for `state`. Raises ModelError on bad sizes/NaN.
        """
    def joint_inertia_matrix(self, data: ModelData) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_J, N_J) joint-space inertia of the leg joints with the base held fixed, at the
        state of `data` [kg m^2]: M qdd is the torque a joint acceleration needs beyond eq 18.
        """
    def link_point_jacobian(self, data: ModelData, link: str, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (3, N_J) translational Jacobian, CoG-frame axes, of `point` fixed on `link` (link frame).
        """
    def neutral_state(self) -> RobotState:
        """
        Base at the origin, all angles zero.
        """
    def standing_joint_angles(self, inner_pitch: typing.SupportsFloat | typing.SupportsIndex = -0.3, outer_pitch: typing.SupportsFloat | typing.SupportsIndex = 1.5) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Joint angles (N_J,) of a standing pose: inner_pitch on the first link of every leg,
        outer_pitch on the others, yaw 0 (the paper's standing pose, Sec. V-B).
        """
    def static_joint_torques(self, data: ModelData, rotor_forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], contact_forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Eq 18: joint torques (N_J,) holding the pose for rotor forces (N_r, 3) and contact
        forces (N_c, 3), both in CoG axes.
        """
    @property
    def description(self) -> RobotDescription:
        """
        the RobotDescription the model was built from (read-only)
        """
    @property
    def foot_names(self) -> list[str]:
        ...
    @property
    def inner_rotors(self) -> list[int]:
        """
        0-based rotors on the first link of each leg (eqs 27-28)
        """
    @property
    def joint_lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) [rad]
        """
    @property
    def joint_max_torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) [Nm]
        """
    @property
    def joint_max_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) [rad/s]
        """
    @property
    def joint_names(self) -> list[str]:
        """
        leg joints in q order
        """
    @property
    def joint_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) [rad]
        """
    @property
    def link_names(self) -> list[str]:
        """
        all links, parent before child (indices of ModelData.link_pose_*)
        """
    @property
    def max_thrust(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) lambda_bar [N]
        """
    @property
    def name(self) -> str:
        ...
    @property
    def num_feet(self) -> int:
        """
        N_c, feet
        """
    @property
    def num_joints(self) -> int:
        """
        N_J, leg joints
        """
    @property
    def num_rotors(self) -> int:
        """
        N_r, rotor modules
        """
    @property
    def num_segments(self) -> int:
        """
        N_s, links with mass
        """
    @property
    def rotor_names(self) -> list[str]:
        """
        thrust frames in rotor order
        """
    @property
    def segment_mass(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_s,) [kg]
        """
    @property
    def segment_names(self) -> list[str]:
        ...
    @property
    def source(self) -> str:
        ...
    @property
    def total_mass(self) -> float:
        """
        m_Sigma [kg]
        """
class TerrainBox:
    """
    A box standing on its bottom face (a step, a platform, a wall): position is the
    centre of its bottom face in W, size its length (x), width (y) and height.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def friction(self) -> float:
        """
        Coulomb friction; >= 0 and finite
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def position(self) -> numpy.ndarray:
        """
        [m] centre of the bottom face in W; finite
        """
    @position.setter
    def position(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def size(self) -> numpy.ndarray:
        """
        [m] length along its x, width along its y, height; > 0 and finite
        """
    @size.setter
    def size(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def yaw(self) -> float:
        """
        [rad] rotation about +z; finite
        """
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat) -> None:
        ...
class TerrainSlope:
    """
    A ramp rising at `angle` along the direction `yaw` from its lower edge (start is
    its middle) over the horizontal run `length`; its far end is a vertical face.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def angle(self) -> float:
        """
        [rad] inclination; in (0, 1.4]
        """
    @angle.setter
    def angle(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def friction(self) -> float:
        """
        Coulomb friction; >= 0 and finite
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def length(self) -> float:
        """
        [m] horizontal run; > 0 and finite
        """
    @length.setter
    def length(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def start(self) -> numpy.ndarray:
        """
        [m] middle of the lower edge in W; finite
        """
    @start.setter
    def start(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def width(self) -> float:
        """
        [m] across the rise; > 0 and finite
        """
    @width.setter
    def width(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def yaw(self) -> float:
        """
        [rad] direction of the rise, about +z; finite
        """
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat) -> None:
        ...
class TerrainStairs:
    """
    `steps` steps of `rise` and `run` rising along `yaw` from start (the middle of
    the first step's front edge, at its foot).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def friction(self) -> float:
        """
        Coulomb friction; >= 0 and finite
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def rise(self) -> float:
        """
        [m] height of each step; > 0 and finite
        """
    @rise.setter
    def rise(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def run(self) -> float:
        """
        [m] depth of each tread; > 0 and finite
        """
    @run.setter
    def run(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def start(self) -> numpy.ndarray:
        """
        [m] middle of the first step's front edge, at its foot, in W; finite
        """
    @start.setter
    def start(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def steps(self) -> int:
        """
        number of steps; in [1, 1000]
        """
    @steps.setter
    def steps(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def width(self) -> float:
        """
        [m] across the rise; > 0 and finite
        """
    @width.setter
    def width(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def yaw(self) -> float:
        """
        [rad] direction of the rise, about +z; finite
        """
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat) -> None:
        ...
class TerrainSteppingStones:
    """
    Square stones of side `stone` on a grid with `gap` between them over a field of length x width
    centred on position; the gaps go down to what lies below (the plane, or nothing).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def friction(self) -> float:
        """
        Coulomb friction; >= 0 and finite
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def gap(self) -> float:
        """
        [m] between neighbouring stones; >= 0 and finite
        """
    @gap.setter
    def gap(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def height(self) -> float:
        """
        [m] of each stone; > 0 and finite
        """
    @height.setter
    def height(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def length(self) -> float:
        """
        [m] extent of the field along its x; > 0 and finite
        """
    @length.setter
    def length(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def position(self) -> numpy.ndarray:
        """
        [m] centre of the field at the stones' foot in W; finite
        """
    @position.setter
    def position(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def stone(self) -> float:
        """
        [m] side of each square stone; > 0 and finite
        """
    @stone.setter
    def stone(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def width(self) -> float:
        """
        [m] extent along its y; > 0 and finite
        """
    @width.setter
    def width(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def yaw(self) -> float:
        """
        [rad] rotation about +z; finite
        """
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat) -> None:
        ...
class TerrainRough:
    """
    Random rough ground: value noise of `wavelength`, its largest deviation from the mean level
    position.z + amplitude exactly `amplitude`, sampled every `resolution` metres; it blends down to
    position.z within `border` of its edges. The same seed gives the same ground.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def amplitude(self) -> float:
        """
        [m] largest deviation from the mean level; > 0 and finite
        """
    @amplitude.setter
    def amplitude(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def border(self) -> float:
        """
        [m] width of the blend to the base level at the edges; >= 0 and finite
        """
    @border.setter
    def border(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def friction(self) -> float:
        """
        Coulomb friction; >= 0 and finite
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def length(self) -> float:
        """
        [m] extent along its x; > 0 and finite
        """
    @length.setter
    def length(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def position(self) -> numpy.ndarray:
        """
        [m] centre of the patch at its base level in W; finite
        """
    @position.setter
    def position(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def resolution(self) -> float:
        """
        [m] spacing of the height grid; > 0 and finite
        """
    @resolution.setter
    def resolution(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        seed of the noise; >= 0
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def wavelength(self) -> float:
        """
        [m] spacing of the noise lattice; > 0 and finite
        """
    @wavelength.setter
    def wavelength(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def width(self) -> float:
        """
        [m] extent along its y; > 0 and finite
        """
    @width.setter
    def width(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def yaw(self) -> float:
        """
        [rad] rotation about +z; finite
        """
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat) -> None:
        ...
class TerrainHeightfield:
    """
    A height grid of rows x cols samples `spacing` apart centred on position: sample (i, j) (row i
    along the grid's y) at position.z + scale * heights[i * cols + j]; two triangles per cell.
    spidar.terrain.heightfield() builds one from a 2-D array or a grayscale image.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def cols(self) -> int:
        """
        samples along the grid's x; >= 2
        """
    @cols.setter
    def cols(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def friction(self) -> float:
        """
        Coulomb friction; >= 0 and finite
        """
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def heights(self) -> numpy.ndarray:
        """
        rows * cols samples, row-major (row i along y); finite
        """
    @heights.setter
    def heights(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def position(self) -> numpy.ndarray:
        """
        [m] centre of the grid at its zero level in W; finite
        """
    @position.setter
    def position(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def rows(self) -> int:
        """
        samples along the grid's y; >= 2
        """
    @rows.setter
    def rows(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def scale(self) -> float:
        """
        [m] metres per unit of heights; > 0 and finite
        """
    @scale.setter
    def scale(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def spacing(self) -> float:
        """
        [m] between neighbouring samples; > 0 and finite
        """
    @spacing.setter
    def spacing(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def yaw(self) -> float:
        """
        [rad] rotation about +z; finite
        """
    @yaw.setter
    def yaw(self, arg0: typing.SupportsFloat) -> None:
        ...
class Terrain:
    """
    The ground: the plane z = 0 (unless plane=False; its friction is sim.ground_friction) and
    lists of elements, each with its own friction. The default is the plane alone.
    Given to Simulation(terrain=...) or Scenario.terrain; a mission file's [terrain] tables.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    def flat(self) -> bool:
        """
        True for the plane alone.
        """
    def validate(self) -> None:
        """
        Raises ModelError naming the first field out of range ('terrain.boxes[0].size').
        """
    @property
    def boxes(self) -> list[TerrainBox]:
        """
        steps, platforms, walls (TerrainBox list)
        """
    @boxes.setter
    def boxes(self, arg0: list[TerrainBox]) -> None:
        ...
    @property
    def heightfields(self) -> list[TerrainHeightfield]:
        """
        height grids (TerrainHeightfield list)
        """
    @heightfields.setter
    def heightfields(self, arg0: list[TerrainHeightfield]) -> None:
        ...
    @property
    def plane(self) -> bool:
        """
        the plane z = 0 (friction: sim.ground_friction)
        """
    @plane.setter
    def plane(self, arg0: bool) -> None:
        ...
    @property
    def rough(self) -> list[TerrainRough]:
        """
        random rough patches (TerrainRough list)
        """
    @rough.setter
    def rough(self, arg0: list[TerrainRough]) -> None:
        ...
    @property
    def slopes(self) -> list[TerrainSlope]:
        """
        ramps (TerrainSlope list)
        """
    @slopes.setter
    def slopes(self, arg0: list[TerrainSlope]) -> None:
        ...
    @property
    def stairs(self) -> list[TerrainStairs]:
        """
        flights of steps (TerrainStairs list)
        """
    @stairs.setter
    def stairs(self, arg0: list[TerrainStairs]) -> None:
        ...
    @property
    def stepping_stones(self) -> list[TerrainSteppingStones]:
        """
        stones with gaps (TerrainSteppingStones list)
        """
    @stepping_stones.setter
    def stepping_stones(self, arg0: list[TerrainSteppingStones]) -> None:
        ...
class TerrainSample:
    """
    The top surface at a point (TerrainMap.sample).
    """
    def __init__(self) -> None:
        """
        Nothing found (height -inf, normal +z).
        """
    def __repr__(self) -> str:
        ...
    @property
    def element(self) -> int:
        """
        index of the element (-1: the plane or nothing)
        """
    @property
    def found(self) -> bool:
        """
        False where nothing lies under the point
        """
    @property
    def height(self) -> float:
        """
        [m] in W (-inf where nothing is)
        """
    @property
    def normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) unit normal in W (+z where nothing is)
        """
class TerrainMap:
    """
    The terrain as the planners know it: height and normal of the top surface at (x, y), from
    the same primitives as the simulated world (a vertical ray meets the world there).
    """
    def __init__(self, terrain: Terrain) -> None:
        """
        Validates `terrain` (ModelError naming the key).
        """
    def element_at(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex) -> str:
        """
        The name of the element under (x, y): 'boxes[0]', 'plane', or '' where nothing is.
        """
    def height(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        [m] top surface at (x, y); -inf where nothing is.
        """
    def heights(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N,) heights [m] at the points (x[k], y[k]).
        """
    def normal(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) unit normal of the top surface at (x, y).
        """
    def sample(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex) -> TerrainSample:
        """
        The top surface at (x, y) [m] (TerrainSample).
        """
    @property
    def flat(self) -> bool:
        """
        the plane alone
        """
    @property
    def names(self) -> list[str]:
        """
        the elements' names, in TerrainSample.element order
        """
    @property
    def terrain(self) -> Terrain:
        """
        a copy of the description
        """
class SimulationError(RuntimeError):
    pass
class ServoGains:
    """
    Position-servo gains: tau = kp (q_set - q) + kd (qdot_set - qdot) + tau_ff.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, kp: typing.SupportsFloat | typing.SupportsIndex, kd: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def kd(self) -> float:
        """
        [N m s/rad] damping; >= 0 and finite
        """
    @kd.setter
    def kd(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        [N m/rad] stiffness; >= 0 and finite
        """
    @kp.setter
    def kp(self, arg0: typing.SupportsFloat) -> None:
        ...
class DynamixelServo:
    """
    A Dynamixel servo behind a pulley (SimulationConfig.servo_model): datasheet values and
    control-table registers. Angles and torques 'at the joint' are after the pulley, 'at the
    horn' before it. Defaults: the leg joints' XH430-V350-R behind 1:2.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    @staticmethod
    def xl430_gimbal_pitch() -> DynamixelServo:
        """
        the vectoring-pitch servo's values
        """
    @staticmethod
    def xl430_gimbal_roll() -> DynamixelServo:
        """
        the vectoring-roll servo's values
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def angle_resolution(self) -> float:
        """
        encoder [rad] at the joint
        """
    @property
    def backlash(self) -> float:
        """
        [rad] total gear play at the horn; in [0, 0.5]
        """
    @backlash.setter
    def backlash(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def d_damping(self) -> float:
        """
        D loop at the joint [N m s / rad]
        """
    @property
    def d_gain(self) -> float:
        """
        Position D Gain register (KPD = D / 16); in [0, 16383]
        """
    @d_gain.setter
    def d_gain(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def emf_damping(self) -> float:
        """
        slope of the torque-speed line at the joint [N m s / rad]
        """
    @property
    def i_gain(self) -> float:
        """
        Position I Gain register (KPI = I / 65536); in [0, 16383]
        """
    @i_gain.setter
    def i_gain(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def no_load_speed(self) -> float:
        """
        [rad/s] at the horn; > 0 and finite
        """
    @no_load_speed.setter
    def no_load_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def p_gain(self) -> float:
        """
        Position P Gain register (KPP = P / 128); in [0, 16383]
        """
    @p_gain.setter
    def p_gain(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def profile_speed(self) -> float:
        """
        profile speed at the joint [rad/s]
        """
    @property
    def profile_velocity(self) -> float:
        """
        Profile Velocity register, 0.229 rev/min at the horn; in [0, 32767] (0: no profile)
        """
    @profile_velocity.setter
    def profile_velocity(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def pulley_ratio(self) -> float:
        """
        horn turns per joint turn; > 0 and finite
        """
    @pulley_ratio.setter
    def pulley_ratio(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def pulley_stiffness(self) -> float:
        """
        [N m/rad] at the joint; >= 0 and finite (0: rigid)
        """
    @pulley_stiffness.setter
    def pulley_stiffness(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def pulses_per_rev(self) -> float:
        """
        encoder pulses per horn turn; > 0 and finite
        """
    @pulses_per_rev.setter
    def pulses_per_rev(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def pwm_limit(self) -> float:
        """
        PWM Limit register (885 = full voltage); in (0, 885]
        """
    @pwm_limit.setter
    def pwm_limit(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def sample_time(self) -> float:
        """
        [s] time base of the D and I registers; > 0 and finite
        """
    @sample_time.setter
    def sample_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def series_stiffness(self) -> float:
        """
        P loop in series with the pulley [N m / rad]
        """
    @property
    def stall_torque(self) -> float:
        """
        [N m] at the horn, at the supply voltage; > 0 and finite
        """
    @stall_torque.setter
    def stall_torque(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def stiffness(self) -> float:
        """
        P loop at the joint [N m / rad]
        """
    @property
    def velocity_unit(self) -> float:
        """
        [rev/min] per unit of Present Velocity; > 0 and finite
        """
    @velocity_unit.setter
    def velocity_unit(self, arg0: typing.SupportsFloat) -> None:
        ...
class RotorMotor:
    """
    Brushless motor and propeller of one rotor (SimulationConfig.motor_model):
    J w' = Kt i - k_Q w^2, i = (d V - w / Kv) / R, thrust k_T w^2.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    def speed_for_thrust(self, rotor_thrust: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        [rad/s]
        """
    def time_constant(self, speed: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        linearised speed time constant at `speed` [rad/s], s
        """
    @property
    def inertia(self) -> float:
        """
        [kg m^2] rotor and propeller about the shaft; >= 0 and finite (0: not set)
        """
    @inertia.setter
    def inertia(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def kv(self) -> float:
        """
        [rev/min/V] velocity constant; >= 0 and finite (0: not set)
        """
    @kv.setter
    def kv(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def resistance(self) -> float:
        """
        [ohm] winding resistance; >= 0 and finite (0: not set)
        """
    @resistance.setter
    def resistance(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def thrust_coefficient(self) -> float:
        """
        [N/(rad/s)^2] k_T per rotor; >= 0 and finite (0: not set)
        """
    @thrust_coefficient.setter
    def thrust_coefficient(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def torque_coefficient(self) -> float:
        """
        [N m/(rad/s)^2] k_Q per rotor; >= 0 and finite (0: not set)
        """
    @torque_coefficient.setter
    def torque_coefficient(self, arg0: typing.SupportsFloat) -> None:
        ...
class SimulationConfig:
    """
    Settings of a Simulation: the physics, every hardware effect (sim/effects) and sensor
    (sim/sensors). Defaults are ideal (no lag, no noise, sensors every step);
    SimulationConfig.realistic() gives the reference sensing and actuation of the authors' model.
    Any field can be given as a keyword: SimulationConfig(dt=2e-3, rotor_lag=True).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def realistic() -> SimulationConfig:
        """
        Rotor lag and noise on, motion capture at 100 Hz with 1 mm / 1 mrad noise, encoder noise on.
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    def validate(self) -> None:
        """
        Raises ModelError naming the first field out of range.
        """
    @property
    def air_density(self) -> float:
        """
        [kg/m^3] density of the air; > 0 and finite
        """
    @air_density.setter
    def air_density(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def battery_drain_rate(self) -> float:
        """
        [V/s] linear fall of the pack voltage; >= 0 and finite
        """
    @battery_drain_rate.setter
    def battery_drain_rate(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def battery_full_voltage(self) -> float:
        """
        [V] pack voltage when full; > 0 and finite
        """
    @battery_full_voltage.setter
    def battery_full_voltage(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def battery_max_thrust(self) -> float:
        """
        [N] largest thrust per module at full voltage; > 0 and finite
        """
    @battery_max_thrust.setter
    def battery_max_thrust(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def battery_sag(self) -> bool:
        """
        largest thrust follows the pack voltage
        """
    @battery_sag.setter
    def battery_sag(self, arg0: bool) -> None:
        ...
    @property
    def battery_voltage(self) -> float:
        """
        [V] pack voltage at t = 0; > 0 and finite
        """
    @battery_voltage.setter
    def battery_voltage(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def body_drag_area(self) -> float:
        """
        [m^2] C_d A of the body's quadratic drag at the base; >= 0 and finite (0: none)
        """
    @body_drag_area.setter
    def body_drag_area(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def com_error_std(self) -> float:
        """
        [m] std of each link's COM offset per axis in the simulated robot; >= 0 and finite
        """
    @com_error_std.setter
    def com_error_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def contact_damping(self) -> float:
        """
        [N s/m] damping of the compliant contact; >= 0 and finite
        """
    @contact_damping.setter
    def contact_damping(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def contact_stiffness(self) -> float:
        """
        [N/m] compliant contact of the robot's colliders; >= 0 and finite (0: rigid)
        """
    @contact_stiffness.setter
    def contact_stiffness(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def downwash(self) -> bool:
        """
        each module's jet pushes the other links' <visual> primitives it meets
        """
    @downwash.setter
    def downwash(self, arg0: bool) -> None:
        ...
    @property
    def downwash_drag_coefficient(self) -> float:
        """
        C_d of the obstacles in the jet; >= 0 and finite
        """
    @downwash_drag_coefficient.setter
    def downwash_drag_coefficient(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def downwash_interval(self) -> int:
        """
        physics steps between ray casts; >= 1
        """
    @downwash_interval.setter
    def downwash_interval(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def downwash_length(self) -> float:
        """
        [m] rays end here (or at the floor); > 0 and finite
        """
    @downwash_length.setter
    def downwash_length(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def downwash_spread(self) -> float:
        """
        dr/ds of the jet's half-width; >= 0 and finite
        """
    @downwash_spread.setter
    def downwash_spread(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def dt(self) -> float:
        """
        [s] physics step; > 0 and finite
        """
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def encoder_noise(self) -> bool:
        """
        Gaussian noise on the joint and gimbal encoders
        """
    @encoder_noise.setter
    def encoder_noise(self, arg0: bool) -> None:
        ...
    @property
    def encoder_noise_std(self) -> float:
        """
        [rad] angle noise; >= 0 and finite
        """
    @encoder_noise_std.setter
    def encoder_noise_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def encoder_velocity_noise_std(self) -> float:
        """
        [rad/s] rate noise; >= 0 and finite
        """
    @encoder_velocity_noise_std.setter
    def encoder_velocity_noise_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def foot_friction(self) -> float:
        """
        friction of every link collider; >= 0 and finite
        """
    @foot_friction.setter
    def foot_friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def gimbal_offset_std(self) -> float:
        """
        [rad] std of each gimbal roll and pitch zero offset against its encoder, drawn once from seed; in [0, 0.2] (0: none)
        """
    @gimbal_offset_std.setter
    def gimbal_offset_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def gimbal_pitch_gains(self) -> ServoGains:
        """
        vectoring-pitch servo gains
        """
    @gimbal_pitch_gains.setter
    def gimbal_pitch_gains(self, arg0: ServoGains) -> None:
        ...
    @property
    def gimbal_pitch_servo(self) -> DynamixelServo:
        """
        vectoring-pitch servo (servo_model)
        """
    @gimbal_pitch_servo.setter
    def gimbal_pitch_servo(self, arg0: DynamixelServo) -> None:
        ...
    @property
    def gimbal_roll_gains(self) -> ServoGains:
        """
        vectoring-roll servo gains
        """
    @gimbal_roll_gains.setter
    def gimbal_roll_gains(self, arg0: ServoGains) -> None:
        ...
    @property
    def gimbal_roll_servo(self) -> DynamixelServo:
        """
        vectoring-roll servo (servo_model)
        """
    @gimbal_roll_servo.setter
    def gimbal_roll_servo(self, arg0: DynamixelServo) -> None:
        ...
    @property
    def ground_effect(self) -> bool:
        """
        Cheeseman-Bennett ground effect
        """
    @ground_effect.setter
    def ground_effect(self, arg0: bool) -> None:
        ...
    @property
    def ground_friction(self) -> float:
        """
        Coulomb friction of the ground; >= 0 and finite
        """
    @ground_friction.setter
    def ground_friction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def imu_accel(self) -> bool:
        """
        the base's specific force from the flight board's accelerometer
        """
    @imu_accel.setter
    def imu_accel(self, arg0: bool) -> None:
        ...
    @property
    def imu_accel_bandwidth(self) -> float:
        """
        [Hz] 3 dB of the accelerometer's first-order low-pass; >= 0 and finite (0: none)
        """
    @imu_accel_bandwidth.setter
    def imu_accel_bandwidth(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def imu_accel_bias_std(self) -> float:
        """
        [m/s^2] per axis, drawn once from seed; >= 0 and finite
        """
    @imu_accel_bias_std.setter
    def imu_accel_bias_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def imu_accel_noise_density(self) -> float:
        """
        [m/s^2/sqrt(Hz)] noise density; >= 0 and finite
        """
    @imu_accel_noise_density.setter
    def imu_accel_noise_density(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def imu_gyro(self) -> bool:
        """
        the base angular rate from the flight board's gyro
        """
    @imu_gyro.setter
    def imu_gyro(self, arg0: bool) -> None:
        ...
    @property
    def imu_gyro_bandwidth(self) -> float:
        """
        [Hz] 3 dB of the gyro's first-order low-pass; >= 0 and finite (0: none)
        """
    @imu_gyro_bandwidth.setter
    def imu_gyro_bandwidth(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def imu_gyro_bias_std(self) -> float:
        """
        [rad/s] per axis, drawn once from seed; >= 0 and finite
        """
    @imu_gyro_bias_std.setter
    def imu_gyro_bias_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def imu_gyro_noise_density(self) -> float:
        """
        [rad/s/sqrt(Hz)] rate noise density; >= 0 and finite
        """
    @imu_gyro_noise_density.setter
    def imu_gyro_noise_density(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def inlet_blockage(self) -> float:
        """
        share of a module's thrust the link rod takes at its inlet with the module aligned; in [0, 0.5] (0: none)
        """
    @inlet_blockage.setter
    def inlet_blockage(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def joint_command_latency(self) -> float:
        """
        [s] delay of the leg-joint commands, rounded to whole steps; in [0, 1]
        """
    @joint_command_latency.setter
    def joint_command_latency(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def joint_command_rate(self) -> float:
        """
        [Hz] leg-joint targets reach the servos at this rate; >= 0 and finite (0: every step)
        """
    @joint_command_rate.setter
    def joint_command_rate(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def joint_gains(self) -> ServoGains:
        """
        leg-joint servo gains
        """
    @joint_gains.setter
    def joint_gains(self, arg0: ServoGains) -> None:
        ...
    @property
    def joint_servo(self) -> DynamixelServo:
        """
        leg-joint servo (servo_model)
        """
    @joint_servo.setter
    def joint_servo(self, arg0: DynamixelServo) -> None:
        ...
    @property
    def joint_stops(self) -> bool:
        """
        the URDF joint ranges as mechanical stops
        """
    @joint_stops.setter
    def joint_stops(self, arg0: bool) -> None:
        ...
    @property
    def mass_error_std(self) -> float:
        """
        relative std of each link's mass (and inertia) in the simulated robot; >= 0 and finite
        """
    @mass_error_std.setter
    def mass_error_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def max_base_angular_speed(self) -> float:
        """
        [rad/s] divergence threshold; > 0 and finite
        """
    @max_base_angular_speed.setter
    def max_base_angular_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def max_base_speed(self) -> float:
        """
        [m/s] divergence threshold; > 0 and finite
        """
    @max_base_speed.setter
    def max_base_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def max_joint_speed(self) -> float:
        """
        [rad/s] divergence threshold; > 0 and finite
        """
    @max_joint_speed.setter
    def max_joint_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def mocap_angular_velocity_noise_std(self) -> float:
        """
        [rad/s] per axis (body frame); >= 0 and finite
        """
    @mocap_angular_velocity_noise_std.setter
    def mocap_angular_velocity_noise_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def mocap_latency(self) -> float:
        """
        [s] motion-capture delay, rounded to whole steps; in [0, 1]
        """
    @mocap_latency.setter
    def mocap_latency(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def mocap_linear_velocity_noise_std(self) -> float:
        """
        [m/s] per axis; >= 0 and finite
        """
    @mocap_linear_velocity_noise_std.setter
    def mocap_linear_velocity_noise_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def mocap_noise(self) -> bool:
        """
        Gaussian noise on the motion capture
        """
    @mocap_noise.setter
    def mocap_noise(self, arg0: bool) -> None:
        ...
    @property
    def mocap_position_noise_std(self) -> float:
        """
        [m] per axis; >= 0 and finite
        """
    @mocap_position_noise_std.setter
    def mocap_position_noise_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def mocap_rate(self) -> float:
        """
        [Hz] motion-capture rate; >= 0 and finite (0: every physics step)
        """
    @mocap_rate.setter
    def mocap_rate(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def mocap_rotation_noise_std(self) -> float:
        """
        [rad] per axis (body frame); >= 0 and finite
        """
    @mocap_rotation_noise_std.setter
    def mocap_rotation_noise_std(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def motor_model(self) -> bool:
        """
        rotor speed dynamics (rotor_motor) instead of the lag
        """
    @motor_model.setter
    def motor_model(self, arg0: bool) -> None:
        ...
    @property
    def rotor_lag(self) -> bool:
        """
        first-order lag (URDF time_constant)
        """
    @rotor_lag.setter
    def rotor_lag(self, arg0: bool) -> None:
        ...
    @property
    def rotor_motor(self) -> RotorMotor:
        """
        motor and propeller of every rotor (motor_model)
        """
    @rotor_motor.setter
    def rotor_motor(self, arg0: RotorMotor) -> None:
        ...
    @property
    def rotor_noise(self) -> bool:
        """
        Gaussian thrust noise (URDF thrust_noise_std)
        """
    @rotor_noise.setter
    def rotor_noise(self, arg0: bool) -> None:
        ...
    @property
    def rotor_radius(self) -> float:
        """
        [m] propeller radius (ground effect, downwash); > 0 and finite
        """
    @rotor_radius.setter
    def rotor_radius(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        seed of every noise stream (and of the model error); >= 0
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def servo_model(self) -> bool:
        """
        Dynamixel servos instead of the PD servos
        """
    @servo_model.setter
    def servo_model(self, arg0: bool) -> None:
        ...
    @property
    def solver_iterations(self) -> int:
        """
        Bullet solver iterations (at most); >= 1
        """
    @solver_iterations.setter
    def solver_iterations(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def solver_residual_threshold(self) -> float:
        """
        stop iterating below this squared velocity residual; >= 0 and finite
        """
    @solver_residual_threshold.setter
    def solver_residual_threshold(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def thrust_spread_std(self) -> float:
        """
        relative std of each rotor's thrust against its command, drawn once from seed; in [0, 0.5] (0: none)
        """
    @thrust_spread_std.setter
    def thrust_spread_std(self, arg0: typing.SupportsFloat) -> None:
        ...
class SimulationState:
    """
    True state. Sizes: q, q_dot (N_J,) in URDF order; phi, theta and rates (N_r,).
    """
    def robot_state(self) -> RobotState:
        """
        The configuration as a RobotState (for RobotModel.compute).
        """
    @property
    def base_angular_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) base angular velocity in B axes (the paper's omega) [rad/s]
        """
    @property
    def base_orientation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        (4,) quaternion [x, y, z, w] of B in W
        """
    @property
    def base_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) base origin in W [m]
        """
    @property
    def base_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) velocity of the base origin, W [m/s]
        """
    @property
    def phi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring roll [rad]
        """
    @property
    def phi_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) [rad/s]
        """
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) [rad]
        """
    @property
    def q_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) [rad/s]
        """
    @property
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring pitch [rad]
        """
    @property
    def theta_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) [rad/s]
        """
    @property
    def time(self) -> float:
        """
        [s]
        """
class SensorReadings:
    """
    What the sensors report (each sensor's readings, sim/sensors): motion capture
    of the base (held between samples), joint and gimbal encoders. Same sizes and
    frames as SimulationState.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the readings' names, in order
        """
    def __repr__(self) -> str:
        ...
    @property
    def base_angular_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [rad/s] (3,) base angular velocity, B axes
        """
    @property
    def base_orientation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        (4,) quaternion [x, y, z, w] of B in W
        """
    @property
    def base_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [m] (3,) base origin in W
        """
    @property
    def base_specific_force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [m/s^2] (3,) accelerometer: a - g of the base, B axes
        """
    @property
    def base_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [m/s] (3,) velocity of the base origin, W
        """
    @property
    def mocap_time(self) -> float:
        """
        [s] true time of the pose shown (sample instant minus latency)
        """
    @property
    def phi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad] (N_r,) vectoring roll
        """
    @property
    def phi_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s] (N_r,)
        """
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad] (N_J,) leg joints, URDF order
        """
    @property
    def q_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s] (N_J,)
        """
    @property
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad] (N_r,) vectoring pitch
        """
    @property
    def theta_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s] (N_r,)
        """
class FootContacts:
    """
    Ground reaction on each foot after the last step (on the robot, W).
    """
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_c, 3) total ground force on each foot, W [N]
        """
    @property
    def in_contact(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        (N_c,) bool
        """
    @property
    def normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_c,) component along the ground normal [N]
        """
    @property
    def normal_direction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_c, 3) unit ground normal at each contact, W (+z on the plane or without contact)
        """
    @property
    def other_force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) ground force on parts other than the feet, W [N]
        """
    @property
    def point(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_c, 3) force-weighted contact point, W [m] (zero without contact)
        """
    @property
    def tangential(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_c, 3) friction part, W [N]
        """
class Simulation:
    """
    Bullet multibody simulation of the robot: floating base, one Bullet link per
    revolute joint (fixed children merged), ground plane z = 0, position servos with the URDF
    torque and speed limits, rotor thrust along +z of thrust{i}. Frames: W world (z up), B base.
    Not thread-safe: do not use one Simulation from two threads (step() releases the GIL).
    """
    @typing.overload
    def __init__(self, model: RobotModel, config: SimulationConfig | None = None, terrain: Terrain | None = None) -> None:
        """
        Build from a RobotModel (kept alive by the simulation), a SimulationConfig (default: ideal)
        and a Terrain (default: the plane alone). Starts at rest in the neutral pose, feet on the ground.
        """
    @typing.overload
    def __init__(self, urdf_path: typing.Any, config: SimulationConfig | None = None, terrain: Terrain | None = None) -> None:
        """
        Build from a URDF file (the simulation owns its model), a SimulationConfig and a Terrain.
        """
    def __repr__(self) -> str:
        ...
    def cast_terrain_ray(self, from_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], to_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Any:
        """
        (point (3,), normal (3,)) where the segment from_W -> to_W [m, W] first meets the terrain's
        bodies in the Bullet world (the robot ignored), or None.
        """
    def clear_external_wrenches(self) -> None:
        ...
    def foot_contacts(self) -> FootContacts:
        """
        Ground reaction per foot after the last step (FootContacts).
        """
    def link_pose(self, link: str) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        (4, 4) pose of link `link` in W.
        """
    def link_poses(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N_links, 4, 4) pose of every link in W, in RobotModel.link_names order.
        """
    def reset(self, state: RobotState, thrust: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None = None) -> None:
        """
        Put the robot at `state` (base pose, q, phi, theta) at rest, time 0. Servo targets become
        the state's angles; feed-forward torques and external wrenches are cleared; the rotors are
        stopped, or already running at `thrust` (N_r,) [N] (command and lagged state) if given.
        The caller picks the height (see base_height_on_ground).
        """
    def sensors(self) -> SensorReadings:
        """
        The sensor readings (SensorReadings).
        """
    def set_external_wrench(self, link: str, force_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], torque_W: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ..., p_LoP_L: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> None:
        """
        Constant wrench on link `link` (any link name of the URDF): force_W (3,) [N] and torque_W (3,)
        [N m] in W, applied at p_LoP_L (3,), a point fixed on the link in its frame (default origin).
        Replaces any earlier wrench on that link.
        """
    def set_gimbal_targets(self, phi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Vectoring roll and pitch targets, (N_r,) each [rad].
        """
    def set_joint_feedforward(self, tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Feed-forward torque added to each leg servo (N_J,) [N m], e.g. eq 18's tau_q.
        """
    def set_joint_targets(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Leg-joint targets (N_J,) in URDF order [rad], clamped to the URDF range.
        """
    def set_seed(self, seed: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Restart every noise stream from `seed`.
        """
    def set_thrusts(self, thrust: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Commanded thrust lambda (N_r,) [N], clamped to [0, max_thrust].
        """
    def state(self) -> SimulationState:
        """
        The true state (SimulationState).
        """
    def step(self, n: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        """
        Advance n physics steps (the GIL is released meanwhile; Ctrl-C stops between two). Raises
        SimulationError if the state diverges, naming the time and the body.
        """
    @property
    def applied_gimbal_pitch_torques(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) [N m]
        """
    @property
    def applied_gimbal_roll_torques(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) [N m]
        """
    @property
    def applied_joint_torques(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) leg-servo torques of the last step, after saturation [N m]
        """
    @property
    def applied_thrusts(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) thrusts of the last step, after lag, noise and clamping [N]
        """
    @property
    def config(self) -> SimulationConfig:
        """
        a copy of the config
        """
    @property
    def downwash_blocked_fraction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) share of each rotor's jet rays that met another link at the last cast
        """
    @property
    def dt(self) -> float:
        """
        physics step [s]
        """
    @property
    def effective_kd_gimbal_pitch(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,)
        """
    @property
    def effective_kd_gimbal_roll(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,)
        """
    @property
    def effective_kd_joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) leg-servo kd in use after the stability caps [N m s / rad]
        """
    @property
    def effective_kp_joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) leg-servo kp in use after the stability caps [N m / rad]
        """
    @property
    def gimbal_pitch_setpoints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) [rad]
        """
    @property
    def gimbal_roll_setpoints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) [rad]
        """
    @property
    def joint_setpoints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) rate-limited leg-servo setpoints [rad]
        """
    @property
    def model(self) -> RobotModel:
        """
        the RobotModel this simulation was built from
        """
    @property
    def num_bullet_links(self) -> int:
        """
        movable joints of the multibody (32 for SPIDAR)
        """
    @property
    def step_count(self) -> int:
        ...
    @property
    def terrain(self) -> TerrainMap:
        """
        the TerrainMap of the world (height and normal at a point)
        """
    @property
    def time(self) -> float:
        """
        simulated time [s]
        """
    @property
    def total_mass(self) -> float:
        """
        [kg]
        """
class AllocationSolver:
    """
    QP backend of the allocator.
    
    Members:
    
      PROXQP : dense ProxQP, warm-started (default, control rate)
    
      NLOPT_SLSQP : NLopt LD_SLSQP, exact constraints (reference)
    """
    NLOPT_SLSQP: typing.ClassVar[AllocationSolver]
    PROXQP: typing.ClassVar[AllocationSolver]
    __members__: typing.ClassVar[dict[str, AllocationSolver]]
    @typing.overload
    def __eq__(self, other: AllocationSolver) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: AllocationSolver) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class AllocationMode:
    """
    Aerial (no contacts) or terrestrial (a contact set).
    
    Members:
    
      AERIAL
    
      TERRESTRIAL
    """
    AERIAL: typing.ClassVar[AllocationMode]
    TERRESTRIAL: typing.ClassVar[AllocationMode]
    __members__: typing.ClassVar[dict[str, AllocationMode]]
    @typing.overload
    def __eq__(self, other: AllocationMode) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: AllocationMode) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class AllocationStatus:
    """
    Outcome of one allocation.
    
    Members:
    
      OPTIMAL : solved to tolerance, every constraint holds
    
      MAX_ITERATIONS : solver stopped early: best iterate
    
      INFEASIBLE : best bounded solution; see gave_way
    """
    INFEASIBLE: typing.ClassVar[AllocationStatus]
    MAX_ITERATIONS: typing.ClassVar[AllocationStatus]
    OPTIMAL: typing.ClassVar[AllocationStatus]
    __members__: typing.ClassVar[dict[str, AllocationStatus]]
    @typing.overload
    def __eq__(self, other: AllocationStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: AllocationStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ActiveSetReuse:
    """
    When the ProxQP backend may re-solve on the last active set.
    
    Members:
    
      NEVER
    
      REFINEMENT
    
      ALWAYS
    """
    ALWAYS: typing.ClassVar[ActiveSetReuse]
    NEVER: typing.ClassVar[ActiveSetReuse]
    REFINEMENT: typing.ClassVar[ActiveSetReuse]
    __members__: typing.ClassVar[dict[str, ActiveSetReuse]]
    @typing.overload
    def __eq__(self, other: ActiveSetReuse) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ActiveSetReuse) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class AngleHold:
    """
    Vectoring angles held by a conversion (undefined from the force).
    
    Members:
    
      NONE
    
      ROLL : phi held: force along the roll axis
    
      BOTH : phi and theta held: |f'| below min_thrust
    """
    BOTH: typing.ClassVar[AngleHold]
    NONE: typing.ClassVar[AngleHold]
    ROLL: typing.ClassVar[AngleHold]
    __members__: typing.ClassVar[dict[str, AngleHold]]
    @typing.overload
    def __eq__(self, other: AngleHold) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: AngleHold) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class VectoringTolerance:
    """
    Thresholds below which vectoring angles are held.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def min_cos_theta(self) -> float:
        """
        cos(theta) below this holds phi; in [0, 1)
        """
    @min_cos_theta.setter
    def min_cos_theta(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def min_thrust(self) -> float:
        """
        [N] |f'| below this holds phi and theta; >= 0 and finite
        """
    @min_thrust.setter
    def min_thrust(self, arg0: typing.SupportsFloat) -> None:
        ...
class AllocationConfig:
    """
    Weights, limits and solver settings of the wrench allocation (eqs 16-21).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    def check(self) -> None:
        """
        Raise ModelError naming the first invalid field.
        """
    @property
    def active_set_reuse(self) -> ActiveSetReuse:
        """
        re-solve on the last active set before ProxQP
        """
    @active_set_reuse.setter
    def active_set_reuse(self, arg0: ActiveSetReuse) -> None:
        ...
    @property
    def contact_weight(self) -> float:
        """
        [1/N^2] weight of sum |f_ci|^2 (unique forces if w2 = 0); >= 0 and finite
        """
    @contact_weight.setter
    def contact_weight(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def friction_coefficient(self) -> float:
        """
        mu of the cone (the pyramid is inscribed); > 0 and finite
        """
    @friction_coefficient.setter
    def friction_coefficient(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def friction_cone(self) -> bool:
        """
        add the friction pyramid (off in the paper)
        """
    @friction_cone.setter
    def friction_cone(self, arg0: bool) -> None:
        ...
    @property
    def max_joint_torque(self) -> float:
        """
        [N m] tau_bar of eq 20; finite (<= 0: the URDF's)
        """
    @max_joint_torque.setter
    def max_joint_torque(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def max_thrust(self) -> float:
        """
        [N] lambda_bar of eq 19; finite (<= 0: the URDF's)
        """
    @max_thrust.setter
    def max_thrust(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def refinement_iterations(self) -> int:
        """
        re-allocations after the first (paper: 5); >= 0
        """
    @refinement_iterations.setter
    def refinement_iterations(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def refinement_tolerance(self) -> float:
        """
        [m] stop when the rotor positions move less; > 0 and finite
        """
    @refinement_tolerance.setter
    def refinement_tolerance(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def slack_weight(self) -> float:
        """
        weight of the relaxed equality and torque bounds (infeasible); > 0 and finite
        """
    @slack_weight.setter
    def slack_weight(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def solver(self) -> AllocationSolver:
        """
        PROXQP (default) or NLOPT_SLSQP (reference)
        """
    @solver.setter
    def solver(self, arg0: AllocationSolver) -> None:
        ...
    @property
    def solver_max_iterations(self) -> int:
        """
        per QP (ProxQP) / evaluations (SLSQP); >= 1
        """
    @solver_max_iterations.setter
    def solver_max_iterations(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def solver_tolerance(self) -> float:
        """
        ProxQP eps_abs; SLSQP constraint tolerance; > 0 and finite
        """
    @solver_tolerance.setter
    def solver_tolerance(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def thrust_rounds(self) -> int:
        """
        ProxQP linearisation rounds of the thrust cone; >= 1
        """
    @thrust_rounds.setter
    def thrust_rounds(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def vectoring(self) -> VectoringTolerance:
        """
        when vectoring angles are held
        """
    @vectoring.setter
    def vectoring(self, arg0: VectoringTolerance) -> None:
        ...
    @property
    def w1(self) -> float:
        """
        [1/N^2] weight of sum |f'_i|^2 (eq 16); > 0 and finite
        """
    @w1.setter
    def w1(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def w2(self) -> float:
        """
        [1/(N m)^2] weight of |tau_q|^2 (eq 16; the paper's flight: 0); >= 0 and finite
        """
    @w2.setter
    def w2(self, arg0: typing.SupportsFloat) -> None:
        ...
class AllocationResult:
    """
    One allocation. Sizes: N_r rotors, N_c feet, N_J joints. Arrays are copies.
    """
    def __repr__(self) -> str:
        ...
    @property
    def altitude_scale(self) -> float:
        """
        share of the altitude request applied
        """
    @property
    def altitude_wrench(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (6,) wrench added by eqs 27-28 (CoG axes)
        """
    @property
    def angle_hold(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        """
        (N_r,) AngleHold value of each conversion (0 none, 1 roll, 2 both)
        """
    @property
    def contact_force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_c, 3) contact forces on the robot, WORLD axes [N]; zero for swing feet
        """
    @property
    def gave_way(self) -> int:
        """
        bit flags of the relaxed constraints
        """
    @property
    def gave_way_names(self) -> list[str]:
        """
        relaxed constraints: 'thrust_bound', 'torque_bound', 'wrench_equality'
        """
    @property
    def joint_torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) tau_q of eq 18 at the commanded angles [N m]
        """
    @property
    def lambda_(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) thrust commands [N] (eq 22)
        """
    @property
    def objective(self) -> float:
        """
        w1 sum|f'|^2 + w2|tau_q|^2 + w_c sum|f_c|^2
        """
    @property
    def phi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring roll commands [rad] (eq 23)
        """
    @property
    def polish_solves(self) -> int:
        """
        QPs settled by the active-set re-solve
        """
    @property
    def qp_solves(self) -> int:
        """
        QPs solved by ProxQP / SLSQP
        """
    @property
    def refinement_converged(self) -> bool:
        """
        rotor positions moved less than the tolerance
        """
    @property
    def refinement_iterations(self) -> int:
        """
        re-allocations after the first
        """
    @property
    def residual(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (6,) eps = w^d + dw - Q(phi, theta) lambda - sum G_c f_c, CoG axes
        """
    @property
    def rotor_force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N_r, 3) f'_i in each link frame L_i [N] (altitude term included)
        """
    @property
    def saturated(self) -> int:
        """
        bit flags of the bounds at their limit
        """
    @property
    def saturated_names(self) -> list[str]:
        """
        bounds at their limit in the result
        """
    @property
    def solve_time_us(self) -> float:
        """
        wall time of the call [us]
        """
    @property
    def solver_iterations(self) -> int:
        """
        inner solver iterations
        """
    @property
    def status(self) -> AllocationStatus:
        """
        AllocationStatus
        """
    @property
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring pitch commands [rad] (eq 24)
        """
    @property
    def thrust(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        alias of lambda_
        """
    @property
    def thrust_violation(self) -> float:
        """
        max lambda_i - lambda_bar_i [N]
        """
    @property
    def torque_violation(self) -> float:
        """
        max |tau_j| - tau_bar_j [N m]
        """
class Allocator:
    """
    Wrench allocation with the vectoring conversion and the offset refinement.
    
    Owns its QP workspaces and warm starts (one per contact set). Starts in aerial mode.
    """
    def __init__(self, model: RobotModel, config: AllocationConfig = ...) -> None:
        """
        Raises ModelError on an invalid config.
        """
    @typing.overload
    def allocate(self, state: RobotState, data: ModelData, desired_wrench: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], altitude_force: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> AllocationResult:
        """
        One allocation with data = model.compute(state). desired_wrench (6,) in CoG axes;
        altitude_force f_z >= 0 [N] along world z (terrestrial, eqs 26-28). Returns an AllocationResult.
        """
    @typing.overload
    def allocate(self, state: RobotState, desired_wrench: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], altitude_force: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> AllocationResult:
        """
        The same, running the model update itself.
        """
    def contact_axes(self, foot: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        (3, 3) foot `foot`'s ground axes in W as rows: tangents t1, t2, normal n.
        """
    def last_problem(self) -> dict:
        """
        The last QP: dict H, g, A, b, C, l, u, ball_radius, constant of
        min 1/2 x'Hx + g'x s.t. Ax = b, l <= Cx <= u, |x[3k:3k+3]| <= ball_radius[k];
        x = [f'_1..f'_Nr (link axes), f_c of the stance feet (world axes)] (+ slacks if infeasible).
        """
    def last_solution(self) -> dict:
        """
        Primal and dual solution of last_problem(): x, y (equalities), z (rows of C), ball_multiplier.
        """
    def last_subproblem(self) -> dict:
        """
        ProxQP's last linearised QP (no balls; tangent planes and the cube as rows of C).
        """
    def reset(self) -> None:
        """
        Forget the warm starts: the next call is cold.
        """
    def set_aerial(self) -> None:
        """
        Aerial mode: no contact forces.
        """
    def set_config(self, config: AllocationConfig) -> None:
        """
        Replace the config; forgets warm starts.
        """
    def set_contact_normal_limit(self, max_normal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Upper bounds (N_c,) of the stance feet's normal forces [N]; inf: none (the default).
        """
    def set_contact_normals(self, normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, n]"]) -> None:
        """
        The ground's normal under each foot, (3, N_c) in W (any length, z > 0; default +z, the
        floor): the unilateral contact (eq 21) and the friction pyramid act along and about it.
        """
    def set_joint_motion_torque(self, tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        Joint torques (N_J,) the planned joint motion needs beyond eq 18 (e.g.
        model.joint_inertia_matrix(data) @ qdd); added to tau_q inside its bounds. Default 0.
        """
    def set_terrestrial(self, stance: collections.abc.Sequence[bool]) -> None:
        """
        Terrestrial mode; stance: N_c bools in the model's foot order.
        """
    @property
    def config(self) -> AllocationConfig:
        """
        AllocationConfig (a copy; assigning one resets the warm starts)
        """
    @config.setter
    def config(self, arg1: AllocationConfig) -> None:
        ...
    @property
    def mode(self) -> AllocationMode:
        """
        AllocationMode
        """
    @property
    def result(self) -> AllocationResult:
        """
        the last AllocationResult (a copy)
        """
    @property
    def stance(self) -> list[bool]:
        """
        N_c bools (all False in aerial mode)
        """
class GaitConfig:
    """
    Creeping gait settings (Sec. IV-E); every Walk phase sets its own cycles, stride and direction.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def edge_height(self) -> float:
        """
        [m] a surface departing more within edge_margin is an edge; > 0 and finite
        """
    @edge_height.setter
    def edge_height(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def edge_margin(self) -> float:
        """
        [m] on terrain, footholds keep this far from edges and gaps; >= 0 and finite
        """
    @edge_margin.setter
    def edge_margin(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def feedback_footholds(self) -> bool:
        """
        measured contact points as footholds
        """
    @feedback_footholds.setter
    def feedback_footholds(self, arg0: bool) -> None:
        ...
    @property
    def foothold_search(self) -> float:
        """
        [m] an unsafe foothold moves at most this far; >= 0 and finite
        """
    @foothold_search.setter
    def foothold_search(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def front_lift_angle(self) -> float:
        """
        [rad] inner-pitch raise of the front legs; > 0 and finite
        """
    @front_lift_angle.setter
    def front_lift_angle(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def lift_angle(self) -> float:
        """
        [rad] inner-pitch raise of the rear legs; > 0 and finite
        """
    @lift_angle.setter
    def lift_angle(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def load_transfer_time(self) -> float:
        """
        [s] each Unload / Load phase (0: instant switch); >= 0 and finite
        """
    @load_transfer_time.setter
    def load_transfer_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def reach_tolerance(self) -> float:
        """
        [rad] a phase's joints have reached their targets; > 0 and finite
        """
    @reach_tolerance.setter
    def reach_tolerance(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def rolling_feet(self) -> bool:
        """
        the stance IK follows the rolling sphere feet
        """
    @rolling_feet.setter
    def rolling_feet(self, arg0: bool) -> None:
        ...
    @property
    def steady_rate(self) -> float:
        """
        [rad/s] a joint this slow is steady; > 0 and finite
        """
    @steady_rate.setter
    def steady_rate(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def torso_speed(self) -> float:
        """
        [m/s] speed of the torso shift; > 0 and finite
        """
    @torso_speed.setter
    def torso_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def touchdown_hold(self) -> float:
        """
        [s] how long the touchdown condition must hold; >= 0 and finite
        """
    @touchdown_hold.setter
    def touchdown_hold(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def touchdown_threshold(self) -> float:
        """
        [rad] Delta q_c of the touchdown detector; > 0 and finite
        """
    @touchdown_threshold.setter
    def touchdown_threshold(self, arg0: typing.SupportsFloat) -> None:
        ...
class EstimatorConfig:
    """
    The robot's base estimate (motion capture + IMU, Kalman filter) the controller reads when enabled.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def accel_bias_walk(self) -> float:
        """
        [m/s^3/sqrt(Hz)] random walk of the accelerometer bias; >= 0 and finite
        """
    @accel_bias_walk.setter
    def accel_bias_walk(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def accel_noise(self) -> float:
        """
        [m/s^2/sqrt(Hz)] acceleration noise of the prediction; > 0 and finite
        """
    @accel_noise.setter
    def accel_noise(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def attitude_gain(self) -> float:
        """
        share of the attitude error corrected per sample; in (0, 1]
        """
    @attitude_gain.setter
    def attitude_gain(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def enabled(self) -> bool:
        """
        the controller reads the estimate instead of the motion capture
        """
    @enabled.setter
    def enabled(self, arg0: bool) -> None:
        ...
    @property
    def history(self) -> float:
        """
        [s] ticks kept for late motion-capture samples; > 0 and finite
        """
    @history.setter
    def history(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def position_noise(self) -> float:
        """
        [m] std of a motion-capture position; > 0 and finite
        """
    @position_noise.setter
    def position_noise(self, arg0: typing.SupportsFloat) -> None:
        ...
class CentroidalGains:
    """
    Diagonal gains of eqs 11-12, each (3,). Defaults: the paper's aerial gains.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def integral_limit(self) -> float:
        """
        [m s, rad s] anti-windup clamp of each integral; >= 0 and finite
        """
    @integral_limit.setter
    def integral_limit(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def kf_d(self) -> numpy.ndarray:
        """
        [1/s] K_f,d of eq 11; >= 0 and finite
        """
    @kf_d.setter
    def kf_d(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def kf_i(self) -> numpy.ndarray:
        """
        [1/s^3] K_f,i of eq 11; >= 0 and finite
        """
    @kf_i.setter
    def kf_i(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def kf_p(self) -> numpy.ndarray:
        """
        [1/s^2] K_f,p of eq 11; >= 0 and finite
        """
    @kf_p.setter
    def kf_p(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def kt_d(self) -> numpy.ndarray:
        """
        [1/s] K_tau,d of eq 12; >= 0 and finite
        """
    @kt_d.setter
    def kt_d(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def kt_i(self) -> numpy.ndarray:
        """
        [1/s^3] K_tau,i of eq 12; >= 0 and finite
        """
    @kt_i.setter
    def kt_i(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def kt_p(self) -> numpy.ndarray:
        """
        [1/s^2] K_tau,p of eq 12; >= 0 and finite
        """
    @kt_p.setter
    def kt_p(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
class ExternalWrench:
    """
    A wrench on a link during [start, stop) (W axes, at `point` in the link frame);
    known=True: the controller counters it by feed-forward, else it is a disturbance.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, link: str, force: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., torque: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., start: typing.SupportsFloat | typing.SupportsIndex = 0.0, stop: typing.SupportsFloat | typing.SupportsIndex = 1e+300, known: bool = False) -> None:
        ...
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def force(self) -> numpy.ndarray:
        """
        [N] force, W axes; finite
        """
    @force.setter
    def force(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def known(self) -> bool:
        """
        countered by feed-forward (else a disturbance)
        """
    @known.setter
    def known(self, arg0: bool) -> None:
        ...
    @property
    def link(self) -> str:
        """
        the link it acts on (a name of the URDF)
        """
    @link.setter
    def link(self, arg0: str) -> None:
        ...
    @property
    def point(self) -> numpy.ndarray:
        """
        [m] where it acts, in the link frame; finite
        """
    @point.setter
    def point(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def start(self) -> float:
        """
        [s] from this mission time; finite
        """
    @start.setter
    def start(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def stop(self) -> float:
        """
        [s] until this mission time (inf: never stops); finite (inf: without end)
        """
    @stop.setter
    def stop(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def torque(self) -> numpy.ndarray:
        """
        [N m] torque, W axes; finite
        """
    @torque.setter
    def torque(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
class CentroidalTarget:
    """
    Desired CoG motion (W) and attitude of the CoG frame.
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def acceleration(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) feed-forward, W [m/s^2]
        """
    @acceleration.setter
    def acceleration(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def angular_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) desired body rate, C axes [rad/s]
        """
    @angular_velocity.setter
    def angular_velocity(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) CoG in W [m]
        """
    @position.setter
    def position(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def rotation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        (3, 3) R_WC
        """
    @rotation.setter
    def rotation(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) W [m/s]
        """
    @velocity.setter
    def velocity(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class Scenario:
    """
    The settings of a run (controller, allocation, simulation, gait); a mission's phases
    carry their own parameters. spidar.presets holds the paper's experiments.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    def validate(self, model: RobotModel) -> None:
        """
        Raises ModelError naming the first setting out of range (its key, its value, what is allowed).
        """
    @property
    def allocation(self) -> AllocationConfig:
        """
        the aerial allocation (AllocationConfig)
        """
    @allocation.setter
    def allocation(self, arg0: AllocationConfig) -> None:
        ...
    @property
    def altitude_gain(self) -> float:
        """
        [N/m] k_b of eq 26; >= 0 and finite
        """
    @altitude_gain.setter
    def altitude_gain(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def altitude_max_force(self) -> float:
        """
        [N] eq 26's force at most; >= 0 and finite
        """
    @altitude_max_force.setter
    def altitude_max_force(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def control_rate(self) -> float:
        """
        [Hz] controller rate (the hardware ran at 40); > 0 and finite
        """
    @control_rate.setter
    def control_rate(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def duration(self) -> float:
        """
        [s] simulated time at most; >= 0 and finite (0: no limit)
        """
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def estimator(self) -> EstimatorConfig:
        """
        the base estimate the controller reads (EstimatorConfig)
        """
    @estimator.setter
    def estimator(self, arg0: EstimatorConfig) -> None:
        ...
    @property
    def external_wrenches(self) -> list[ExternalWrench]:
        """
        ExternalWrench list, applied by the simulation
        """
    @external_wrenches.setter
    def external_wrenches(self, arg0: list[ExternalWrench]) -> None:
        ...
    @property
    def gains(self) -> CentroidalGains:
        """
        the flight controller's gains (CentroidalGains)
        """
    @gains.setter
    def gains(self, arg0: CentroidalGains) -> None:
        ...
    @property
    def gait(self) -> GaitConfig:
        """
        the creeping gait's settings (GaitConfig)
        """
    @gait.setter
    def gait(self, arg0: GaitConfig) -> None:
        ...
    @property
    def hover_height(self) -> float:
        """
        [m] CoG altitude of a run that starts in the air; > 0 and finite
        """
    @hover_height.setter
    def hover_height(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def inner_pitch(self) -> float:
        """
        [rad] standing pose: the first link of each leg; finite
        """
    @inner_pitch.setter
    def inner_pitch(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def joint_feedforward(self) -> bool:
        """
        the allocation's tau_q (eq 18) to the servos
        """
    @joint_feedforward.setter
    def joint_feedforward(self, arg0: bool) -> None:
        ...
    @property
    def joint_filter_time(self) -> float:
        """
        [s] filter on the joint angles the model uses; >= 0 and finite (0: off)
        """
    @joint_filter_time.setter
    def joint_filter_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def joint_motion_feedforward(self) -> bool:
        """
        on the ground, M(q) qdd of the planned joint profiles in eq 18
        """
    @joint_motion_feedforward.setter
    def joint_motion_feedforward(self, arg0: bool) -> None:
        ...
    @property
    def joint_profile_speed(self) -> float:
        """
        ground: peak rate of the joint-target profiles, a fraction of the servo limit; in (0, 1]
        """
    @joint_profile_speed.setter
    def joint_profile_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def joint_stretch_bias(self) -> float:
        """
        [rad/(N m)] ground: joint targets moved by this x the allocation's tau_q (the authors' pulley bias); in [0, 0.1] (0: off)
        """
    @joint_stretch_bias.setter
    def joint_stretch_bias(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def joint_torque_reserve(self) -> float:
        """
        [N m] of the terrestrial torque bound kept free for the joint PD; >= 0 and finite
        """
    @joint_torque_reserve.setter
    def joint_torque_reserve(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def log_rate(self) -> float:
        """
        [Hz] log rows per second; divides control_rate. A row holds its first tick's values and the peaks (joint_torque_peak, contact_normal_peak) of its interval; >= 0 and finite (0: a row every control tick)
        """
    @log_rate.setter
    def log_rate(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def outer_pitch(self) -> float:
        """
        [rad] standing pose: the other links; finite
        """
    @outer_pitch.setter
    def outer_pitch(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def preroll_time(self) -> float:
        """
        [s] ground starts: standing before t = 0, not logged; >= 0 and finite
        """
    @preroll_time.setter
    def preroll_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def rate_filter_time(self) -> float:
        """
        [s] filter on the body rate of the attitude D term; >= 0 and finite (0: off)
        """
    @rate_filter_time.setter
    def rate_filter_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def sim(self) -> SimulationConfig:
        """
        the simulation (SimulationConfig)
        """
    @sim.setter
    def sim(self, arg0: SimulationConfig) -> None:
        ...
    @property
    def takeoff_gimbal_hold(self) -> float:
        """
        [m/s^2] takeoff: nominal gimbal angles until the commanded vertical acceleration reaches this; in [0, 20] (0: off)
        """
    @takeoff_gimbal_hold.setter
    def takeoff_gimbal_hold(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def takeoff_integral_gravity(self) -> bool:
        """
        takeoff: gravity carried by a z integrator from zero (the authors')
        """
    @takeoff_integral_gravity.setter
    def takeoff_integral_gravity(self, arg0: bool) -> None:
        ...
    @property
    def terrain(self) -> Terrain:
        """
        the ground (Terrain; default: the plane alone), not one of the flat keys: a mission file's
        [terrain] tables set it
        """
    @terrain.setter
    def terrain(self, arg1: Terrain) -> None:
        ...
    @property
    def terrestrial_allocation(self) -> AllocationConfig:
        """
        the allocation on the ground
        """
    @terrestrial_allocation.setter
    def terrestrial_allocation(self, arg0: AllocationConfig) -> None:
        ...
class Phase:
    """
    A mission phase; see spidar.missions. A mission is a list of phases.
    """
    def __repr__(self) -> str:
        ...
    @property
    def label(self) -> str:
        """
        optional name in the log and the metrics
        """
    @label.setter
    def label(self, arg1: typing.Any) -> None:
        ...
    @property
    def name(self) -> str:
        """
        label, or the type
        """
    @property
    def needs(self) -> str:
        """
        where the robot must be at the start: 'on the ground', 'in the air' or 'either'
        """
    @property
    def type(self) -> str:
        """
        the phase's kind
        """
class Stand(Phase):
    """
    Terrestrial: stand in the standing pose for `duration` s (inf: until the run's limit).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, duration: typing.SupportsFloat = 2.0, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def duration(self) -> float:
        """
        [s] how long; >= 0 (inf: without end)
        """
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat) -> None:
        ...
class LegLift(Phase):
    """
    Terrestrial, the paper's leg lift (Sec. V-B): foot `leg`'s load ramped out over
    load_transfer_time, its inner pitch raised to `pitch`, held `hold`, lowered to touchdown,
    the load ramped back in. Ends when the foot carries its load again.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, leg: typing.SupportsInt = 0, pitch: typing.SupportsFloat = -0.4887, hold: typing.SupportsFloat = 30.0, load_transfer_time: typing.SupportsFloat = 1.0, timeout: typing.SupportsFloat = 20.0, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def hold(self) -> float:
        """
        [s] how long the leg stays up; >= 0 and finite
        """
    @hold.setter
    def hold(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def leg(self) -> int:
        """
        foot index, 0-based; >= 0
        """
    @leg.setter
    def leg(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def load_transfer_time(self) -> float:
        """
        [s] the foot's load ramped out before and in after (0: at once); >= 0 and finite
        """
    @load_transfer_time.setter
    def load_transfer_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def pitch(self) -> float:
        """
        [rad] inner pitch with the leg up (within the joint's range); finite
        """
    @pitch.setter
    def pitch(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def timeout(self) -> float:
        """
        [s] from the lowering to touchdown at most; > 0 and finite
        """
    @timeout.setter
    def timeout(self, arg0: typing.SupportsFloat) -> None:
        ...
class Walk(Phase):
    """
    Terrestrial: `cycles` creeping-gait cycles (Sec. IV-E, scenario.gait settings), `stride` m
    per cycle along `direction` (rad from the world x axis; the torso keeps its heading).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, cycles: typing.SupportsInt = 1, stride: typing.SupportsFloat = 0.2, direction: typing.SupportsFloat = 0.0, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def cycles(self) -> int:
        """
        gait cycles; >= 1
        """
    @cycles.setter
    def cycles(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def direction(self) -> float:
        """
        [rad] walking direction from the world x axis; finite
        """
    @direction.setter
    def direction(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def stride(self) -> float:
        """
        [m] torso displacement per cycle; >= 0 and finite
        """
    @stride.setter
    def stride(self, arg0: typing.SupportsFloat) -> None:
        ...
class Takeoff(Phase):
    """
    Ground -> air from the standing pose: flight gains ramp in over gain_ramp, the CoG
    target climbs `climb` m over `time` s (cosine profile, fed forward).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, climb: typing.SupportsFloat = 0.5, time: typing.SupportsFloat = 3.0, gain_ramp: typing.SupportsFloat = 1.0, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def climb(self) -> float:
        """
        [m] how far the CoG target rises; >= 0 and finite
        """
    @climb.setter
    def climb(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def gain_ramp(self) -> float:
        """
        [s] the flight gains ramp from 0 to 1 over this; > 0 and finite
        """
    @gain_ramp.setter
    def gain_ramp(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def time(self) -> float:
        """
        [s] duration of the climb; > 0 and finite
        """
    @time.setter
    def time(self, arg0: typing.SupportsFloat) -> None:
        ...
class Hover(Phase):
    """
    Aerial: hold the CoG target, or step it to `target` (3,) in W, for `duration` s
    (inf: until the run's limit).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, duration: typing.SupportsFloat = 5.0, target: numpy.typing.ArrayLike | None = None, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def duration(self) -> float:
        """
        [s] how long; >= 0 (inf: without end)
        """
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def target(self) -> numpy.ndarray | None:
        """
        [m] CoG target in W (none: hold the current one); finite
        """
    @target.setter
    def target(self, arg0: numpy.typing.ArrayLike | None) -> None:
        ...
class Transform(Phase):
    """
    Aerial: all joints to a pose along a cosine profile over `time` s while hovering
    (Sec. V-A). pose: 'standing', 'extended', or 'q' with the angles (N_J,) in q.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, pose: str = 'standing', q: numpy.typing.ArrayLike = ..., time: typing.SupportsFloat = 8.0, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    def target_pose(self, model: RobotModel, scenario: Scenario) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) the pose [rad]
        """
    @property
    def pose(self) -> str:
        """
        'standing', 'extended' or 'q' (the angles in q)
        """
    @pose.setter
    def pose(self, arg0: str) -> None:
        ...
    @property
    def q(self) -> numpy.ndarray:
        """
        [rad] (N_J,) the pose for pose = 'q'; finite
        """
    @q.setter
    def q(self, arg0: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def time(self) -> float:
        """
        [s] duration of the motion; > 0 and finite
        """
    @time.setter
    def time(self, arg0: typing.SupportsFloat) -> None:
        ...
class FlyTo(Phase):
    """
    Aerial: the CoG target through `waypoints` (list of (3,), W; offsets from the current
    target if relative) on minimum-jerk segments with peak speed `speed`, then `hold` s.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, waypoints: list[numpy.typing.ArrayLike] = [], relative: bool = False, speed: typing.SupportsFloat = 0.3, hold: typing.SupportsFloat = 1.0, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def hold(self) -> float:
        """
        [s] how long the last waypoint is held; >= 0 and finite
        """
    @hold.setter
    def hold(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def relative(self) -> bool:
        """
        waypoints are offsets from the target at the start
        """
    @relative.setter
    def relative(self, arg0: bool) -> None:
        ...
    @property
    def speed(self) -> float:
        """
        [m/s] peak speed of each segment; > 0 and finite
        """
    @speed.setter
    def speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def waypoints(self) -> list[numpy.ndarray]:
        """
        [m] CoG targets in W, in order (offsets if relative); finite
        """
    @waypoints.setter
    def waypoints(self, arg0: list[numpy.typing.ArrayLike]) -> None:
        ...
class Land(Phase):
    """
    Air -> ground: transform to the standing pose if needed, descend (minimum-jerk, peak
    descent_speed) to `overshoot` below the standing CoG height, touchdown when every foot
    is within contact_height of the floor, terrestrial mode with the feet's load ramped in
    over load_time, end when steady (settle_speed, settle_rate for settle_hold) or
    settle_timeout after touchdown. Raises SimulationError without touchdown in `timeout`.
    `target` (x, y): first fly the CoG target over that point (peak approach_speed). On terrain the
    legs are shaped to the ground under each foot there (ModelError naming the foot if they cannot).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, descent_speed: typing.SupportsFloat = 0.15, overshoot: typing.SupportsFloat = 0.05, contact_height: typing.SupportsFloat = 0.01, load_time: typing.SupportsFloat = 1.0, settle_speed: typing.SupportsFloat = 0.01, settle_rate: typing.SupportsFloat = 0.02, settle_hold: typing.SupportsFloat = 0.5, settle_timeout: typing.SupportsFloat = 5.0, timeout: typing.SupportsFloat = 30.0, target: numpy.typing.ArrayLike | None = None, approach_speed: typing.SupportsFloat = 0.2, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def approach_speed(self) -> float:
        """
        [m/s] peak speed of the flight over the target; > 0 and finite
        """
    @approach_speed.setter
    def approach_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def contact_height(self) -> float:
        """
        [m] a foot within this of the floor touches; > 0 and finite
        """
    @contact_height.setter
    def contact_height(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def descent_speed(self) -> float:
        """
        [m/s] peak speed of the descent; > 0 and finite
        """
    @descent_speed.setter
    def descent_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def load_time(self) -> float:
        """
        [s] the feet's load ramped in over this; >= 0 and finite
        """
    @load_time.setter
    def load_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def overshoot(self) -> float:
        """
        [m] the CoG target ends this far below the standing CoG; >= 0 and finite
        """
    @overshoot.setter
    def overshoot(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def settle_hold(self) -> float:
        """
        [s] steady for this long ends the phase; >= 0 and finite
        """
    @settle_hold.setter
    def settle_hold(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def settle_rate(self) -> float:
        """
        [rad/s] steady: body rate below this; > 0 and finite
        """
    @settle_rate.setter
    def settle_rate(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def settle_speed(self) -> float:
        """
        [m/s] steady: base speed below this; > 0 and finite
        """
    @settle_speed.setter
    def settle_speed(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def settle_timeout(self) -> float:
        """
        [s] or this long after the load came in; >= 0 and finite
        """
    @settle_timeout.setter
    def settle_timeout(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def target(self) -> numpy.ndarray | None:
        """
        [m] (x, y) in W the CoG lands over (none: where its target is); finite
        """
    @target.setter
    def target(self, arg0: numpy.typing.ArrayLike | None) -> None:
        ...
    @property
    def timeout(self) -> float:
        """
        [s] no touchdown within this of the descent's start: an error; > 0 and finite
        """
    @timeout.setter
    def timeout(self, arg0: typing.SupportsFloat) -> None:
        ...
class Yaw(Phase):
    """
    Aerial: turn the heading by `angle` rad about the world z axis over `time` s.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, angle: typing.SupportsFloat = 0.5, time: typing.SupportsFloat = 4.0, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def angle(self) -> float:
        """
        [rad] turn about the world z axis; finite
        """
    @angle.setter
    def angle(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def time(self) -> float:
        """
        [s] duration of the turn; > 0 and finite
        """
    @time.setter
    def time(self, arg0: typing.SupportsFloat) -> None:
        ...
class Control(Phase):
    """
    Either mode: each tick the built-in controller runs with the targets held, then
    callback(tick: ControlTick) may replace the tick's commands; it returns True to end
    the phase (else after `duration` s; inf: until the run's limit). Costs the GIL per tick.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, *, duration: typing.SupportsFloat = ..., callback: collections.abc.Callable[[ControlTick], bool | None] | None = None, label: str = '') -> None:
        """
        Keyword arguments set the parameters of the same names; the others keep these defaults.
        """
    @property
    def callback(self) -> typing.Any:
        """
        callable(tick) -> bool | None
        """
    @callback.setter
    def callback(self, arg1: typing.Any) -> None:
        ...
    @property
    def duration(self) -> float:
        """
        [s] how long at most; >= 0 (inf: without end)
        """
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat) -> None:
        ...
class ControlTick:
    """
    One control tick, as an `on_tick` hook of run_scenario sees it: the sensor
    readings and the commands of the built-in controller and allocation. Assign
    new arrays to the command fields to replace them for this tick (they are
    computed again every tick). A copy of the loop's: kept past the call, it is a
    snapshot of its tick, and setting its commands then changes nothing.
    """
    def __repr__(self) -> str:
        ...
    @property
    def aerial(self) -> bool:
        """
        aerial mode (else terrestrial)
        """
    @property
    def joint_feedforward(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) servo feed-forward [N m]
        """
    @joint_feedforward.setter
    def joint_feedforward(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def joint_targets(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_J,) joint targets [rad]; changed ones are held over the tick
        """
    @joint_targets.setter
    def joint_targets(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def phase(self) -> int:
        """
        index of the mission phase (-1 during the preroll)
        """
    @property
    def phi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring roll targets [rad]
        """
    @phi.setter
    def phi(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def sensors(self) -> SensorReadings:
        """
        SensorReadings of this tick
        """
    @property
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) vectoring pitch targets [rad]
        """
    @theta.setter
    def theta(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def thrust(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N_r,) thrust commands lambda [N]
        """
    @thrust.setter
    def thrust(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def time(self) -> float:
        """
        [s] (negative during the preroll of ground starts)
        """
class ClosedLoopGains(CentroidalGains):
    """
    ClosedLoop.gains: the loop's CentroidalGains, live. Each field reads the loop's value now;
    setting one sets the loop's (checked), so lp.gains.kf_p = [...] works. Its arrays are
    copies and not writeable: set a whole field.
    """
    @property
    def integral_limit(self) -> typing.Any:
        """
        anti-windup clamp of each integral
        """
    @integral_limit.setter
    def integral_limit(self, arg1: typing.Any) -> None:
        ...
    @property
    def kf_d(self) -> typing.Any:
        """
        K_f,d of eq 11
        """
    @kf_d.setter
    def kf_d(self, arg1: typing.Any) -> None:
        ...
    @property
    def kf_i(self) -> typing.Any:
        """
        K_f,i of eq 11
        """
    @kf_i.setter
    def kf_i(self, arg1: typing.Any) -> None:
        ...
    @property
    def kf_p(self) -> typing.Any:
        """
        K_f,p of eq 11
        """
    @kf_p.setter
    def kf_p(self, arg1: typing.Any) -> None:
        ...
    @property
    def kt_d(self) -> typing.Any:
        """
        K_tau,d of eq 12
        """
    @kt_d.setter
    def kt_d(self, arg1: typing.Any) -> None:
        ...
    @property
    def kt_i(self) -> typing.Any:
        """
        K_tau,i of eq 12
        """
    @kt_i.setter
    def kt_i(self, arg1: typing.Any) -> None:
        ...
    @property
    def kt_p(self) -> typing.Any:
        """
        K_tau,p of eq 12
        """
    @kt_p.setter
    def kt_p(self, arg1: typing.Any) -> None:
        ...
class ClosedLoopTarget(CentroidalTarget):
    """
    ClosedLoop.cog_target: the loop's CentroidalTarget, live. Each field reads the loop's value
    now; setting one sets the loop's (checked, held by Hover and Control phases), so
    lp.cog_target.position = [...] works. Its arrays are copies and not writeable.
    """
    @property
    def acceleration(self) -> typing.Any:
        """
        (3,) feed-forward, W [m/s^2]
        """
    @acceleration.setter
    def acceleration(self, arg1: typing.Any) -> None:
        ...
    @property
    def angular_velocity(self) -> typing.Any:
        """
        (3,) desired body rate, C axes [rad/s]
        """
    @angular_velocity.setter
    def angular_velocity(self, arg1: typing.Any) -> None:
        ...
    @property
    def position(self) -> typing.Any:
        """
        (3,) CoG in W [m]
        """
    @position.setter
    def position(self, arg1: typing.Any) -> None:
        ...
    @property
    def rotation(self) -> typing.Any:
        """
        (3, 3) R_WC
        """
    @rotation.setter
    def rotation(self, arg1: typing.Any) -> None:
        ...
    @property
    def velocity(self) -> typing.Any:
        """
        (3,) W [m/s]
        """
    @velocity.setter
    def velocity(self, arg1: typing.Any) -> None:
        ...
class ClosedLoop:
    """
    The steppable closed loop of a mission (a list of phases, spidar.missions):
    reset, step, look at the state, sensors, commands, phase and log, change the
    CoG target or the gains between steps. Stepping in chunks of any size gives the
    same log as one call. Keeps `model` alive. One thread at a time: a call while
    another thread is in the loop, or a hook's call that steps, resets, drains or
    changes the loop, raises LoopBusyError. Ctrl-C stops a step between two ticks.
    """
    def __init__(self, model: RobotModel, scenario: Scenario, mission: collections.abc.Sequence[Phase], on_tick: typing.Any = None) -> None:
        """
        Validates the scenario and the mission (ModelError naming the phase and field) and resets.
        on_tick(tick: ControlTick) -> None, optional, is called every tick and may replace the commands.
        """
    def __repr__(self) -> str:
        ...
    def clear_rotor_commands(self) -> None:
        ...
    def extend(self, phases: collections.abc.Sequence[Phase]) -> None:
        """
        Appends phases (validated against the mission so far); a finished loop goes on.
        """
    def log(self) -> dict:
        """
        The log so far: a dict of numpy arrays, one row per tick or per log interval (see
        spidar.experiments); after take_log, the rows not yet taken.
        """
    def reset(self, seed: typing.Any = None, state: typing.Any = None) -> None:
        """
        Back to the mission's start with an empty log: the simulation rebuilt with `seed`
        (default scenario.sim.seed), the robot at `state` (RobotState) or the default start.
        """
    def run(self) -> None:
        """
        Runs to the end of the mission (or scenario.duration).
        """
    def set_hook(self, on_tick: typing.Any) -> None:
        """
        Replaces the per-tick hook (None: none).
        """
    def set_rotor_commands(self, thrust: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], phi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        (N_r,) each: thrust [N] and vectoring angles [rad] that replace the allocation's until cleared.
        """
    def set_wrench_residual(self, residual: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        (6,) added to the desired wrench of eq 15 in the air (CoG axes: N, N m).
        """
    def step(self, ticks: typing.SupportsIndex = 1) -> int:
        """
        Runs up to `ticks` control ticks (GIL released); returns how many ran.
        """
    def step_env(self, kind: str, action: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], ticks: typing.SupportsIndex = 1, target: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None = None) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], int]:
        """
        One environment step in one call: set the CoG target if given ((6,): position, velocity, W),
        apply the action (kind 'wrench': (6,) residual of eq 15;
        'rotors': (3 N_r,) thrusts, phi, theta; 'gains': (18,) kf_p, kf_i, kf_d, kt_p, kt_i, kt_d;
        'none'), run `ticks`, return (observation, truth, ticks run). observation (from the sensors):
        base position W (3), orientation xyzw (4), velocity W (3), body rate B (3), q (N_J), phi,
        theta (N_r each), CoG target minus base position W (3). truth: CoG W (3), CoG target (3),
        roll pitch yaw (3), base height, ground normal force [N], base speed, body rate norm.
        """
    def step_for(self, seconds: typing.Any) -> int:
        """
        Runs the ticks that start within the next `seconds` of simulated time.
        """
    def take_log(self) -> dict:
        """
        Moves the finished log rows out of the loop (all once done) and returns them as log() does,
        with 'first_row', the index of the chunk's first row since the reset: the loop's memory
        stays bounded however long it runs (spidar.logstream writes the chunks to Parquet).
        """
    @property
    def aerial(self) -> bool:
        """
        current mode
        """
    @property
    def base_target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) m, W: the torso position the phase plans on the ground (the gait's torso path)
        """
    @property
    def cog_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) true CoG in W after the last tick [m]
        """
    @property
    def cog_target(self) -> ClosedLoopTarget:
        """
        the CentroidalTarget of the flight controller, live (held by Hover and Control phases)
        """
    @cog_target.setter
    def cog_target(self, arg1: CentroidalTarget) -> None:
        ...
    @property
    def command(self) -> ControlTick:
        """
        ControlTick of the last tick (a copy)
        """
    @property
    def done(self) -> bool:
        ...
    @property
    def gains(self) -> ClosedLoopGains:
        """
        the CentroidalGains of the flight controller, live
        """
    @gains.setter
    def gains(self, arg1: CentroidalGains) -> None:
        ...
    @property
    def mission(self) -> list:
        """
        read-only copies of the loop's phases
        """
    @property
    def model(self) -> RobotModel:
        """
        the RobotModel (kept alive by the loop)
        """
    @property
    def phase(self) -> typing.Any:
        """
        a read-only copy of the current Phase (None once done)
        """
    @property
    def phase_index(self) -> int:
        """
        current phase (len(mission) once done)
        """
    @property
    def phases(self) -> list:
        """
        list of dicts: the phases that ran (index, type, label, start/end time and row, events)
        """
    @property
    def rows(self) -> int:
        """
        log rows written since the reset (taken or not)
        """
    @property
    def scenario(self) -> typing.Any:
        """
        a read-only copy of the loop's settings
        """
    @property
    def sensors(self) -> SensorReadings:
        """
        SensorReadings now
        """
    @property
    def state(self) -> SimulationState:
        """
        SimulationState, the true state now
        """
    @property
    def tick_period(self) -> float:
        """
        control period [s]
        """
    @property
    def ticks(self) -> int:
        """
        logged ticks so far
        """
    @property
    def time(self) -> float:
        """
        mission time of the next tick [s]
        """
class EnvTask:
    """
    The task of an environment (see spidar.envs).
    
    Members:
    
      Hover
    
      Track
    
      Land
    
      Transform
    
      Walk
    """
    Hover: typing.ClassVar[EnvTask]
    Land: typing.ClassVar[EnvTask]
    Track: typing.ClassVar[EnvTask]
    Transform: typing.ClassVar[EnvTask]
    Walk: typing.ClassVar[EnvTask]
    __members__: typing.ClassVar[dict[str, EnvTask]]
    @typing.overload
    def __eq__(self, other: EnvTask) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: EnvTask) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class EnvAction:
    """
    What an environment's action sets (see spidar.envs).
    
    Members:
    
      Wrench
    
      Rotors
    
      Gains
    """
    Gains: typing.ClassVar[EnvAction]
    Rotors: typing.ClassVar[EnvAction]
    Wrench: typing.ClassVar[EnvAction]
    __members__: typing.ClassVar[dict[str, EnvAction]]
    @typing.overload
    def __eq__(self, other: EnvAction) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: EnvAction) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class EnvRandomization:
    """
    What each episode of a task environment draws or switches on (from the episode's seed).
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    @property
    def com(self) -> float:
        """
        [m] std of the COM offsets (0: the settings'); >= 0 and finite
        """
    @com.setter
    def com(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def mass(self) -> float:
        """
        std of the per-link mass and inertia scale (0: the settings'); >= 0 and finite
        """
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def push(self) -> float:
        """
        [N] largest force of a 0.2 s push at a random time (0: none); >= 0 and finite
        """
    @push.setter
    def push(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def rotor_noise(self) -> bool:
        """
        thrust noise and rotor lag on
        """
    @rotor_noise.setter
    def rotor_noise(self, arg0: bool) -> None:
        ...
    @property
    def rotor_spread(self) -> float:
        """
        std of each rotor's thrust coefficient (0: the settings'); >= 0 and finite
        """
    @rotor_spread.setter
    def rotor_spread(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def sensor_noise(self) -> bool:
        """
        motion capture (100 Hz) and encoder noise on
        """
    @sensor_noise.setter
    def sensor_noise(self, arg0: bool) -> None:
        ...
    @property
    def terrain(self) -> float:
        """
        difficulty of the ground drawn each episode (0: the scenario's); in [0, 1]
        """
    @terrain.setter
    def terrain(self, arg0: typing.SupportsFloat) -> None:
        ...
class EnvSettings:
    """
    A task environment: its task, action and episodes.
    """
    @staticmethod
    def fields() -> list[str]:
        """
        the fields' names, in order
        """
    @staticmethod
    def schema() -> list[dict]:
        """
        one dict per field: name, kind, unit, doc, allowed, range, type
        """
    def __init__(self, **kwargs) -> None:
        """
        The defaults, each keyword (a field's name) set.
        """
    def __repr__(self) -> str:
        """
        the fields that differ from the defaults
        """
    def validate(self) -> None:
        """
        Raises ModelError naming the first field out of range.
        """
    @property
    def action(self) -> EnvAction:
        """
        Wrench (residual of eq 15), Rotors (thrusts and angles) or Gains (eqs 11-12)
        """
    @action.setter
    def action(self, arg0: EnvAction) -> None:
        ...
    @property
    def action_scale(self) -> float:
        """
        share of the URDF's limits a wrench action of 1 stands for; > 0 and finite
        """
    @action_scale.setter
    def action_scale(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def episode_time(self) -> float:
        """
        [s] an episode's length at most; > 0 and finite
        """
    @episode_time.setter
    def episode_time(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def max_episode_steps(self) -> int:
        """
        truncate after this many steps; >= 0 (0: none)
        """
    @max_episode_steps.setter
    def max_episode_steps(self, arg0: typing.SupportsInt) -> None:
        ...
    @property
    def randomize(self) -> EnvRandomization:
        """
        what every episode draws
        """
    @randomize.setter
    def randomize(self, arg0: EnvRandomization) -> None:
        ...
    @property
    def target_range(self) -> float:
        """
        [m] hover target offset per axis, track radius; >= 0 and finite
        """
    @target_range.setter
    def target_range(self, arg0: typing.SupportsFloat) -> None:
        ...
    @property
    def task(self) -> EnvTask:
        """
        Hover, Track, Land, Transform or Walk
        """
    @task.setter
    def task(self, arg0: EnvTask) -> None:
        ...
    @property
    def ticks_per_step(self) -> int:
        """
        control ticks per step; >= 1
        """
    @ticks_per_step.setter
    def ticks_per_step(self, arg0: typing.SupportsInt) -> None:
        ...
class TaskEnv:
    """
    A learning task on the closed loop (see spidar.envs): reset, then step an action; each
    episode is a ClosedLoop of the task's mission. Keeps `model` alive.
    """
    def __init__(self, model: RobotModel, scenario: Scenario, settings: EnvSettings) -> None:
        """
        Validates the settings and the scenario (ModelError naming the key); no episode yet.
        """
    def render_row(self) -> dict:
        """
        The robot now as a one-row log (base pose, q, phi, theta, thrust, contact_force, CoG, target).
        """
    def reset(self, options: EnvRandomization | None = None) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], dict]:
        """
        A new episode (options: this episode's EnvRandomization); returns (observation, info: cog, target).
        """
    def seed(self, seed: typing.Any) -> None:
        """
        Restarts the episodes' random stream (seed: int in [0, 2**64)).
        """
    def step(self, action: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], float, bool, bool, dict]:
        """
        One step (GIL released): returns (observation, reward, terminated, truncated, info: cog, target,
        position_error, tilt_deg; landed at Land's end; error if the simulation diverged).
        """
    @property
    def action_high(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (action_size,) upper bounds
        """
    @property
    def action_low(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (action_size,) lower bounds
        """
    @property
    def action_size(self) -> int:
        ...
    @property
    def episode_steps(self) -> int:
        """
        steps of the current episode
        """
    @property
    def loop(self) -> ClosedLoop:
        """
        the current episode's ClosedLoop (None before the first reset; each reset rebuilds it in place)
        """
    @property
    def observation_high(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (observation_size,) upper bounds
        """
    @property
    def observation_low(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (observation_size,) lower bounds
        """
    @property
    def observation_size(self) -> int:
        ...
    @property
    def running(self) -> bool:
        """
        an episode runs (reset, not diverged)
        """
    @property
    def settings(self) -> EnvSettings:
        """
        a copy
        """
    @property
    def step_period(self) -> float:
        """
        simulated time per step [s]
        """
    @property
    def wrench_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        (6,) force [N] and torque [N m] of a wrench action of 1 (CoG axes)
        """
class EnvBatch:
    """
    N task environments stepped in one call on a thread pool (GIL released), with the
    autoreset of Gymnasium's vector API. Env i's episodes are those of a TaskEnv alone
    with the same seeds. Keeps `model` alive.
    """
    def __init__(self, model: RobotModel, scenario: Scenario, settings: EnvSettings, num_envs: typing.SupportsInt | typing.SupportsIndex, autoreset: str = 'next_step', threads: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        """
        autoreset: 'next_step', 'same_step' or 'disabled'; threads 0: one per env up to the hardware's.
        """
    def ended(self, index: typing.SupportsInt | typing.SupportsIndex) -> bool:
        """
        Env `index`'s episode ended in the last call and was not reset since.
        """
    def render_row(self, index: typing.SupportsInt | typing.SupportsIndex) -> dict:
        """
        Env `index`'s robot now as a one-row log (see TaskEnv.render_row).
        """
    def reset(self, seeds: collections.abc.Sequence[typing.Any | None] | None = None, mask: collections.abc.Sequence[bool] | None = None, options: EnvRandomization | None = None) -> dict:
        """
        Resets the envs where mask is True (None: all); seeds[i] (int or None) restarts env i's stream.
        Returns the batch's arrays (obs, reset, reset_cog, reset_target, ...).
        """
    def step(self, actions: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"]) -> dict:
        """
        One step of every env ((N, action_size) actions, GIL released). Returns a dict of arrays, one row
        or entry per env: obs, reward, terminated, truncated; stepped and the step's cog, target,
        position_error, tilt_deg, landed (-1: not Land's end), error (''); reset and the new episode's
        reset_cog, reset_target; final_obs (same_step: the observation an episode ended with).
        """
    def vector_step(self, actions: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"]) -> tuple:
        """
        step() as Gymnasium's VectorEnv.step returns it: (obs, reward, terminated, truncated, info), the
        info's keys with their '_key' masks for the autoreset mode (see spidar.envs_vector).
        """
    @property
    def action_size(self) -> int:
        ...
    @property
    def autoreset(self) -> str:
        ...
    @property
    def observation_size(self) -> int:
        ...
    @property
    def size(self) -> int:
        ...
    @property
    def threads(self) -> int:
        """
        threads that step the envs (the caller's included)
        """
def base_height_on_ground(model: RobotModel, state: RobotState) -> float:
    """
    Base height p_WB.z [m] that puts the lowest foot-sphere bottom of `state` on z = 0
    (the state's orientation and angles are used, its base position ignored).
    """
def base_height_on_terrain(model: RobotModel, state: RobotState, terrain: TerrainMap) -> float:
    """
    Base height p_WB.z [m] that sets the lowest foot sphere of `state` (at its base x, y) on the
    TerrainMap `terrain`, every sphere clear of the surface under its centre, the closest touching.
    """
def force_from_vectoring(lambda_: typing.SupportsFloat | typing.SupportsIndex, phi: typing.SupportsFloat | typing.SupportsIndex, theta: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    f' = lambda [sin th, -sin ph cos th, cos ph cos th] (3,), link axes.
    """
def gravity_compensation_wrench(model: RobotModel, data: ModelData) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    (6,) [-m_Sigma g; 0] in CoG axes: the terrestrial mode's desired wrench.
    """
def ground_effect_ratio(height: typing.SupportsFloat | typing.SupportsIndex, radius: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Cheeseman-Bennett thrust ratio in / out of ground effect at rotor height [m] and radius [m].
    """
def log_signals() -> list:
    """
    The log's per-row signals, in order: name, unit (SI; '1' for counts, indices, flags), doc, width
    (values per row: '1', '3', 'N_J', 'N_r', 'N_c', '3 N_c') and whether they are integers.
    """
def run_scenario(model: RobotModel, scenario: Scenario, mission: collections.abc.Sequence[Phase], on_tick: typing.Any = None) -> dict:
    """
    Run `mission` (a list of phases) to its end or scenario.duration inside C++ (GIL released)
    and return its log: a dict of numpy arrays, one row per control tick (see
    spidar.experiments), with the phases under 'phases'. on_tick(tick: ControlTick), optional,
    is called every control tick with the GIL and may replace the tick's commands; an
    exception it raises ends the run and propagates; a wrong size or a NaN it leaves raises
    ModelError.
    """
def standing_pose(model: RobotModel, scenario: Scenario) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Standing joint angles (N_J,): scenario.inner_pitch on the first link of each leg, outer_pitch on the others.
    """
def terrestrial_allocation_config(model: RobotModel, scenario: Scenario) -> AllocationConfig:
    """
    The AllocationConfig used on the ground (joint_torque_reserve taken off the torque bound).
    """
def terrestrial_torque_bound(model: RobotModel, scenario: Scenario) -> float:
    """
    The terrestrial joint torque bound [N m] (terrestrial_allocation.max_joint_torque or the URDF's).
    """
def torso_altitude_force(k_b: typing.SupportsFloat | typing.SupportsIndex, z_desired: typing.SupportsFloat | typing.SupportsIndex, z_base: typing.SupportsFloat | typing.SupportsIndex, max_force: typing.SupportsFloat | typing.SupportsIndex = 20.0) -> float:
    """
    Eq 26: clamp(k_b (z_desired - z_base), 0, max_force) [N].
    """
def validate_mission(model: RobotModel, scenario: Scenario, mission: collections.abc.Sequence[Phase]) -> None:
    """
    Checks a mission before it runs (fields, order of modes, joint speeds, that it ends);
    raises ModelError naming the phase and the field.
    """
def vectoring_from_force(f_L: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], phi_prev: typing.SupportsFloat | typing.SupportsIndex = 0.0, theta_prev: typing.SupportsFloat | typing.SupportsIndex = 0.0, tolerance: VectoringTolerance = ...) -> tuple[float, float, float, AngleHold]:
    """
    Eqs 22-24: (lambda, phi, theta, AngleHold) from the link-frame force f' (3,).
    Undefined angles keep phi_prev / theta_prev.
    """
GRAVITY: float = 9.80665
