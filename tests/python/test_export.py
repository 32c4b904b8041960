"""spidar export: a run directory as ROS 2 messages in MCAP and rosbag2, read back with the
mcap readers and rosbags and compared with the log sample by sample."""
import json
import sys

import numpy as np
import pytest

from conftest import VARIANTS
from spidar import cli, export


def _rpy_matrix(r, p, y):
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _quat_matrix(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _pose(translation, rotation):
    T = np.eye(4)
    T[:3, :3] = _quat_matrix(rotation.x, rotation.y, rotation.z, rotation.w)
    T[:3, 3] = [translation.x, translation.y, translation.z]
    return T


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    # The seamless preset's first 6 s: leg 1 unloaded, lifted (0.37 rad) and swung; the feet carry the robot.
    out = tmp_path_factory.mktemp("seamless")
    assert cli.main(["--quiet", "run", "seamless", "--duration", "6", "--no-figures", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def log(run_dir):
    with np.load(run_dir / "log.npz") as data:
        return {k: data[k] for k in data.files}


@pytest.fixture(scope="module")
def mcap_file(run_dir, tmp_path_factory):
    pytest.importorskip("mcap_ros2", reason="mcap-ros2-support is not installed (scripts/install_deps.sh --test)")
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    assert cli.main(["--quiet", "export", str(run_dir), "--mcap", str(path)]) == 0
    return path


@pytest.fixture(scope="module")
def mcap_messages(mcap_file):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    topics = {}
    with open(mcap_file, "rb") as f:
        for _, channel, message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            topics.setdefault(channel.topic, []).append((message.log_time, decoded))
    return topics


def _stamp_ns(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def test_quaternions_are_the_models_rotations(model):
    rng = np.random.default_rng(3)
    rpy = rng.uniform([-3, -1.5, -3], [3, 1.5, 3], size=(50, 3))
    quats = export.rpy_quaternion(rpy)
    for angles, q in zip(rpy, quats):
        state = model.neutral_state()
        state.base_orientation = q  # RobotState takes (x, y, z, w) too
        R = _rpy_matrix(*angles)
        np.testing.assert_allclose(model.compute(state).rotation_world_base, R, atol=1e-12)
        np.testing.assert_allclose(_quat_matrix(*q), R, atol=1e-12)
        np.testing.assert_allclose(export.matrix_quaternion(R) * np.sign(q[3]), q, atol=1e-12)
    # Every branch of the matrix conversion: half-turns about x, y, z and a generic rotation.
    for R in (np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0]), np.eye(3)):
        np.testing.assert_allclose(_quat_matrix(*export.matrix_quaternion(R)), R, atol=1e-12)


def test_mcap_round_trips_every_joint_sample(log, mcap_messages):
    n = len(log["time"])
    stamps = [export.stamp(t)[2] for t in log["time"]]
    names = [str(s) for s in log["joint_names"]]
    for topic, values, effort in (("/joint_states", log["q"], log["joint_torque"]),
                                  ("/joint_targets", log["q_target"], None)):
        msgs = mcap_messages[topic]
        assert len(msgs) == n, topic
        assert [t for t, _ in msgs] == stamps
        assert all(_stamp_ns(m.header) == t for t, m in msgs)
        assert all(list(m.name) == names for _, m in msgs)
        np.testing.assert_array_equal(np.array([m.position for _, m in msgs]), values)  # bit for bit
        assert all(len(m.velocity) == 0 for _, m in msgs)
        if effort is None:
            assert all(len(m.effort) == 0 for _, m in msgs)
        else:
            np.testing.assert_array_equal(np.array([m.effort for _, m in msgs]), effort)
    gimbal = mcap_messages["/gimbal_states"]
    assert list(gimbal[0][1].name[:2]) == ["gimbal1_roll", "gimbal1_pitch"]
    positions = np.array([m.position for _, m in gimbal])
    np.testing.assert_array_equal(positions[:, 0::2], log["phi"])
    np.testing.assert_array_equal(positions[:, 1::2], log["theta"])


def test_mcap_base_cog_and_thrust_are_the_log(log, mcap_messages):
    n = len(log["time"])
    poses = mcap_messages["/base/pose"]
    assert len(poses) == n and all(m.header.frame_id == "world" for _, m in poses)
    np.testing.assert_array_equal([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for _, m in poses],
                                  log["base_position"])
    for (_, m), rpy in zip(poses, log["base_rpy"]):
        o = m.pose.orientation
        np.testing.assert_allclose(_quat_matrix(o.x, o.y, o.z, o.w), _rpy_matrix(*rpy), atol=1e-12)
    for topic, key, field in (("/base/velocity", "base_velocity", "vector"), ("/cog/position", "cog_position", "point"),
                              ("/cog/target", "cog_target", "point")):
        got = [[getattr(m, field).x, getattr(m, field).y, getattr(m, field).z] for _, m in mcap_messages[topic]]
        np.testing.assert_array_equal(got, log[key], err_msg=topic)
    assert log["thrust"].shape[1] == 8
    for i in range(8):
        msgs = mcap_messages[f"/rotor{i + 1}/thrust"]
        assert all(m.header.frame_id == f"thrust{i + 1}" for _, m in msgs)
        w = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                       m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for _, m in msgs])
        np.testing.assert_array_equal(w[:, 2], log["thrust"][:, i])
        assert not w[:, [0, 1, 3, 4, 5]].any()


