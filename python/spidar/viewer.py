"""A run replayed in 3D in the browser: one self-contained HTML file (MeshCat's viewer).

    from spidar import experiments, viewer
    result = experiments.run("leg_lift")
    viewer.view(result, "leg_lift.html")         # or: spidar view RUN_DIR

The page draws the robot from the URDF's <visual> shapes at link poses that the model
recomputes from the log (base pose, q, phi, theta), each rotor's thrust as an arrow along
its thrust axis scaled by its force, the ground forces on the feet, the CoG (red) and its
target (green), the floor, and the current gait phase (or mode). A time slider, play/pause
and speed control it; `file.html#t=12.5` opens it at t = 12.5 s (`#t=12.5&play=1` plays, `&follow=1` keeps the camera on the torso).

The helpers here (`robot_visuals`, `replay_frames`, `link_poses`) are shared with
`spidar.snapshots`.
"""
import base64
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core, cli_args, load_model
from . import terrain as terrain_tables
from .rotations import matrix_quaternion, rpy_matrix, rpy_quaternion  # noqa: F401  (viewer.rpy_matrix: tests)

# GaitPhase of cpp/include/spidar/gait/creeping_gait.hpp, by its int value in the log.
GAIT_PHASES = ("stand", "lift leg", "swing leg", "lower leg", "torso shift", "gait done",
               "unload foot", "load foot")
MODES = ("terrestrial", "aerial")
THRUST_SCALE = 0.01    # m of arrow per N (hover thrust ~18.6 N: 0.19 m)
CONTACT_SCALE = 0.01   # m of arrow per N (a standing foot carries ~20-40 N)


@dataclass
class Visual:
    """One primitive of the URDF, attached to a moving body (a link reached by a joint
    that is not fixed): shape 'box' (size: 3 edges), 'cylinder' (radius, length along z)
    or 'sphere' (radius); `origin` (4, 4) in the body frame; rgba colour."""
    body: str
    shape: str
    size: tuple
    origin: np.ndarray
    rgba: tuple


def robot_visuals(urdf_text):
    """The <visual> shapes of a URDF (text), as model_visuals gives them."""
    return model_visuals(_core.RobotModel.from_string(urdf_text))


def model_visuals(model):
    """The <visual> shapes of the robot's description (parsed once, in C++), each moved onto its
    moving body through the fixed joints above it, so a replay only needs the poses of the
    moving bodies."""
    d = model.description
    visuals = []
    for link in d.links:
        body, offset = link, np.eye(4)
        while body.parent_joint >= 0 and d.joints[body.parent_joint].fixed:
            joint = d.joints[body.parent_joint]
            offset = joint.origin @ offset
            body = d.links[joint.parent_link]
        for v in link.visuals:
            visuals.append(Visual(body.name, v.type, tuple(v.size), offset @ v.pose, tuple(float(c) for c in v.rgba)))
    return visuals


def replay_frames(log, fps=25.0, max_frames=2500):
    """Row indices of the log to draw: one per 1/fps seconds, at most max_frames (spread
    evenly), always the first and last row."""
    t = np.asarray(log["time"], dtype=float)
    if t.size == 0:
        raise ValueError("the log has no rows")
    if isinstance(fps, bool) or not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps = {fps!r} must be a positive, finite number of frames per simulated second")
    n = int(min(max_frames, max(2, math.floor((t[-1] - t[0]) * fps) + 1)))
    grid = np.linspace(t[0], t[-1], n)
    rows = np.unique(np.clip(np.searchsorted(t, grid), 0, t.size - 1))
    return rows


def state_at(model, log, row):
    """The RobotState of one log row (base pose from base_position and base_rpy)."""
    return _core.RobotState(np.asarray(log["base_position"][row], dtype=float),
                            rpy_quaternion(log["base_rpy"][row]),
                            np.asarray(log["q"][row], dtype=float),
                            np.asarray(log["phi"][row], dtype=float),
                            np.asarray(log["theta"][row], dtype=float))


def check_log(model, log):
    """Refuse a log of another robot (joint names or rotor count differ)."""
    names = [str(n) for n in log.get("joint_names", model.joint_names)]
    if names != list(model.joint_names) or np.shape(log["phi"])[1] != model.num_rotors:
        raise ValueError(f"the log's robot ({len(names)} joints, {np.shape(log['phi'])[1]} rotors) is not "
                         f"{model.source} ({model.num_joints} joints, {model.num_rotors} rotors): pass its URDF")


