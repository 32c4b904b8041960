"""A run's numbers from its log: the overall ones, per phase (spidar.missions.phase_metrics),
and those of the run's kind (the preset file's `[preset] kind`, spidar.presets):

- "flight": RMS position and rotation error over the run (the aerial transformation, Fig. 7);
- "leg_lift": the lifted leg's window (the last 5 s it is up) and the touchdown (Fig. 9);
- "walk": drift, tilt and cycles of the walking part, the flight's RMS errors after a takeoff
  (Figs. 10-11);
- "mission": the overall and per-phase numbers only.

Every kind reports whether the robot fell (`fell`: at any row the base below FALL_HEIGHT_M or
tilted more than FALL_TILT_DEG) with the run's worst tilt and lowest base (`run_max_tilt_deg`,
`run_min_base_height_m`).

With the state estimator on (`estimator.enabled`), `metrics["seen"]` holds the kind's numbers
again as the robot measured them (from the base it read, `seen_log`): the paper plots the
robot's own estimate; the numbers beside are the truth.

SI units; angles in degrees where the key says so. With a decimated log (log_rate) they are
over its rows: the peaks (max_abs_joint_torque_peak_nm, a landing's touchdown peaks) stay the
peaks of every physics step, the other maxima, RMS and means are over the logged samples.
`StreamMetrics` gathers them chunk by chunk for a streamed run.
"""
import numpy as np

from . import _core, missions, rotations


# A fall: the base origin this low (standing, it is at about 0.38 m) or roll or pitch
# this large, at any row of the run.
FALL_HEIGHT_M, FALL_TILT_DEG = 0.15, 30.0


def fall(min_base_height_m, max_tilt_deg):
    """The run-wide numbers of a fall from the lowest base and the largest roll or pitch."""
    return {"fell": bool(min_base_height_m < FALL_HEIGHT_M or max_tilt_deg > FALL_TILT_DEG),
            "run_max_tilt_deg": float(max_tilt_deg), "run_min_base_height_m": float(min_base_height_m)}


def rms(values):
    return np.sqrt(np.mean(np.square(values), axis=0))


def _window(log, t0, t1):
    t = log["time"]
    return (t >= t0) & (t < t1)


def _mean(values):
    """Mean, or None for a window the run did not reach (a shortened run)."""
    return float(np.mean(values)) if np.size(values) else None


def _max(values):
    return float(np.max(values)) if np.size(values) else None


def timing(scenario, log, wall_time_s, sim_time):
    """The run's rates and times, the same for a log in memory and a streamed one."""
    return {
        "controller_rate_hz": float(scenario.control_rate),
        "physics_dt_s": float(scenario.sim.dt),
        "wall_time_s": float(wall_time_s),
        "sim_time_s": sim_time,
        "real_time_factor": sim_time / wall_time_s if wall_time_s > 0 else float("inf"),
        "allocation_time_fraction": float(log["allocation_time_s"] / max(log["wall_time_s"], 1e-12)),
    }


def _first(tables, kind):
    """Index and table of the mission's first phase of `kind` (None, None without one)."""
    for i, table in enumerate(tables or []):
        if table.get("type") == kind:
            return i, table
    return None, None


def _flight(log, scenario, model, tables):
    return {"rms_position_error_m": rms(log["position_error"]).tolist(),
            "rms_rotation_error_deg": np.degrees(rms(log["rotation_error"])).tolist(),
            "joint_torque_limit_nm": float(model.joint_max_torque.min())}


def _leg_lift(log, scenario, model, tables):
    index, lift = _first(tables, "LegLift")
    if lift is None:
        return {}
    defaults = _core.LegLift()
    leg = int(lift.get("leg", defaults.leg))
    hold = float(lift.get("hold", defaults.hold))
    transfer = float(lift.get("load_transfer_time", defaults.load_transfer_time))
    record = next((r for r in log["phases"] if r["index"] == index), None)
    # The leg is up from its load's ramp-out to the lowering: the last 5 s of that.
    end = (record["start_time"] + transfer + hold) if record else float("nan")
    up = _window(log, end - 5.0, end)
    rotors = np.arange(model.num_rotors)
    per_leg = model.num_rotors // model.num_feet  # the rotors on the links of a leg (2 for SPIDAR)
    mine = rotors[leg * per_leg:(leg + 1) * per_leg]
    others = np.setdiff1d(rotors, mine)
    return {
        "lifted_leg": leg,
        "final_position_error_m": _mean(np.linalg.norm(log["position_error"][up], axis=1)),
        "final_rotation_error_deg": _mean(np.degrees(np.linalg.norm(log["rotation_error"][up], axis=1))),
        "max_abs_joint_torque_leg_up_nm": _max(np.abs(log["joint_torque"][up])),
        "max_abs_joint_torque_command_nm": float(np.abs(log["joint_torque_command"]).max()),
        "joint_torque_bound_nm": float(_core.terrestrial_torque_bound(model, scenario)),
        "allocation_joint_torque_bound_nm": float(_core.terrestrial_allocation_config(model, scenario).max_joint_torque),
        "lifted_leg_thrust_n": _mean(log["thrust"][up][:, mine].sum(axis=1)),
        "other_legs_thrust_n": _mean(log["thrust"][up][:, others].sum(axis=1) / (model.num_feet - 1)),
        "touchdown_time_s": float(log["touchdown_time"]),
        "touchdown_ok": bool(log["touchdown_time"] > 0 and log["contact_normal"][-1, leg] > 1.0),
    }