def test_mcap_tf_tree_gives_the_models_link_poses(model, log, mcap_messages):
    # world -> thrust{i} and world -> foot{k} composed from /tf and /tf_static equal the
    # model's poses of those frames at the logged state.
    (_, static), = mcap_messages["/tf_static"]
    static = {t.child_frame_id: (t.header.frame_id, _pose(t.transform.translation, t.transform.rotation))
              for t in static.transforms}
    tf = mcap_messages["/tf"]
    assert len(tf) == len(log["time"])
    for k in np.linspace(0, len(tf) - 1, 6).astype(int):
        edges = dict(static)
        for t in tf[k][1].transforms:
            assert t.child_frame_id not in edges, f"{t.child_frame_id} has two parents"
            edges[t.child_frame_id] = (t.header.frame_id, _pose(t.transform.translation, t.transform.rotation))

        def world_pose(frame):
            T = np.eye(4)
            while frame != "world":
                parent, X = edges[frame]
                T = X @ T
                frame = parent
            return T

        state = model.neutral_state()
        state.base_position = log["base_position"][k]
        state.base_orientation = export.rpy_quaternion(log["base_rpy"][k])
        state.q, state.phi, state.theta = log["q"][k], log["phi"][k], log["theta"][k]
        data = model.compute(state)
        np.testing.assert_allclose(data.rotation_world_base, _rpy_matrix(*log["base_rpy"][k]), atol=1e-12)
        assert set(edges) == set(model.link_names)  # baselink's parent is world
        for name in [*model.rotor_names, *model.foot_names, "battery8", "standoff3"]:
            np.testing.assert_allclose(world_pose(name), data.link_pose_world(model.link_names.index(name)),
                                       atol=1e-12, err_msg=f"row {k}, {name}")


