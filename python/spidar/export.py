"""A run's log as ROS 2 messages: an MCAP file (Foxglove, `mcap` tools, ROS 2's rosbag2 MCAP
plugin) or a rosbag2 directory (sqlite3 storage), from a directory written by `spidar run`.

    spidar export RUN_DIR --mcap run.mcap
    spidar export RUN_DIR --rosbag2 run_bag

    from spidar import export
    export.write_mcap("RUN_DIR", "run.mcap")

One message per log row on every topic, stamped with the simulated time (from 0 s; the
log time of the MCAP record and the header stamp are the same). Topics (frames: `world` is
{W}, z up; the link frames are the URDF's):

| topic | type | content |
|---|---|---|
| /joint_states | sensor_msgs/msg/JointState | the leg joints (joint_names): position q, effort the joint torque; velocity empty (the log keeps none) |
| /joint_targets | sensor_msgs/msg/JointState | the leg joints' targets q_target (position only) |
| /gimbal_states | sensor_msgs/msg/JointState | gimbal{i}_roll = phi_i, gimbal{i}_pitch = theta_i (position only) |
| /base/pose | geometry_msgs/msg/PoseStamped | the torso (baselink) in world; orientation from base_rpy, R = Rz(yaw) Ry(pitch) Rx(roll) |
| /base/velocity | geometry_msgs/msg/Vector3Stamped | the torso's linear velocity, world axes |
| /cog/position, /cog/target | geometry_msgs/msg/PointStamped | the whole-body CoG and its target, world |
| /rotor{i}/thrust | geometry_msgs/msg/WrenchStamped | rotor i's combined thrust lambda_i as the force (0, 0, lambda_i) in its frame thrust{i} (whose +z is the thrust axis); torque zero (the counter-rotating pair cancels its drag moment) |
| /tf | tf2_msgs/msg/TFMessage | world -> baselink (the logged base pose) and, for every moving joint, parent -> child from q, phi, theta |
| /tf_static | tf2_msgs/msg/TFMessage | the fixed joints (boards, batteries, feet, ...), once at t = 0 (latched in a rosbag2: transient local) |

With /tf and /tf_static the URDF can be drawn at every instant (Foxglove's 3D panel with
the URDF added as a layer), the thrust wrenches on their rotor frames with it. The run's
config.json, metrics.json and mission.json go into the file's metadata (MCAP metadata
record `spidar`; rosbag2 custom data).

The writers are optional dependencies (`pip install spidar-testbed[ros]`): MCAP needs `mcap`
and `mcap-ros2-support`, rosbag2 needs `rosbags` 0.11 or later (Python 3.10 or later).
"""
import json
from pathlib import Path

import numpy as np

from . import load_model
from .rotations import matrix_quaternion, rpy_quaternion  # noqa: F401  (export.matrix_quaternion: tests)

WORLD = "world"

# The ROS 2 message definitions written into the MCAP file (schema encoding ros2msg), each
# its own fields; `msgdef` appends the definitions it depends on.
_FIELDS = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
    "geometry_msgs/Pose": "Point position\nQuaternion orientation",
    "geometry_msgs/Transform": "Vector3 translation\nQuaternion rotation",
    "geometry_msgs/Wrench": "Vector3 force\nVector3 torque",
    "geometry_msgs/PoseStamped": "std_msgs/Header header\nPose pose",
    "geometry_msgs/PointStamped": "std_msgs/Header header\nPoint point",
    "geometry_msgs/Vector3Stamped": "std_msgs/Header header\nVector3 vector",
    "geometry_msgs/WrenchStamped": "std_msgs/Header header\nWrench wrench",
    "geometry_msgs/TransformStamped": "std_msgs/Header header\nstring child_frame_id\nTransform transform",
    "sensor_msgs/JointState": "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
                              "float64[] effort",
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms",
}
_SEPARATOR = "=" * 80