def _walk(log, scenario, model, tables):
    t = log["time"]
    walking = log["mode"] == 0
    if not walking.any():
        return {}
    base_z = log["base_position"][walking, 2]
    tilt = np.degrees(np.abs(log["base_rpy"][walking, :2])).max()
    end = np.flatnonzero(walking)[-1]
    drift = log["base_position"][end, :2] - log["base_target"][end, :2]
    cycles = sum(int(tb.get("cycles", _core.Walk().cycles)) for tb in tables or [] if tb.get("type") == "Walk")
    out = {
        "gait_cycles_completed": int(log["gait_cycle"].max()),
        "gait_cycles_planned": cycles,
        "drift_m": drift.tolist(),
        "drift_yaw_deg": float(np.degrees(log["base_rpy"][end, 2])),
        "final_roll_pitch_deg": np.degrees(log["base_rpy"][end, :2]).tolist(),
        "walk_distance_m": float(log["base_position"][end, 0] - log["base_position"][0, 0]),
        "max_tilt_deg": float(tilt),
        "min_torso_height_m": float(base_z.min()),
        "takeoff_time_s": float(log["takeoff_time"]),
    }
    if log["takeoff_time"] >= 0:
        flight = t >= log["takeoff_time"] + 5.0
        out["flight_rms_position_error_m"] = rms(log["position_error"][flight]).tolist()
        out["flight_rms_rotation_error_deg"] = np.degrees(rms(log["rotation_error"][flight])).tolist()
    return out


def seen_log(log):
    """`log` as the robot measured itself: the base it read (base_position_seen, base_rpy_seen:
    the estimate with estimator.enabled) in place of the true base, and the errors moved with it
    (the controlled point by the base's position error; the attitude error R_d^T R with the
    base's rotation read in place of the true one)."""
    offset = np.asarray(log["base_position_seen"]) - np.asarray(log["base_position"])
    R_true = rotations.rpy_matrix(log["base_rpy"])
    R_seen = rotations.rpy_matrix(log["base_rpy_seen"])
    # R_d^T R_seen = (R_d^T R_true) R_true^T R_seen
    R_error = rotations.rpy_matrix(log["rotation_error"]) @ np.swapaxes(R_true, -1, -2) @ R_seen
    return {**log, "base_position": log["base_position_seen"], "base_rpy": log["base_rpy_seen"],
            "position_error": np.asarray(log["position_error"]) - offset,
            "rotation_error": rotations.matrix_rpy(R_error)}


KINDS = {"flight": _flight, "leg_lift": _leg_lift, "walk": _walk, "mission": None}
# The numbers that sum a run of each kind up (the CLI's table; the paper's, if any, join them).
HEADLINES = {
    "flight": ("rms_position_error_m", "rms_rotation_error_deg"),
    "leg_lift": ("final_position_error_m", "final_rotation_error_deg", "max_abs_joint_torque_nm", "touchdown_ok"),
    "walk": ("gait_cycles_completed", "drift_m", "drift_yaw_deg", "max_tilt_deg", "flight_rms_position_error_m"),
    "mission": (),
}
OVERALL_HEADLINES = ("fell", "run_max_tilt_deg", "max_thrust_n")