def link_poses(model, log, rows, bodies):
    """Poses of `bodies` (link names) at the log rows: (n, len(bodies), 4, 4) in W, and the
    feet's contact points (n, N_c, 3) in W."""
    index = {name: k for k, name in enumerate(model.link_names)}
    missing = [b for b in bodies if b not in index]
    if missing:
        raise ValueError(f"links {missing} are not in {model.source}")
    ids = [index[b] for b in bodies]
    poses = np.empty((len(rows), len(ids), 4, 4))
    feet = np.empty((len(rows), model.num_feet, 3))
    for f, row in enumerate(rows):
        data = model.compute(state_at(model, log, row))
        for k, i in enumerate(ids):
            poses[f, k] = data.link_pose_world(i)
        feet[f] = data.contact_position_world
    return poses, feet


def phase_labels(log):
    """(per-row label index, label names): the log's `phase` and `phase_names` when it has
    them, else the gait phase while a gait runs and the mode otherwise."""
    n = len(log["time"])
    if "phase" in log and "phase_names" in log:
        names = [str(s) for s in np.asarray(log["phase_names"]).ravel()]
        idx = np.asarray(log["phase"], dtype=int).ravel()
        return np.where((idx >= 0) & (idx < len(names)), idx, len(names)), names + ["-"]
    mode = np.asarray(log["mode"], dtype=int).ravel() if "mode" in log else np.zeros(n, int)
    names = [f"{m}" for m in MODES] + [f"terrestrial: {p}" for p in GAIT_PHASES]
    label = np.clip(mode, 0, 1)
    if "gait_phase" in log:
        gp = np.asarray(log["gait_phase"], dtype=int).ravel()
        walking = (gp >= 0) & (gp < len(GAIT_PHASES)) & (mode == 0)
        label = np.where(walking, len(MODES) + gp, label)
    return label, names


def _b64(array):
    return base64.b64encode(np.ascontiguousarray(array, dtype="<f4").tobytes()).decode("ascii")


def _meshcat_js():
    """The compiled MeshCat viewer (three.js and the scene tree) that the meshcat wheel ships."""
    import importlib.util

    spec = importlib.util.find_spec("meshcat")
    js = Path(spec.origin).parent / "viewer" / "dist" / "main.min.js" if spec and spec.origin else None
    if js is None or not js.is_file():
        raise ImportError("the replay needs MeshCat's viewer: pip install meshcat (or pip install 'spidar-testbed[viz]')")
    return js.read_text(encoding="utf-8")


TERRAIN_SPACING = 0.04  # m between the terrain mesh's samples


def terrain_grid(ground, xs, ys):
    """(X, Y, Z): a terrain map's heights on the grid of the x values xs by the y values ys
    (-inf where nothing is); the replay's mesh and the snapshots' patches both draw from it."""
    X, Y = np.meshgrid(xs, ys)
    return X, Y, np.asarray(ground.heights(X.ravel(), Y.ravel()), dtype=float).reshape(X.shape)


def terrain_mesh(ground, lo, hi, spacing=TERRAIN_SPACING, plane=False):
    """The top surface of a terrain map over the x-y box lo-hi as a triangle mesh: (vertices
    (N, 3), faces (M, 3) int), sampled every `spacing` m; where nothing is (a gap) no triangle,
    and with `plane` none where the surface is the floor z = 0 (the floor draws it)."""
    xs = np.arange(lo[0], hi[0] + 0.5 * spacing, spacing)
    ys = np.arange(lo[1], hi[1] + 0.5 * spacing, spacing)
    X, Y, Z = (a.ravel() for a in terrain_grid(ground, xs, ys))
    vertices = np.column_stack([X, Y, np.where(np.isfinite(Z), Z, 0.0)])
    i, j = np.meshgrid(np.arange(len(ys) - 1), np.arange(len(xs) - 1), indexing="ij")
    a = (i * len(xs) + j).ravel()
    quads = np.stack([a, a + 1, a + 1 + len(xs), a + len(xs)], axis=1)
    quads = quads[np.isfinite(Z)[quads].all(axis=1)]
    if plane:
        quads = quads[(np.abs(Z[quads]) > 1e-9).any(axis=1)]
    faces = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    used, faces = np.unique(faces, return_inverse=True)  # only the vertices a triangle uses
    return vertices[used], faces.reshape(-1, 3).astype(np.int64)