def _dependencies(name, seen):
    package = name.split("/")[0]
    for line in _FIELDS[name].splitlines():
        kind = line.split()[0].rstrip("[]")
        full = kind if "/" in kind else f"{package}/{kind}"
        if full in _FIELDS and full not in seen:
            seen.append(full)
            _dependencies(full, seen)
    return seen


def msgdef(datatype):
    """The ros2msg text of `datatype` ("sensor_msgs/msg/JointState"): its fields, then each
    message type it uses (MSG: pkg/Type blocks)."""
    name = datatype.replace("/msg/", "/")
    text = _FIELDS[name]
    for dep in _dependencies(name, []):
        text += f"\n{_SEPARATOR}\nMSG: {dep}\n{_FIELDS[dep]}"
    return text + "\n"


def _need(module, package, what, install=None):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"{what} needs the Python package {package}: pip install {install or package}") from None


def stamp(t):
    """builtin_interfaces/Time of t seconds (rounded to the nanosecond): (sec, nanosec, ns)."""
    ns = int(round(float(t) * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000, ns


def _joints(model):
    """[(name, fixed, parent, child)] of the robot description's joints, link names."""
    links = [link.name for link in model.description.links]
    return [(j.name, j.fixed, links[j.parent_link], links[j.child_link]) for j in model.description.joints]


def read_run(run_dir, urdf=None):
    """(log arrays, model, urdf path, metadata {name: JSON text}) of a run directory. The URDF:
    `urdf`, else the run's own (config.json) if it is still there, else the shipped one; the
    log's joint names must be the model's."""
    run = Path(run_dir)
    npz = run / "log.npz"
    if not npz.is_file():
        streamed = " (a streamed run: its log is log.parquet; export reads log.npz)" if (run / "log.parquet").is_file() else ""
        raise ValueError(f"{run} has no log.npz{streamed}")
    with np.load(npz, allow_pickle=False) as data:
        log = {k: data[k] for k in data.files}
    meta = {}
    for name in ("config", "metrics", "mission"):
        path = run / f"{name}.json"
        if path.is_file():
            meta[name] = path.read_text()
    if urdf is None and "config" in meta:
        saved = json.loads(meta["config"]).get("urdf")
        if saved and Path(saved).is_file():
            urdf = saved
    model = load_model(urdf)
    names = [str(n) for n in log.get("joint_names", [])]
    if names != list(model.joint_names):
        raise ValueError(f"{run}: the log's joints {names[:3]}... are not those of {model.source}; give --urdf")
    return log, model, Path(model.source), meta


def messages(log, model):
    """The run as ROS 2 messages, in time order: yields (topic, datatype, log time ns,
    message as nested dicts and lists)."""
    n = len(log["time"])
    joint_names = [str(s) for s in log["joint_names"]]
    joints = _joints(model)
    rotor_frames = list(model.rotor_names)
    parent_of = {child: (name, parent) for name, _, parent, child in joints}
    gimbal_names = []
    for frame in rotor_frames:           # thrust{i} <- gimbal pitch <- roll module <- gimbal roll
        pitch, roll_module = parent_of[frame]
        roll, _ = parent_of[roll_module]
        gimbal_names += [roll, pitch]
    moving = [(p, c) for _, is_fixed, p, c in joints if not is_fixed]
    fixed = [(p, c) for _, is_fixed, p, c in joints if is_fixed]
    index = {name: i for i, name in enumerate(model.link_names)}

    def relative_poses(state, pairs):
        data = model.compute(state)
        poses = np.empty((len(pairs), 4, 4))
        for j, (p, c) in enumerate(pairs):
            poses[j] = np.linalg.solve(data.link_pose_base(index[p]), data.link_pose_base(index[c]))
        return poses

    state = model.neutral_state()
    static_poses = relative_poses(state, fixed)
    moving_poses = np.empty((n, len(moving), 4, 4))
    for k in range(n):
        state.q, state.phi, state.theta = log["q"][k], log["phi"][k], log["theta"][k]
        moving_poses[k] = relative_poses(state, moving)
    moving_quat = matrix_quaternion(moving_poses[..., :3, :3])
    static_quat = matrix_quaternion(static_poses[..., :3, :3])
    base_quat = rpy_quaternion(log["base_rpy"])
    gimbal = np.empty((n, 2 * len(rotor_frames)))
    gimbal[:, 0::2], gimbal[:, 1::2] = log["phi"], log["theta"]

    def header(t, frame):
        return {"stamp": {"sec": t[0], "nanosec": t[1]}, "frame_id": frame}

    def xyz(v):
        return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}

    def quat(q):
        return {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]), "w": float(q[3])}

    def transform(t, parent, child, pose_t, q):
        return {"header": header(t, parent), "child_frame_id": child,
                "transform": {"translation": xyz(pose_t), "rotation": quat(q)}}

    def joint_state(t, names, position, effort=()):
        return {"header": header(t, ""), "name": names, "position": [float(x) for x in position],
                "velocity": [], "effort": [float(x) for x in effort]}

    for k in range(n):
        t = stamp(log["time"][k])
        ns = t[2]
        if k == 0:
            yield "/tf_static", "tf2_msgs/msg/TFMessage", ns, {"transforms": [
                transform(t, p, c, static_poses[j, :3, 3], static_quat[j]) for j, (p, c) in enumerate(fixed)]}
        yield "/tf", "tf2_msgs/msg/TFMessage", ns, {"transforms": [
            transform(t, WORLD, model.link_names[0], log["base_position"][k], base_quat[k]),
            *(transform(t, p, c, moving_poses[k, j, :3, 3], moving_quat[k, j]) for j, (p, c) in enumerate(moving))]}
        yield "/joint_states", "sensor_msgs/msg/JointState", ns, joint_state(t, joint_names, log["q"][k],
                                                                              log["joint_torque"][k])
        yield "/joint_targets", "sensor_msgs/msg/JointState", ns, joint_state(t, joint_names, log["q_target"][k])
        yield "/gimbal_states", "sensor_msgs/msg/JointState", ns, joint_state(t, gimbal_names, gimbal[k])
        yield "/base/pose", "geometry_msgs/msg/PoseStamped", ns, {
            "header": header(t, WORLD), "pose": {"position": xyz(log["base_position"][k]), "orientation": quat(base_quat[k])}}
        yield "/base/velocity", "geometry_msgs/msg/Vector3Stamped", ns, {
            "header": header(t, WORLD), "vector": xyz(log["base_velocity"][k])}
        yield "/cog/position", "geometry_msgs/msg/PointStamped", ns, {
            "header": header(t, WORLD), "point": xyz(log["cog_position"][k])}
        yield "/cog/target", "geometry_msgs/msg/PointStamped", ns, {
            "header": header(t, WORLD), "point": xyz(log["cog_target"][k])}
        for i, frame in enumerate(rotor_frames):
            yield f"/rotor{i + 1}/thrust", "geometry_msgs/msg/WrenchStamped", ns, {
                "header": header(t, frame),
                "wrench": {"force": xyz((0.0, 0.0, log["thrust"][k, i])), "torque": xyz((0.0, 0.0, 0.0))}}


