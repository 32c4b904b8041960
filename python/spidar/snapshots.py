"""Snapshot figures of a run, like the paper's photo series (Figs. 6, 8 and 10): the robot
drawn from its URDF <visual> shapes at the moments that matter, with its thrust arrows.

    from spidar import experiments, snapshots
    r = experiments.run("leg_lift")
    moments = snapshots.default_moments("leg_lift", r.log)   # [(time, label), ...]
    snapshots.write_snapshots(r.log, "leg_lift_snapshots.png", None, moments)

`write_video` renders the same drawing frame by frame to an mp4 (needs imageio-ffmpeg,
whose wheel carries its own ffmpeg; no display); `render_frame` draws one row into an RGB
array (the Gymnasium environments' "rgb_array" render mode).
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from . import _core, load_model  # noqa: E402
from . import viewer  # noqa: E402

# GaitPhase values in the log's gait_phase (cpp/include/spidar/gait/creeping_gait.hpp).
SWING, TORSO_SHIFT = 2, 4
THRUST_SCALE = 0.01    # m of arrow per N, as in the replay
CONTACT_SCALE = 0.01


FLOOR = (0.6, 0.6, 0.55, 0.25)
TERRAIN_GRID = 48  # samples of the terrain's top surface per side of the view


def _surface(ground, lo, hi, n):
    """(X, Y, Z): the terrain map's heights on an n x n grid over the view's x-y box (-inf
    where nothing is)."""
    return viewer.terrain_grid(ground, np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n))


def _terrain_quads(ground, lo, hi, n=TERRAIN_GRID):
    """The terrain's top surface over the view: its quads (M, 4, 3) and their colours (M, 4),
    shaded by height (a step's face is the quads that climb it); none over a gap."""
    X, Y, Z = _surface(ground, lo, hi, n)
    corners = np.stack([X, Y, Z], axis=-1)
    quads = np.stack([corners[:-1, :-1], corners[:-1, 1:], corners[1:, 1:], corners[1:, :-1]], axis=2)
    quads = quads[np.isfinite(quads[..., 2]).all(axis=-1)]
    finite = Z[np.isfinite(Z)]
    z_lo, z_hi = (finite.min(), finite.max()) if finite.size else (0.0, 0.0)
    shade = 0.75 + 0.25 * (quads[..., 2].mean(axis=-1) - z_lo) / max(z_hi - z_lo, 1e-9)
    colours = np.column_stack([np.outer(shade, FLOOR[:3]), np.full(len(quads), 0.55)])
    return quads, colours


def _segment_middle(mask, t):
    """Time in the middle of the first run of True in mask, or None."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return None
    start = idx[0]
    stop = start
    while stop + 1 < mask.size and mask[stop + 1]:
        stop += 1
    return float(t[(start + stop) // 2])


def _scalar(log, key):
    return float(np.asarray(log[key])) if key in log else -1.0


MOMENTS = ("transformation", "start_middle_end", "leg_lift", "gait", "phases")


def default_moments(strategy, log):
    """[(time, label)] of the moments to draw, chosen from a run's log by `strategy` (a preset
    file's [preset] snapshots, spidar.presets): "transformation" (extended, mid-way, standing,
    extended again), "start_middle_end", "leg_lift" (the foot unloaded, the leg up, the
    touchdown), "gait" (a leg moving, the torso shift, the takeoff and the flight), "phases"
    (the middle of each phase and each touchdown). Moments the run did not reach are left out."""
    if strategy not in MOMENTS:
        raise ValueError(f"snapshots = {strategy!r} must be one of {', '.join(MOMENTS)}")
    t = np.asarray(log["time"], dtype=float)
    q = np.asarray(log["q"], dtype=float)
    moments = [(float(t[0]), "start")]
    if strategy == "transformation":
        # Joint progress from the first pose: extended, mid-way, standing, and back.
        motion = np.linalg.norm(q - q[0], axis=1)
        peak = motion.max()
        if peak > 1e-3:
            moments = [(float(t[0]), "extended")]
            k_mid = int(np.argmax(motion >= 0.5 * peak))
            moments.append((float(t[k_mid]), "mid-way"))
            moments.append((_segment_middle(motion >= 0.99 * peak, t), "standing"))
            later = np.flatnonzero((motion <= 0.05 * peak) & (t > moments[-1][0]))
            if later.size:
                moments.append((float(t[later[0]]), "extended again"))
        else:
            moments = [(float(t[0]), "extended")]
    elif strategy == "start_middle_end":
        moments = [(float(t[0]), "start"), (float(t[len(t) // 2]), "hover"), (float(t[-1]), "end")]
    elif strategy == "leg_lift":
        stance = np.asarray(log["stance"], dtype=int)
        lifted = stance.min(axis=0) == 0
        moments = [(float(t[0]), "standing")]
        if lifted.any():
            leg = int(np.flatnonzero(lifted)[0])
            up = stance[:, leg] == 0
            first = int(np.flatnonzero(up)[0])
            if first > 0:
                moments.append((float(t[first - 1]), "foot unloaded"))
            # The leg's highest pose: where its joints are farthest from the start.
            motion = np.linalg.norm(q - q[0], axis=1)
            k = int(np.argmax(np.where(up, motion, -1.0)))
            moments.append((float(t[k]), f"leg {leg + 1} up"))
        touchdown = _scalar(log, "touchdown_time")
        if touchdown > 0:
            moments.append((touchdown, "touchdown"))
    elif strategy == "gait":
        phase = np.asarray(log.get("gait_phase", np.full(t.size, -1)), dtype=int)
        stance = np.asarray(log["stance"], dtype=int)
        moments = [(float(t[0]), "standing")]
        # The paper's Fig. 10: the front-left leg (foot 1) moving, the torso, the rear-left
        # leg (foot 2), then the flight.
        for foot, label in ((0, "front-left leg"), (None, "torso shift"), (1, "rear-left leg")):
            if foot is None:
                when = _segment_middle(phase == TORSO_SHIFT, t)
            elif foot < stance.shape[1]:
                when = _segment_middle((phase == SWING) & (stance[:, foot] == 0), t)
            else:
                when = None
            if when is not None:
                moments.append((when, label))
        takeoff = _scalar(log, "takeoff_time")
        if takeoff >= 0:
            moments.append((takeoff, "takeoff"))
            aerial = np.asarray(log["mode"]) == 1
            if aerial.any():
                moments.append((float(t[np.flatnonzero(aerial)[-1]]), "flight"))
    else:
        # A mission of one's own: the middle of each phase (at most 8), and each touchdown.
        from .mission_plots import phase_spans

        spans = phase_spans(log)
        if spans:
            moments = [(0.5 * (a + b), label) for label, a, b, _ in spans[:8]]
            for rec in log.get("phases", []) if isinstance(log.get("phases"), list) else []:
                if rec["type"] == "Land" and rec["events"].get("touchdown_time", -1.0) >= 0:
                    moments.append((rec["events"]["touchdown_time"], "touchdown"))
        else:
            moments.append((float(t[-1]), "end"))
    moments = [(w, label) for w, label in moments if w is not None]
    moments.sort(key=lambda m: m[0])
    return moments


def _row(log, time):
    t = np.asarray(log["time"], dtype=float)
    return int(np.clip(np.searchsorted(t, time), 0, t.size - 1))


class _Drawing:
    """The robot's visuals and their poses at chosen log rows, drawn into 3D axes."""

    def __init__(self, model, log, rows, terrain=None):
        viewer.check_log(model, log)
        ground = _core.TerrainMap(terrain) if terrain is not None else None
        self.ground = ground if ground is not None and not ground.flat else None  # None: the floor z = 0
        self.visuals = viewer.model_visuals(model)
        if not self.visuals:
            raise ValueError(f"{model.source} has no <visual> geometry to draw")
        names = list(model.link_names)
        self.bodies = sorted({v.body for v in self.visuals} | set(model.rotor_names), key=names.index)
        self.rotors = [self.bodies.index(r) for r in model.rotor_names]
        self.log, self.rows = log, list(rows)
        self.poses, self.feet = viewer.link_poses(model, log, self.rows, self.bodies)
        self.nc = model.num_feet
        self._terrain = {}  # (lo, hi) of a view -> its terrain quads: a video's frames share one view

    def terrain_patches(self, lo, hi):
        """The terrain's top surface over the view lo-hi, as a new collection (an artist is
        drawn in one axes only) from quads computed once per view."""
        key = tuple(np.round(np.concatenate([lo, hi]), 9))
        if key not in self._terrain:
            self._terrain[key] = _terrain_quads(self.ground, lo, hi)
        quads, colours = self._terrain[key]
        return Poly3DCollection(quads, facecolors=colours, edgecolors="none", zorder=0)

    def extent(self, k=None):
        """Lower and upper corners of the drawn points at row k (default: over all rows)."""
        poses, feet = (self.poses, self.feet) if k is None else (self.poses[k:k + 1], self.feet[k:k + 1])
        pts = np.concatenate([poses[:, :, :3, 3].reshape(-1, 3), feet.reshape(-1, 3)])
        return pts.min(axis=0) - 0.12, pts.max(axis=0) + 0.12

    def limits(self, k):
        """Axis limits of row k: centred on the robot there, one size for every row, the
        floor (z = 0) always in view."""
        size = np.max([np.subtract(*self.extent(j)[::-1]) for j in range(len(self.rows))], axis=0)
        lo, hi = self.extent(k)
        centre = 0.5 * (lo + hi)
        lo, hi = centre - 0.5 * size, centre + 0.5 * size
        lo[2], hi[2] = self.heights(lo, hi, max(hi[2], size[2], 0.6))
        return lo, hi

    def heights(self, lo, hi, top):
        """The z range of a view over the x-y box lo-hi: from the floor (or the lowest
        terrain under the box) to `top` (or above the highest terrain)."""
        if self.ground is None:
            return 0.0, top
        z = _surface(self.ground, lo, hi, 12)[2]
        z = z[np.isfinite(z)]
        return (min(0.0, z.min()), max(top, z.max() + 0.3)) if z.size else (0.0, top)

    def draw(self, ax, k, limits, arrows=True):
        """Draw row k (an index into self.rows) into the 3D axes ax."""
        row = self.rows[k]
        body = {b: i for i, b in enumerate(self.bodies)}
        # Drawn in this order (floor, body, rods, arrows, CoG), not by mplot3d's depth guess.
        ax.computed_zorder = False
        lo, hi = limits
        if self.ground is None:
            floor = np.array([[lo[0], lo[1], 0], [hi[0], lo[1], 0], [hi[0], hi[1], 0], [lo[0], hi[1], 0]])
            ax.add_collection3d(Poly3DCollection([floor], facecolors=[FLOOR], edgecolors="none", zorder=0),
                                autolim=False)
        else:
            ax.add_collection3d(self.terrain_patches(lo, hi), autolim=False)
        polys, colours = [], []
        for v in self.visuals:
            T = self.poses[k, body[v.body]] @ v.origin
            R, p = T[:3, :3], T[:3, 3]
            if v.shape == "box":
                half = 0.5 * np.asarray(v.size)
                corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
                w = corners @ R.T + p
                for face in ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)):
                    polys.append(w[list(face)])
                    colours.append(v.rgba)
            elif v.shape == "cylinder":
                radius, length = v.size
                axis = R[:, 2]
                if length > 4.0 * radius:   # a rod: a thick line
                    a, b = p - 0.5 * length * axis, p + 0.5 * length * axis
                    ax.plot(*np.stack([a, b]).T, color=v.rgba[:3], lw=2.2, solid_capstyle="round", zorder=2)
                else:                       # a disc or a duct: its mantle and end faces
                    ang = np.linspace(0.0, 2 * np.pi, 17)
                    ring = radius * (np.outer(np.cos(ang), R[:, 0]) + np.outer(np.sin(ang), R[:, 1]))
                    top, bottom = p + ring + 0.5 * length * axis, p + ring - 0.5 * length * axis
                    for j in range(16):
                        polys.append(np.array([bottom[j], bottom[j + 1], top[j + 1], top[j]]))
                        colours.append(v.rgba)
                    polys.append(top)
                    colours.append(v.rgba)
            else:
                ax.scatter(*p, s=18, color=v.rgba[:3], depthshade=False, zorder=2)
        ax.add_collection3d(Poly3DCollection(polys, facecolors=colours, edgecolors="none", zorder=1), autolim=False)
        log = self.log
        if arrows:
            thrust = np.asarray(log["thrust"][row], dtype=float)
            for i, b in enumerate(self.rotors):
                T = self.poses[k, b]
                d = T[:3, 2] * thrust[i] * THRUST_SCALE
                ax.quiver(*T[:3, 3], *d, color="tab:orange", lw=1.6, arrow_length_ratio=0.25,
                          zorder=3)
            force = np.asarray(log["contact_force"][row], dtype=float).reshape(self.nc, 3)
            for c in range(self.nc):
                if np.linalg.norm(force[c]) > 0.5:
                    ax.quiver(*self.feet[k, c], *(force[c] * CONTACT_SCALE), color="purple", lw=1.6,
                              arrow_length_ratio=0.25, zorder=3)
        cog, target = np.asarray(log["cog_position"][row]), np.asarray(log["cog_target"][row])
        ax.scatter(*cog, s=30, color="red", depthshade=False, zorder=5)
        ax.scatter(*target, s=40, marker="x", color="green", depthshade=False, zorder=5)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo, zoom=1.1)
        ax.view_init(elev=18, azim=-55)
        ax.set_axis_off()