def _meta_terrain(meta, where):
    """The Terrain of a run's meta (its [terrain] table), or None (the floor)."""
    table = (meta or {}).get("terrain")
    return terrain_tables.from_table(table, where) if table else None


def run_terrain(run_dir):
    """The terrain a saved run stood on (the [terrain] of its config.json), or None (the floor)."""
    path = Path(run_dir) / "config.json"
    return _meta_terrain(json.loads(path.read_text()).get("meta"), f"{path}: [terrain]") if path.is_file() else None


def result_terrain(result):
    """The terrain a RunResult ran on (its meta's [terrain] table), or None (the floor)."""
    return _meta_terrain(result.meta, "[terrain]")


_TYPED = {"Float32Array": np.float32, "Uint32Array": np.uint32, "Uint16Array": np.uint16, "Uint8Array": np.uint8}


def _plain_arrays(node):
    """A lowered MeshCat command with its binary arrays (msgpack extensions) as JSON lists
    (three.js builds the same typed arrays from them); positions to 0.1 mm."""
    if isinstance(node, dict):
        if "array" in node and node.get("type") in _TYPED and hasattr(node["array"], "data"):
            values = np.frombuffer(node["array"].data, dtype=_TYPED[node["type"]])
            out = np.round(values.astype(float), 4).tolist() if node["type"] == "Float32Array" else values.tolist()
            return {**node, "array": out}
        return {k: _plain_arrays(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_plain_arrays(v) for v in node]
    return node


def _scene_commands(visuals, bodies, n_rotors, n_feet, ground=None, plane=True):
    """MeshCat set_object/set_transform commands of the static scene (as JSON-able dicts);
    `ground` (vertices, faces) a terrain's mesh, `plane` whether the floor z = 0 is there."""
    import warnings

    with warnings.catch_warnings():   # meshcat's server module, unused here, imports a deprecated zmq API
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.geometry as g
        from meshcat.commands import SetObject, SetTransform
        from meshcat.path import Path as MPath

    def path(p):
        return MPath(tuple(s for s in p.split("/") if s))

    def material(rgba, **kw):
        colour = int(rgba[0] * 255) << 16 | int(rgba[1] * 255) << 8 | int(rgba[2] * 255)
        return g.MeshLambertMaterial(color=colour, opacity=float(rgba[3]), **kw)

    # MeshCat's cylinders run along y, URDF's along z.
    y_to_z = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)
    cmds = []
    counts = {}
    for v in visuals:
        k = counts.get(v.body, 0)
        counts[v.body] = k + 1
        p = path(f"spidar/robot/{v.body}/v{k}")
        if v.shape == "box":
            geom, T = g.Box(list(v.size)), v.origin
        elif v.shape == "cylinder":
            geom, T = g.Cylinder(v.size[1], v.size[0]), v.origin @ y_to_z
        else:
            geom, T = g.Sphere(v.size[0]), v.origin
        cmds.append(SetObject(geom, material(v.rgba), p).lower())
        cmds.append(SetTransform(T, p).lower())

    def arrow(base, rgba, radius):
        # A unit-length shaft along z (scaled per frame) and a head moved to its tip.
        shaft = SetObject(g.Cylinder(1.0, radius), material(rgba), path(f"{base}/shaft/body"))
        head = SetObject(g.Cylinder(0.05, radiusTop=0.0, radiusBottom=2.2 * radius), material(rgba),
                         path(f"{base}/head/body"))
        up = y_to_z.copy()
        up[2, 3] = 0.5
        tip = y_to_z.copy()
        tip[2, 3] = 0.025
        return [shaft.lower(), SetTransform(up, path(f"{base}/shaft/body")).lower(),
                head.lower(), SetTransform(tip, path(f"{base}/head/body")).lower()]

    for i in range(n_rotors):
        cmds += arrow(f"spidar/thrust_arrow/{i}", (0.95, 0.45, 0.05, 1.0), 0.008)
    for c in range(n_feet):
        cmds += arrow(f"spidar/contact_arrow/{c}", (0.55, 0.1, 0.65, 1.0), 0.01)
    cmds.append(SetObject(g.Sphere(0.03), material((0.9, 0.1, 0.1, 1.0)), path("spidar/cog")).lower())
    cmds.append(SetObject(g.Sphere(0.03), material((0.1, 0.75, 0.2, 0.6)), path("spidar/cog_target")).lower())
    if ground is not None:
        mesh = g.TriangularMeshGeometry(*ground)
        cmd = SetObject(mesh, material((0.72, 0.7, 0.62, 1.0), side=2), path("spidar/terrain")).lower()
        cmds.append(_plain_arrays(cmd))
    if not plane:
        return cmds
    # The floor (top at z = 0) with a 0.5 m grid of thin lines on it, so the walk shows.
    for k, x in enumerate(np.arange(-4.0, 4.01, 0.5)):
        for axis, size in (("x", [8.0, 0.006, 0.002]), ("y", [0.006, 8.0, 0.002])):
            line = f"spidar/floor_grid/{axis}{k}"
            T = np.eye(4)
            T[:3, 3] = (0.0, x, 0.0) if axis == "x" else (x, 0.0, 0.0)
            cmds.append(SetObject(g.Box(size), material((0.45, 0.45, 0.45, 1.0)), path(line)).lower())
            cmds.append(SetTransform(T, path(line)).lower())
    floor = SetObject(g.Box([16.0, 16.0, 0.004]), material((0.92, 0.92, 0.88, 1.0)), path("spidar/floor"))
    cmds.append(floor.lower())
    cmds.append(SetTransform(np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.0025], [0, 0, 0, 1.0]]),
                             path("spidar/floor")).lower())
    return cmds


PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{title}</title>
<style>
 body {{ margin: 0; font-family: sans-serif; }}
 #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
 #bar {{ position: fixed; left: 0; right: 0; bottom: 0; padding: 6px 10px; background: rgba(255,255,255,0.85);
        display: flex; gap: 10px; align-items: center; font-size: 14px; }}
 #slider {{ flex: 1; }}
 #label {{ position: fixed; left: 10px; top: 8px; font-size: 16px; background: rgba(255,255,255,0.8);
          padding: 4px 8px; border-radius: 4px; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="label"><b>{title}</b> &nbsp; t = <span id="time">0.00</span> s &nbsp; <span id="phase"></span><br>
<small>thrust arrows {thrust_scale} m/N (orange), ground forces {contact_scale} m/N (purple),
CoG (red) and its target (green)</small></div>
<div id="bar"><button id="play">play</button>
<select id="speed"><option>0.5</option><option selected>1</option><option>2</option><option>5</option><option>10</option></select>x
<input id="slider" type="range" min="0" max="{last}" value="0" step="1">
<label><input id="follow" type="checkbox"> follow</label></div>
<script>{meshcat_js}</script>
<script>
const REPLAY = {replay};
function f32(b64) {{
  const bytes = Uint8Array.from(atob(b64), c => c.charCodeAt(0));
  return new Float32Array(bytes.buffer);
}}
const times = f32(REPLAY.time), poses = f32(REPLAY.poses), thrust = f32(REPLAY.thrust),
      feet = f32(REPLAY.feet), contact = f32(REPLAY.contact), cog = f32(REPLAY.cog),
      cogTarget = f32(REPLAY.cog_target), label = f32(REPLAY.label);
const nb = REPLAY.bodies.length, nr = REPLAY.rotors.length, nc = REPLAY.n_feet, nf = times.length;
const viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
viewer.set_property(["Grid"], "visible", false);
viewer.set_property(["Axes"], "visible", false);
REPLAY.commands.forEach(c => viewer.handle_command(c));
viewer.set_transform(["Cameras", "default"], REPLAY.camera_target);
viewer.set_property(["Cameras", "default", "rotated", "<object>"], "position", REPLAY.camera_position);