def write_mcap(run_dir, path, urdf=None):
    """Write the run in `run_dir` to the MCAP file `path` (ROS 2 profile, CDR messages, zstd
    chunks). Returns (path, number of messages)."""
    _need("mcap", "mcap", "MCAP export")
    writer_mod = _need("mcap_ros2.writer", "mcap-ros2-support", "MCAP export")
    log, model, _, meta = read_run(run_dir, urdf)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    count = 0
    with open(path, "wb") as f:
        writer = writer_mod.Writer(f)
        schemas = {}
        for topic, datatype, ns, msg in messages(log, model):
            if datatype not in schemas:
                schemas[datatype] = writer.register_msgdef(datatype, msgdef(datatype))
            writer.write_message(topic, schemas[datatype], msg, log_time=ns, publish_time=ns)
            count += 1
        writer.add_metadata("spidar", meta)
        writer.finish()
    return path, count


def _rosbags_message(typestore, datatype, value):
    """A rosbags message object of `datatype` from nested dicts and lists."""
    from rosbags.interfaces import Nodetype

    fields = {}
    for name, (kind, detail) in typestore.fielddefs[datatype][1]:
        v = value[name]
        if kind == Nodetype.NAME:
            fields[name] = _rosbags_message(typestore, detail, v)
        elif kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            (element_kind, element), _ = detail
            if element_kind == Nodetype.NAME:
                fields[name] = [_rosbags_message(typestore, element, x) for x in v]
            elif element[0] == "string":
                fields[name] = list(v)
            else:
                fields[name] = np.asarray(v, dtype=element[0])
        else:
            fields[name] = v
    return typestore.types[datatype](**fields)