def write_snapshots(log, path, model=None, moments=None, title=None, scenario=None, dpi=100, terrain=None):
    """Draw the robot at each of `moments` ([(time, label)] or times; default: the run's
    default_moments when `scenario` is given, else start, middle, end), side by side with
    circled numbers as the paper's photo series, on `terrain` (a spidar Terrain; default: the
    floor), and save to `path` (PNG; a .pdf beside it). Returns the PNG path."""
    model = model or load_model()
    log = {k: log[k] for k in log.keys()} if not isinstance(log, dict) else log
    t = np.asarray(log["time"], dtype=float)
    if moments is None:
        moments = (default_moments(scenario, log) if scenario else
                   [(t[0], "start"), (t[len(t) // 2], "middle"), (t[-1], "end")])
    moments = [m if isinstance(m, (tuple, list)) else (float(m), "") for m in moments]
    if not moments:
        raise ValueError("no moments to draw")
    rows = [_row(log, when) for when, _ in moments]
    drawing = _Drawing(model, log, rows, terrain)
    n = len(moments)
    cols = n if n <= 4 else -(-n // 2)
    lines = -(-n // cols)
    span = np.subtract(*drawing.limits(0)[::-1])
    panel_w = 4.2
    panel_h = panel_w * max(0.6, min(1.0, (span[2] + 0.5 * span[1]) / (span[0] + 0.3 * span[1])))
    fig = Figure(figsize=(panel_w * cols, panel_h * lines + 0.5))
    for k, (when, label) in enumerate(moments):
        ax = fig.add_subplot(lines, cols, k + 1, projection="3d")
        drawing.draw(ax, k, drawing.limits(k))
        ax.set_title(f"({k + 1}) {label}  t = {t[rows[k]]:.1f} s", fontsize=10, y=0.92)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.93 if title else 0.98, wspace=0.0, hspace=0.0)
    if title:
        fig.suptitle(f"{title}: thrust (orange, {THRUST_SCALE} m/N), ground force (purple), "
                     "CoG (red dot) and target (green x)", fontsize=10)
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    fig.savefig(path.with_suffix(".pdf"))
    return path


def render_frame(log, model=None, row=-1, width=480, height=360, terrain=None):
    """The robot at one row of a log (default: the last) as a (height, width, 3) uint8 RGB
    image, drawn as the snapshots draw it (offscreen), on `terrain` (default: the floor)."""
    model = model or load_model()
    n = np.asarray(log["time"]).size
    if n == 0:
        raise ValueError("the log has no rows")
    drawing = _Drawing(model, log, [row % n], terrain)
    fig = Figure(figsize=(width / 100.0, height / 100.0), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    drawing.draw(ax, 0, drawing.limits(0))
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1)
    canvas.draw()
    return np.array(canvas.buffer_rgba())[:, :, :3]


def write_video(log, path, model=None, fps=20, speed=1.0, max_frames=600, title=None, terrain=None):
    """Render the run to an mp4 at `speed` times real time (offscreen: matplotlib and the
    ffmpeg of imageio-ffmpeg), at most max_frames frames (about 0.4 s each to draw), on
    `terrain` (default: the floor). Returns the path."""
    try:
        import imageio_ffmpeg
    except ImportError as err:
        raise ImportError("write_video needs imageio-ffmpeg: pip install imageio-ffmpeg "
                          "(or pip install 'spidar-testbed[viz]')") from err
    from matplotlib.animation import FFMpegWriter

    model = model or load_model()
    log = {k: log[k] for k in log.keys()} if not isinstance(log, dict) else log
    t = np.asarray(log["time"], dtype=float)
    n = int(min(max_frames, max(2, (t[-1] - t[0]) / speed * fps + 1)))
    rows = np.clip(np.searchsorted(t, np.linspace(t[0], t[-1], n)), 0, t.size - 1)
    drawing = _Drawing(model, log, rows, terrain)
    lo, hi = drawing.extent()
    lo[2], hi[2] = drawing.heights(lo, hi, max(hi[2], 0.6))
    label, names = viewer.phase_labels(log)
    matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
    fig = Figure(figsize=(6.4, 4.8))
    writer = FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    path = Path(path)
    with writer.saving(fig, str(path), dpi=100):
        for k, row in enumerate(rows):
            fig.clear()
            ax = fig.add_subplot(projection="3d")
            drawing.draw(ax, k, (lo, hi))
            ax.set_title(f"{title + ': ' if title else ''}t = {t[row]:.1f} s  {names[label[row]]}", fontsize=10)
            fig.subplots_adjust(left=0, right=1, bottom=0, top=0.95)
            writer.grab_frame()
    return path