function pq(x, y, z, qx, qy, qz, qw, sz) {{  // column-major 4x4 of a pose, z axis scaled by sz
  const xx = qx * qx, yy = qy * qy, zz = qz * qz, xy = qx * qy, xz = qx * qz, yz = qy * qz,
        wx = qw * qx, wy = qw * qy, wz = qw * qz;
  return [1 - 2 * (yy + zz), 2 * (xy + wz), 2 * (xz - wy), 0,
          2 * (xy - wz), 1 - 2 * (xx + zz), 2 * (yz + wx), 0,
          sz * 2 * (xz + wy), sz * 2 * (yz - wx), sz * (1 - 2 * (xx + yy)), 0, x, y, z, 1];
}}
function along(p, v, scale) {{  // an arrow from point p along vector v: its frame, length
  const n = Math.hypot(v[0], v[1], v[2]);
  if (n < 1e-9) return [pq(p[0], p[1], p[2], 0, 0, 0, 1, 1e-6), 0];
  const ux = v[0] / n, uy = v[1] / n, uz = v[2] / n;     // quaternion turning z onto u
  let qx = -uy, qy = ux, qz = 0, qw = 1 + uz;
  if (qw < 1e-9) {{ qx = 1; qy = 0; qw = 0; }}
  const m = Math.hypot(qx, qy, qz, qw);
  return [[qx / m, qy / m, qz / m, qw / m], n * scale];
}}
function setArrow(base, p, q, len) {{
  const l = Math.max(len, 1e-6);
  viewer.set_transform(base.concat(["shaft"]), pq(p[0], p[1], p[2], q[0], q[1], q[2], q[3], l));
  const c = pq(0, 0, 0, q[0], q[1], q[2], q[3], 1);
  viewer.set_transform(base.concat(["head"]), pq(p[0] + c[8] * l, p[1] + c[9] * l, p[2] + c[10] * l,
                                                 q[0], q[1], q[2], q[3], len > 1e-4 ? 1 : 1e-6));
}}
function show(f) {{
  f = Math.max(0, Math.min(nf - 1, f | 0));
  for (let b = 0; b < nb; ++b) {{
    const o = (f * nb + b) * 7;
    viewer.set_transform(["spidar", "robot", REPLAY.bodies[b]],
      pq(poses[o], poses[o + 1], poses[o + 2], poses[o + 3], poses[o + 4], poses[o + 5], poses[o + 6], 1));
  }}
  for (let i = 0; i < nr; ++i) {{
    const o = (f * nb + REPLAY.rotors[i]) * 7;
    setArrow(["spidar", "thrust_arrow", String(i)], [poses[o], poses[o + 1], poses[o + 2]],
             [poses[o + 3], poses[o + 4], poses[o + 5], poses[o + 6]], thrust[f * nr + i] * REPLAY.thrust_scale);
  }}
  for (let c = 0; c < nc; ++c) {{
    const o = (f * nc + c) * 3;
    const v = [contact[o], contact[o + 1], contact[o + 2]];
    const a = along([0, 0, 0], v, REPLAY.contact_scale);
    setArrow(["spidar", "contact_arrow", String(c)], [feet[o], feet[o + 1], feet[o + 2]],
             a[1] > 0 ? a[0] : [0, 0, 0, 1], a[1]);
  }}
  if (document.getElementById("follow").checked) {{   // orbit around the torso
    const o = f * nb * 7;
    viewer.set_transform(["Cameras", "default"], pq(poses[o], poses[o + 1], poses[o + 2], 0, 0, 0, 1, 1));
  }}
  viewer.set_transform(["spidar", "cog"], pq(cog[3 * f], cog[3 * f + 1], cog[3 * f + 2], 0, 0, 0, 1, 1));
  viewer.set_transform(["spidar", "cog_target"],
                       pq(cogTarget[3 * f], cogTarget[3 * f + 1], cogTarget[3 * f + 2], 0, 0, 0, 1, 1));
  document.getElementById("time").textContent = times[f].toFixed(2);
  document.getElementById("phase").textContent = REPLAY.labels[label[f]] || "";
  document.getElementById("slider").value = f;
  viewer.set_dirty();
  current = f;
}}
function frameAt(t) {{
  let lo = 0, hi = nf - 1;
  while (lo < hi) {{ const mid = (lo + hi) >> 1; if (times[mid] < t) lo = mid + 1; else hi = mid; }}
  return lo;
}}
let current = 0, playing = false, clock = null;
const params = new URLSearchParams((location.hash || "").replace(/^#/, "") || location.search.slice(1));
show(params.has("t") ? frameAt(parseFloat(params.get("t"))) : 0);
document.getElementById("slider").addEventListener("input", e => show(parseInt(e.target.value)));
document.getElementById("follow").addEventListener("change", e => {{
  if (!e.target.checked) viewer.set_transform(["Cameras", "default"], REPLAY.camera_target);
  show(current);
}});
if (params.get("follow") === "1") {{ document.getElementById("follow").checked = true; show(current); }}
function tick(now) {{
  if (!playing) return;
  const speed = parseFloat(document.getElementById("speed").value);
  if (clock !== null) {{
    const t = times[current] + speed * (now - clock) / 1000;
    let f = frameAt(t);
    if (f >= nf - 1) {{ f = nf - 1; playing = false; document.getElementById("play").textContent = "play"; }}
    if (f !== current || !playing) show(f);
    if (times[f] <= t) clock = now - 1000 * (t - times[f]) / speed; else clock = now;
  }} else clock = now;
  requestAnimationFrame(tick);
}}
document.getElementById("play").addEventListener("click", () => {{
  playing = !playing;
  document.getElementById("play").textContent = playing ? "pause" : "play";
  if (playing) {{ if (current >= nf - 1) show(0); clock = null; requestAnimationFrame(tick); }}
}});
if (params.get("play") === "1") document.getElementById("play").click();
</script></body></html>
"""


def write_replay(log, path, model=None, title="spidar run", fps=25.0, max_frames=2500, terrain=None):
    """Write the replay of `log` (a run's log dict or a loaded log.npz) to the HTML file
    `path` for `model` (default: the shipped SPIDAR), on `terrain` (a spidar Terrain; default:
    the floor). Returns the path."""
    model = model or load_model()
    log = {k: log[k] for k in log.keys()} if not isinstance(log, dict) else log
    check_log(model, log)
    visuals = model_visuals(model)
    rotor_links = list(model.rotor_names)
    bodies = sorted({v.body for v in visuals} | set(rotor_links) | {model.link_names[0]},
                    key=list(model.link_names).index)
    rows = replay_frames(log, fps, max_frames)
    poses, feet = link_poses(model, log, rows, bodies)
    pos_quat = np.concatenate([poses[..., :3, 3], matrix_quaternion(poses[..., :3, :3])], axis=-1)
    nc = model.num_feet
    n = len(log["time"])
    contact = np.asarray(log.get("contact_force", np.zeros((n, 3 * nc))), dtype=float)[rows].reshape(len(rows), nc, 3)
    cog = np.asarray(log.get("cog_position", log["base_position"]), dtype=float)
    cog_target = np.asarray(log.get("cog_target", cog), dtype=float)  # logs without these draw them on the base
    label, names = phase_labels(log)
    base = np.asarray(log["base_position"], dtype=float)
    centre = base.mean(axis=0)
    target = np.eye(4)
    target[:3, 3] = [centre[0], centre[1], max(0.3, 0.5 * (base[:, 2].min() + base[:, 2].max()))]
    replay = {
        "time": _b64(np.asarray(log["time"])[rows]),
        "bodies": bodies,
        "rotors": [bodies.index(r) for r in rotor_links],
        "n_feet": nc,
        "poses": _b64(pos_quat),
        "thrust": _b64(np.asarray(log["thrust"])[rows]),
        "feet": _b64(feet),
        "contact": _b64(contact),
        "cog": _b64(cog[rows]),
        "cog_target": _b64(cog_target[rows]),
        "label": _b64(label[rows]),
        "labels": names,
        "thrust_scale": THRUST_SCALE,
        "contact_scale": CONTACT_SCALE,
        # MeshCat's camera node: its origin is the orbit centre; the camera sits in a y-up
        # frame under it (x, y, z) -> world (x, -z, y).
        "camera_target": list(target.T.ravel()),
        "camera_position": [1.7, 0.55, 1.3],
        "commands": _scene_commands(visuals, bodies, model.num_rotors, nc, *_ground(terrain, base)),
    }
    html = PAGE.format(title=title, thrust_scale=THRUST_SCALE, contact_scale=CONTACT_SCALE,
                       last=len(rows) - 1, meshcat_js=_meshcat_js(),
                       replay=json.dumps(replay, separators=(",", ":")))
    path = Path(path)
    path.write_text(html, encoding="utf-8")
    return path


def _ground(terrain, base):
    """(terrain mesh or None, floor there) of a replay: the terrain's top surface over the
    base's path and 2 m around it."""
    if terrain is None:
        return None, True
    ground = _core.TerrainMap(terrain)
    if ground.flat:
        return None, True
    lo, hi = base[:, :2].min(axis=0) - 2.0, base[:, :2].max(axis=0) + 2.0
    return terrain_mesh(ground, lo, hi, plane=bool(terrain.plane)), bool(terrain.plane)


# What a replay reads of a log; a log.npz without them is not a run's.
REPLAY_KEYS = ("time", "mode", "phase", "phase_names", "gait_phase", "base_position", "base_rpy", "q", "phi", "theta",
               "thrust")


def load_stream(path, max_rows=None):
    """The log of a streamed run (a spidar.logstream stream: every chunk written, even of a
    killed run) as a dict of arrays a replay can draw; `max_rows`: the rows read at most, spread
    evenly (a day-long stream need not be read whole)."""
    from . import logstream

    header = logstream.file_metadata(path)
    table = logstream.read(path)
    if max_rows and table.num_rows > max_rows:
        table = table.take(np.linspace(0, table.num_rows - 1, max_rows).round().astype(int))
    log = logstream.to_log(table)
    if not len(log.get("time", ())):
        raise ValueError(f"{path}: the stream has no rows yet")
    phases = header.get("phases") or []
    names = [p.get("label") or p.get("type") for p in phases]
    if log.get("phase") is not None and len(log["phase"]):  # a stream cut short: its phases from the rows
        names += [f"phase {i}" for i in range(len(names), int(np.max(log["phase"])) + 1)]
    log["phase_names"] = np.array(names or ["run"])
    log["joint_names"] = np.array(header.get("joint_names") or [])
    missing = [k for k in REPLAY_KEYS if k not in log]
    if missing:
        raise ValueError(f"{path}: not the stream of a spidar run (no {', '.join(missing)})")
    return log


def load_log(run_dir):
    """The log of a run directory (its log.npz, else its streamed log.parquet) as a dict of
    arrays; a file that is not a run's log (truncated, empty, foreign) raises ValueError naming it."""
    path = Path(run_dir) / "log.npz"
    if not path.exists() and (Path(run_dir) / "log.parquet").exists():
        return load_stream(Path(run_dir) / "log.parquet", max_rows=25000)
    try:
        with np.load(path, allow_pickle=False) as data:
            log = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as err:
        raise ValueError(f"{path}: not a readable log.npz ({type(err).__name__}: {err})") from None
    missing = [k for k in REPLAY_KEYS if k not in log]
    if missing:
        raise ValueError(f"{path}: not the log of a spidar run (no {', '.join(missing)}); "
                         f"'spidar run --out DIR' writes DIR/log.npz")
    return log


def view(result, path=None, model=None, **kwargs):
    """Write the replay of a run: a RunResult, a log dict, or a run directory (with
    log.npz; the file goes beside it as replay.html by default). Returns the HTML path."""
    if isinstance(result, (str, Path)):
        run_dir = Path(result)
        log, title = load_log(run_dir), run_dir.name
        path = path or run_dir / "replay.html"
        kwargs.setdefault("terrain", run_terrain(run_dir))
    elif isinstance(result, dict):
        log, title = result, "spidar run"
        path = path or "replay.html"
    else:
        log, title = result.log, result.scenario.replace("_", " ")
        path = path or f"{result.scenario}_replay.html"
        kwargs.setdefault("terrain", result_terrain(result))
    kwargs.setdefault("title", title)
    return write_replay(log, path, model, **kwargs)


def add_subcommand(sub):
    """`spidar view RUN_DIR [--out FILE] [--urdf URDF]` on the CLI's subparsers."""
    p = sub.add_parser("view", help="write a run's 3D replay (one HTML file) from RUN_DIR/log.npz "
                                    "(or its streamed log.parquet)")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a directory written by 'spidar run'")
    p.add_argument("--out", default=None, help="HTML file (default RUN_DIR/replay.html)")
    p.add_argument("--urdf", default=None, help="the run's URDF (default: the shipped SPIDAR)")
    p.add_argument("--fps", type=cli_args.positive_float, default=25.0,
                   help="frames per simulated second (default 25)")
    p.set_defaults(func=_cmd_view)


def _cmd_view(args):
    run = Path(args.run_dir)
    if not (run / "log.npz").is_file() and not (run / "log.parquet").exists():
        raise SystemExit(f"spidar view: {args.run_dir} has no log.npz (nor a streamed log.parquet)")
    try:
        path = view(args.run_dir, args.out, load_model(args.urdf), fps=args.fps)
    except (ValueError, ImportError, FileNotFoundError) as err:
        raise SystemExit(f"spidar view: {err}")
    from .verbosity import logger

    logger.info(f"wrote {path}: open it in a browser (file.html#t=SECONDS opens it at a time)")
    return 0