def _qos(topic):
    """The QoS a topic is offered with: /tf_static latched (transient local, reliable, the
    last message kept), as ROS 2's static broadcasters do, so that a late subscriber gets it;
    every other topic the recorder's default."""
    if topic != "/tf_static":
        return ()
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

    never = QosTime(0, 0)  # unspecified: the middleware's default (no deadline, no lifespan)
    return (Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, never, never,
                QosLiveliness.AUTOMATIC, never, False),)


def write_rosbag2(run_dir, path, urdf=None):
    """Write the run in `run_dir` to the rosbag2 directory `path` (sqlite3 storage, CDR, the
    message definitions of ROS 2 Humble; `path` must not exist). Returns (path, number of messages)."""
    # rosbags 0.11 (typestores, rosbags.interfaces) needs Python 3.10 or later.
    rosbag2 = _need("rosbags.rosbag2", "rosbags", "rosbag2 export", "'rosbags>=0.11' (Python 3.10 or later)")
    typesys = _need("rosbags.typesys", "rosbags", "rosbag2 export", "'rosbags>=0.11' (Python 3.10 or later)")
    if not hasattr(typesys, "get_typestore"):
        raise ImportError("rosbag2 export needs rosbags 0.11 or later: pip install 'rosbags>=0.11' (Python 3.10 or later)")
    log, model, _, meta = read_run(run_dir, urdf)
    path = Path(path)
    if path.exists():
        raise ValueError(f"{path} exists (a rosbag2 directory is written new)")
    typestore = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
    count = 0
    with rosbag2.Writer(path, version=8) as writer:
        connections = {}
        for topic, datatype, ns, msg in messages(log, model):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, datatype, typestore=typestore,
                                                           offered_qos_profiles=_qos(topic))
            data = typestore.serialize_cdr(_rosbags_message(typestore, datatype, msg), datatype)
            writer.write(connections[topic], ns, data)
            count += 1
        for name, text in meta.items():
            writer.set_custom_data(f"spidar.{name}", text)
    return path, count


def add_subcommand(sub):
    """`spidar export RUN_DIR (--mcap FILE | --rosbag2 DIR) [--urdf URDF]` on the CLI's subparsers."""
    p = sub.add_parser("export", help="write a run's log as ROS 2 messages: an MCAP file or a rosbag2 directory")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a directory written by 'spidar run' (its log.npz)")
    p.add_argument("--mcap", metavar="FILE", help="write an MCAP file (ROS 2 messages; Foxglove opens it)")
    p.add_argument("--rosbag2", metavar="DIR", help="write a rosbag2 directory (sqlite3 storage)")
    p.add_argument("--urdf", default=None, help="the run's URDF (default: the one config.json names, else the shipped SPIDAR)")
    p.set_defaults(func=_cmd_export)


def _cmd_export(args):
    from .verbosity import logger

    if not (args.mcap or args.rosbag2):
        raise SystemExit("spidar export: give --mcap FILE and/or --rosbag2 DIR")
    try:
        for target, write in ((args.mcap, write_mcap), (args.rosbag2, write_rosbag2)):
            if target:
                path, count = write(args.run_dir, target, args.urdf)
                logger.info(f"wrote {path}: {count} messages")
    except (ValueError, ImportError, OSError) as err:
        raise SystemExit(f"spidar export: {err}")
    return 0