def compute(name, log, scenario, wall_time_s, model, kind="mission", tables=None, paper=None, preset_mission=False,
            sim_time_s=None):
    """The run's numbers (see the module's docstring). `tables`: the phases that ran (the kind's
    numbers read their fields); `paper`: the paper's numbers, reported beside; `sim_time_s`: the
    simulated time (default: after the last row's tick)."""
    t = log["time"]
    if len(t) == 0:
        raise ValueError(f"{name}: the log has no rows (the run did not step): nothing to measure")
    sim_time = float(sim_time_s) if sim_time_s is not None else float(t[-1] + 1.0 / scenario.control_rate)
    metrics = {
        "scenario": name,
        "max_thrust_n": float(log["thrust"].max()),
        "thrust_limit_n": float(model.max_thrust.min()),
        # The servos' applied torque as logged at the control rate (what the paper plots), and
        # its largest value over every physics step.
        "max_abs_joint_torque_nm": float(np.abs(log["joint_torque"]).max()),
        "max_abs_joint_torque_peak_nm": float(log["joint_torque_peak"].max()),
        "allocation_max_residual": float(log["allocation_residual"].max()),
        "allocation_status_counts": {str(k): int(v) for k, v in zip(*np.unique(log["allocation_status"], return_counts=True))},
        **timing(scenario, log, wall_time_s, sim_time),
        **fall(log["base_position"][:, 2].min(), np.degrees(np.abs(log["base_rpy"][:, :2])).max()),
    }
    metrics["phases"] = missions.phase_metrics(log, model)
    metrics["phase_durations_s"] = {f"{p['index']}:{p['label']}": p["duration_s"] for p in metrics["phases"]}
    metrics["preset_mission"] = bool(preset_mission)
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r} of metrics; known: {', '.join(KINDS)}")
    if KINDS[kind] is not None:
        metrics.update(KINDS[kind](log, scenario, model, tables))
        if scenario.estimator.enabled:  # the kind's numbers as the robot measured them (the paper's plots)
            metrics["seen"] = KINDS[kind](seen_log(log), scenario, model, tables)
    if paper:
        metrics["paper"] = paper
    return metrics