def test_mcap_schemas_are_the_ros2_definitions(mcap_file):
    # Every schema, parsed as ROS 2 message definitions, has the fields of ROS 2's own types.
    pytest.importorskip("rosbags", reason="rosbags is not installed (scripts/install_deps.sh --test)")
    from mcap.reader import make_reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    humble = get_typestore(Stores.ROS2_HUMBLE)
    with open(mcap_file, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = summary.schemas.values()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    names = {s.name for s in schemas}
    assert names == {"tf2_msgs/msg/TFMessage", "sensor_msgs/msg/JointState", "geometry_msgs/msg/PoseStamped",
                     "geometry_msgs/msg/Vector3Stamped", "geometry_msgs/msg/PointStamped",
                     "geometry_msgs/msg/WrenchStamped"}
    for schema in schemas:
        assert schema.encoding == "ros2msg"
        text = schema.data.decode()
        blocks = text.split("=" * 80 + "\n")
        types = get_types_from_msg(blocks[0], schema.name)
        for block in blocks[1:]:
            header, _, body = block.partition("\n")
            assert header.startswith("MSG: ")
            pkg, name = header[5:].split("/")
            types.update(get_types_from_msg(body, f"{pkg}/msg/{name}"))
        for typename, fielddefs in types.items():
            assert fielddefs[1] == humble.fielddefs[typename][1], typename
    assert summary.statistics.message_count == sum(summary.statistics.channel_message_counts.values())
    assert json.loads(metadata["spidar"]["config"])["scenario"] == "seamless"
    assert set(metadata["spidar"]) == {"config", "metrics", "mission"}


def test_rosbag2_round_trips_the_joints_and_the_base(run_dir, log, tmp_path):
    pytest.importorskip("rosbags", reason="rosbags is not installed (scripts/install_deps.sh --test)")
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    bag = tmp_path / "bag"
    assert cli.main(["--quiet", "export", str(run_dir), "--rosbag2", str(bag)]) == 0
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    got = {}
    with Reader(bag) as reader:
        for connection, timestamp, raw in reader.messages():
            got.setdefault(connection.topic, []).append((timestamp, typestore.deserialize_cdr(raw, connection.msgtype)))
        assert reader.message_count == sum(len(v) for v in got.values())
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    # /tf_static is latched (a late subscriber still gets it); the streams are not
    assert [q.durability.name for q in qos["/tf_static"]] == ["TRANSIENT_LOCAL"]
    assert qos["/joint_states"] == []
    n = len(log["time"])
    joints = got["/joint_states"]
    assert [t for t, _ in joints] == [export.stamp(t)[2] for t in log["time"]]
    np.testing.assert_array_equal(np.array([m.position for _, m in joints]), log["q"])
    np.testing.assert_array_equal(np.array([m.effort for _, m in joints]), log["joint_torque"])
    poses = got["/base/pose"]
    assert len(poses) == n
    np.testing.assert_array_equal([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for _, m in poses],
                                  log["base_position"])
    quats = np.array([[m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w]
                      for _, m in poses])
    np.testing.assert_array_equal(quats, export.rpy_quaternion(log["base_rpy"]))
    base = [m.transforms[0] for _, m in got["/tf"]]
    assert all((t.header.frame_id, t.child_frame_id) == ("world", "baselink") for t in base)
    np.testing.assert_array_equal([[t.transform.translation.x, t.transform.translation.y, t.transform.translation.z]
                                   for t in base], log["base_position"])


def test_export_errors_name_what_is_missing(run_dir, tmp_path, monkeypatch, capsys):
    with pytest.raises(SystemExit, match="give --mcap FILE and/or --rosbag2 DIR"):
        cli.main(["export", str(run_dir)])
    with pytest.raises(SystemExit, match="has no log.npz"):
        cli.main(["export", str(tmp_path), "--mcap", str(tmp_path / "x.mcap")])
    monkeypatch.setitem(sys.modules, "mcap_ros2.writer", None)  # as if the package were not installed
    with pytest.raises(SystemExit, match=r"^spidar export: MCAP export needs the Python package mcap-ros2-support: "
                                         r"pip install mcap-ros2-support$"):
        cli.main(["export", str(run_dir), "--mcap", str(tmp_path / "x.mcap")])
    monkeypatch.setitem(sys.modules, "rosbags.rosbag2", None)
    with pytest.raises(SystemExit, match=r"needs the Python package rosbags: pip install 'rosbags>=0.11' \(Python 3.10 or later\)$"):
        cli.main(["export", str(run_dir), "--rosbag2", str(tmp_path / "bag")])


def test_export_refuses_another_robots_log(run_dir, tmp_path):
    variant = next(v for v in VARIANTS if v.name == "spidar_3legs.urdf")
    with pytest.raises(SystemExit, match="are not those of"):
        cli.main(["export", str(run_dir), "--mcap", str(tmp_path / "x.mcap"), "--urdf", str(variant)])