class StreamMetrics:
    """The numbers of `compute`, gathered chunk by chunk from the rows of `ClosedLoop.take_log`
    (so a streamed run needs no whole log): the overall ones, the phases' (without a Land's
    landing numbers, which need the rows around the touchdown) and the "flight" kind's RMS
    errors. The other kinds' numbers are not computed (metrics["not_computed"] lists them):
    read the streamed file's columns for those (short runs; they fit in memory)."""

    NOT_COMPUTED = {"leg_lift": "the leg lift's numbers (lift window, touchdown)",
                    "walk": "the walk's numbers (drift, tilt, gait cycles, flight RMS)"}

    def __init__(self, name, scenario, model, kind="mission", paper=None, preset_mission=False):
        self.name, self.scenario, self.model = name, scenario, model
        self.kind, self.paper, self.preset_mission = kind, paper, bool(preset_mission)
        self.rows = 0
        self.max = {"thrust": -np.inf, "joint_torque": -np.inf, "joint_torque_peak": -np.inf,
                    "allocation_residual": -np.inf, "tilt": -np.inf}
        self.min_base_height = np.inf
        self.status = {}
        self.sq = {"position_error": np.zeros(3), "rotation_error": np.zeros(3)}
        self.phases = {}     # index -> accumulated numbers of its rows
        self.times = []      # the first two rows' times (the row period)
        self.last_time = None

    def add(self, chunk):
        t = np.asarray(chunk["time"])
        n = len(t)
        if n == 0:
            return
        self.times = (self.times + list(t[:2]))[:2]
        self.last_time = float(t[-1])
        self.rows += n
        self.max["thrust"] = max(self.max["thrust"], float(chunk["thrust"].max()))
        self.max["joint_torque"] = max(self.max["joint_torque"], float(np.abs(chunk["joint_torque"]).max()))
        self.max["joint_torque_peak"] = max(self.max["joint_torque_peak"], float(chunk["joint_torque_peak"].max()))
        self.max["allocation_residual"] = max(self.max["allocation_residual"],
                                              float(chunk["allocation_residual"].max()))
        self.max["tilt"] = max(self.max["tilt"], float(np.abs(chunk["base_rpy"][:, :2]).max()))
        self.min_base_height = min(self.min_base_height, float(chunk["base_position"][:, 2].min()))
        for k, v in zip(*np.unique(chunk["allocation_status"], return_counts=True)):
            self.status[str(k)] = self.status.get(str(k), 0) + int(v)
        for key in self.sq:
            self.sq[key] = self.sq[key] + np.square(chunk[key]).sum(axis=0)
        phase = np.asarray(chunk["phase"])
        for p in np.unique(phase):
            sel = phase == p
            err, rot = chunk["position_error"][sel], chunk["rotation_error"][sel]
            rpy, thrust = chunk["base_rpy"][sel], chunk["thrust"][sel]
            a = self.phases.setdefault(int(p), {"n": 0, "sq_err": np.zeros(3), "sq_rot": np.zeros(3),
                                                "max_err": -np.inf, "max_tilt": -np.inf, "max_jt": -np.inf,
                                                "max_peak": -np.inf, "max_thrust": -np.inf, "sum_thrust": 0.0})
            a["n"] += int(sel.sum())
            a["sq_err"] = a["sq_err"] + np.square(err).sum(axis=0)
            a["sq_rot"] = a["sq_rot"] + np.square(rot).sum(axis=0)
            a["max_err"] = max(a["max_err"], float(np.linalg.norm(err, axis=1).max()))
            a["max_tilt"] = max(a["max_tilt"], float(np.abs(rpy[:, :2]).max()))
            a["max_jt"] = max(a["max_jt"], float(np.abs(chunk["joint_torque"][sel]).max()))
            a["max_peak"] = max(a["max_peak"], float(chunk["joint_torque_peak"][sel].max()))
            a["max_thrust"] = max(a["max_thrust"], float(thrust.max()))
            a["sum_thrust"] += float(thrust.sum(axis=1).sum())
            a["last_err"] = err[-1].copy()
            a["last_yaw"] = float(rpy[-1, 2])
            a["last_mode"] = int(chunk["mode"][sel][-1])

    def _phase(self, rec):
        tick = float(self.times[1] - self.times[0]) if len(self.times) > 1 else 0.0
        a = self.phases.get(rec["index"], {"n": 0})
        end_time = (float(rec["end_time"]) if rec["end_time"] >= 0
                    else float(self.last_time + tick) if self.rows else 0.0)
        b = rec["end_row"] if rec["end_row"] >= 0 else self.rows
        m = {"index": rec["index"], "type": rec["type"], "label": rec["label"],
             "start_time_s": float(rec["start_time"]), "end_time_s": end_time,
             "mode": "aerial" if a.get("last_mode") == 1 else "terrestrial", "ticks": int(b - rec["start_row"])}
        m["duration_s"] = m["end_time_s"] - m["start_time_s"]
        if a["n"]:
            err = a["last_err"]
            m.update({
                "rms_position_error_m": np.sqrt(a["sq_err"] / a["n"]).tolist(),
                "rms_rotation_error_deg": np.degrees(np.sqrt(a["sq_rot"] / a["n"])).tolist(),
                "max_position_error_m": a["max_err"],
                "final_position_error_m": err.tolist(),
                "drift_m": (-err[:2]).tolist(),
                "drift_yaw_deg": float(np.degrees(a["last_yaw"])),
                "max_tilt_deg": float(np.degrees(a["max_tilt"])),
                "max_abs_joint_torque_nm": a["max_jt"],
                "max_abs_joint_torque_peak_nm": a["max_peak"],
                "max_thrust_n": a["max_thrust"],
                "mean_total_thrust_n": a["sum_thrust"] / a["n"],
            })
        for name, value in rec["events"].items():
            m[name + ("_s" if name.endswith("_time") else "")] = float(value)
        return m

    def result(self, log, wall_time_s, sim_time_s):
        """The metrics, keyed as compute's (`log`: the phases and per-run values)."""
        sc, model = self.scenario, self.model
        sim_time = float(sim_time_s)
        metrics = {
            "scenario": self.name,
            "max_thrust_n": self.max["thrust"],
            "thrust_limit_n": float(model.max_thrust.min()),
            "max_abs_joint_torque_nm": self.max["joint_torque"],
            "max_abs_joint_torque_peak_nm": self.max["joint_torque_peak"],
            "allocation_max_residual": self.max["allocation_residual"],
            "allocation_status_counts": dict(sorted(self.status.items())),
            **timing(sc, log, wall_time_s, sim_time),
            **fall(self.min_base_height, np.degrees(self.max["tilt"])),
        }
        metrics["phases"] = [self._phase(rec) for rec in log["phases"]]
        metrics["phase_durations_s"] = {f"{p['index']}:{p['label']}": p["duration_s"] for p in metrics["phases"]}
        metrics["preset_mission"] = self.preset_mission
        left_out = [f"phase {p['index']} ({p['label']}): the landing's numbers" for p in metrics["phases"]
                    if p["type"] == "Land" and p.get("touchdown_time_s", -1.0) >= 0]
        if self.kind == "flight" and self.rows:
            metrics["rms_position_error_m"] = np.sqrt(self.sq["position_error"] / self.rows).tolist()
            metrics["rms_rotation_error_deg"] = np.degrees(np.sqrt(self.sq["rotation_error"] / self.rows)).tolist()
            metrics["joint_torque_limit_nm"] = float(model.joint_max_torque.min())
        elif self.kind in self.NOT_COMPUTED:
            left_out.append(self.NOT_COMPUTED[self.kind])
        if left_out:
            metrics["not_computed"] = left_out
        if self.paper:
            metrics["paper"] = self.paper
        return metrics
