"""Writes the notebooks of this folder (without outputs) from the cells below.

Usage: python notebooks/make_notebooks.py    (then commit the .ipynb files as written)
Each notebook is small and seeded; tests/python/test_notebooks.py executes them all.
"""
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent

SETUP = """\
import json, tempfile
from pathlib import Path
from IPython.display import Image, display
import spidar
from spidar import config, plots

model = spidar.load_model()
out = Path(tempfile.mkdtemp(prefix="spidar_nb_"))   # figures go here, not into the repository
def show(metrics, keys):
    print(json.dumps({k: metrics[k] for k in keys if k in metrics}, indent=1))
    if "paper" in metrics:
        print("paper:", json.dumps(metrics["paper"]))"""

NOTEBOOKS = {
    "aerial_transformation.ipynb": [
        new_markdown_cell(
            "# Hover and aerial transformation\n\n"
            "The paper's flight experiments: hover in the extended pose, then fold the legs in flight "
            "(the aerial transformation) while the wrench allocation keeps the CoG and attitude. "
            "Rotor noise is on and seeded, so the numbers below are the same at every run."),
        new_code_cell(SETUP),
        new_markdown_cell("## Hover\n\nA config is a preset's defaults with overrides (here: key=value pairs)."),
        new_code_cell(
            'hover = config.resolve("hover", pairs=["sim.rotor_noise=True", "sim.rotor_lag=True", "sim.seed=1"])\n'
            "result = config.run(hover, model)\n"
            'show(result.metrics, ["rms_position_error_m", "rms_rotation_error_deg", "real_time_factor"])'),
        new_markdown_cell("## Aerial transformation (26 s, the paper's profile)"),
        new_code_cell(
            'transform = config.resolve("aerial_transformation", overrides={"sim.rotor_noise": True, '
            '"sim.rotor_lag": True, "sim.seed": 1})\n'
            "result = config.run(transform, model)\n"
            'show(result.metrics, ["rms_position_error_m", "rms_rotation_error_deg", "max_abs_joint_torque_nm"])\n'
            'display(Image(str(plots.aerial_figure(result.log, out / "aerial.png", "aerial transformation"))))'),
        new_markdown_cell("The log as a DataFrame (one row per control tick), and the config saved for a re-run:"),
        new_code_cell(
            "frame = config.log_frame(result.log)\n"
            'print(frame[["position_error_2", "rotation_error_deg_2"]].describe().loc[["mean", "max"]])\n'
            "saved = config.save(transform, out)\n"
            "again = config.rerun(saved, model)\n"
            'assert again.metrics["rms_position_error_m"] == result.metrics["rms_position_error_m"]\n'
            'print("re-run from", saved, "gives the same errors")'),
    ],
    "leg_lift.ipynb": [
        new_markdown_cell(
            "# Leg lifting\n\n"
            "Standing on four legs, the robot lifts one leg with the thrust of its own rotors and holds "
            "it, then puts it down; the joint torques stay within the paper's 1.5 Nm because the rotors "
            "carry the load (the terrestrial wrench allocation, with 0.5 Nm of the bound kept for the "
            "servos' PD: see the README)."),
        new_code_cell(SETUP),
        new_code_cell(
            'lift = config.resolve("leg_lift", pairs=["sim.seed=2"])\n'
            "result = config.run(lift, model)\n"
            'show(result.metrics, ["final_position_error_m", "final_rotation_error_deg", '
            '"max_abs_joint_torque_nm", "max_abs_joint_torque_peak_nm", "max_abs_joint_torque_command_nm", '
            '"joint_torque_bound_nm", "allocation_joint_torque_bound_nm", "lifted_leg_thrust_n", '
            '"other_legs_thrust_n", "touchdown_ok"])'),
        new_code_cell(
            "leg = result.metrics[\"lifted_leg\"]\n"
            "per_leg = model.num_rotors // model.num_feet\n"
            "leg_rotors = list(range(leg * per_leg, (leg + 1) * per_leg))\n"
            'bounds = [("bound", result.metrics["joint_torque_bound_nm"]),\n'
            '          ("allocation bound", result.metrics["allocation_joint_torque_bound_nm"])]\n'
            'display(Image(str(plots.leg_lift_figure(result.log, out / "leg_lift.png", leg_rotors, "leg lift", bounds))))'),
    ],
    "seamless.ipynb": [
        new_markdown_cell(
            "# Seamless walking and flight\n\n"
            "One cycle of the creeping gait (the paper walks five), then take-off from the standing "
            "pose and hover. Short: one gait cycle and 30 s simulated."),
        new_code_cell(SETUP),
        new_code_cell(
            'seamless = config.resolve("seamless", overrides={"gait.cycles": 1, "duration": 50.0, '
            '"sim.rotor_noise": True, "sim.seed": 3})\n'
            "result = config.run(seamless, model)\n"
            'show(result.metrics, ["gait_cycles_completed", "drift_m", "drift_yaw_deg", "fell", '
            '"takeoff_time_s", "flight_rms_position_error_m"])\n'
            'assert result.metrics["gait_cycles_completed"] == 1 and not result.metrics["fell"]'),
        new_code_cell('display(Image(str(plots.walk_figure(result.log, out / "seamless.png", "seamless"))))'),
    ],
    "custom_control.ipynb": [
        new_markdown_cell(
            "# Loads, model error and a controller of your own\n\n"
            "Three ways to take the hover beyond the paper: a force at a limb end (a disturbance, or "
            "known to the controller as in aerial manipulation), a simulated robot that differs from "
            "the controller's URDF, and a per-tick Python hook that changes the commands."),
        new_code_cell(SETUP + "\nimport numpy as np\nfrom spidar import experiments"),
        new_markdown_cell("## A force on foot 1 from t = 2 s: unknown, then known"),
        new_code_cell(
            "for known in (False, True):\n"
            '    push = spidar.ExternalWrench("foot1", force=[5.0, 0.0, -10.0], start=2.0, known=known)\n'
            '    r = experiments.run("hover", model, duration=6.0, external_wrenches=[push])\n'
            '    err = np.linalg.norm(r.log["position_error"], axis=1).max()\n'
            '    print(f"known={known}: largest CoG error {err:.4f} m")'),
        new_markdown_cell("## Model error: 5 % mass and 5 mm COM per link in the simulated robot"),
        new_code_cell(
            'r = experiments.run("hover", model, duration=10.0, **{"sim.mass_error_std": 0.05, '
            '"sim.com_error_std": 0.005, "sim.seed": 3})\n'
            'show(r.metrics, ["rms_position_error_m", "rms_rotation_error_deg"])\n'
            'display(Image(str(plots.aerial_figure(r.log, out / "model_error.png", "hover with model error"))))'),
        new_markdown_cell(
            "## A per-tick hook\n\n"
            "Called every control tick with the sensors and the built-in commands; here it weakens "
            "the rotors by 3 % after 2 s and the position PID's integral makes up for it."),
        new_code_cell(
            "def weak_rotors(tick):\n"
            "    if tick.time > 2.0:\n"
            "        tick.thrust = 0.97 * tick.thrust\n\n"
            'r = experiments.run("hover", model, duration=6.0, on_tick=weak_rotors)\n'
            'show(r.metrics, ["rms_position_error_m", "max_thrust_n"])'),
    ],
    "missions.ipynb": [
        new_markdown_cell(
            "# A mission of your own\n\n"
            "An experiment the built-in presets do not have, written as a list of phases: stand, take "
            "off, fly 0.5 m forward, turn around the target by stepping it, land on the feet, stand. "
            "The physics and the controllers run in C++; the phases only set targets. The same mission "
            "could be a TOML file of `[[phases]]` tables (see `examples/walk_fly_land_walk.toml`)."),
        new_code_cell(
            SETUP + "\n"
            "from spidar import experiments, mission_plots\n"
            "from spidar.missions import Stand, Takeoff, FlyTo, Hover, Land"),
        new_code_cell(
            "mission = [\n"
            "    Stand(duration=1.0),\n"
            "    Takeoff(climb=0.4, time=2.0),\n"
            "    FlyTo(waypoints=[[0.5, 0.0, 0.0]], relative=True, speed=0.4, hold=0.5),\n"
            "    Hover(duration=1.0, label=\"hold\"),\n"
            "    Land(descent_speed=0.2),\n"
            "    Stand(duration=1.0),\n"
            "]\n"
            "result = experiments.run(mission=mission, model=model)\n"
            "for p in result.metrics[\"phases\"]:\n"
            "    print(f\"{p['index']} {p['label']:<8} {p['start_time_s']:6.2f}-{p['end_time_s']:6.2f} s {p['mode']:<11} \"\n"
            "          f\"RMS position error {max(p['rms_position_error_m']):.4f} m\")\n"
            "land = result.metrics[\"phases\"][4]\n"
            "show(land, [\"touchdown_speed_mps\", \"touchdown_max_foot_force_n\", \"time_to_stable_s\", "
            "\"settled_tilt_deg\", \"foot_left_floor\"])\n"
            "assert not land[\"foot_left_floor\"] and land[\"settled_tilt_deg\"] < 1.0"),
        new_markdown_cell("The run with its phases marked (shaded: in the air):"),
        new_code_cell(
            'display(Image(str(mission_plots.mission_figure(result.log, out / "mission.png", "my mission"))))'),
        new_markdown_cell(
            "## Stepping the loop yourself\n\n"
            "`experiments.loop` gives the closed loop to step: look at the state between steps and "
            "change the target, as MPC or learning code would. Stepping in chunks gives the same log as "
            "one call."),
        new_code_cell(
            "lp = experiments.loop(mission=[Hover(duration=5.0)], model=model)\n"
            "lp.step(100)                                   # 1 s at 100 Hz\n"
            "target = lp.cog_target\n"
            "target.position = target.position + [0.0, 0.1, 0.0]   # a 10 cm step sideways\n"
            "lp.cog_target = target\n"
            "while not lp.done:\n"
            "    lp.step(10)\n"
            "log = lp.log()\n"
            "print(\"CoG y at the end:\", round(float(log[\"cog_position\"][-1, 1]), 4), \"m\")\n"
            "assert abs(log[\"cog_position\"][-1, 1] - target.position[1]) < 0.01"),
    ],
    "hardware.ipynb": [
        new_markdown_cell(
            "# The hardware world against the paper\n\n"
            "`--profile hardware` runs any experiment with the real robot's hardware simulated: the "
            "Dynamixel servos behind their pulleys, 10 Hz joint commands, 40 Hz control, rotor lag and "
            "noise, ground effect, battery sag, the downwash of each module on the others, body drag, "
            "the flight board's gyro and accelerometer, motion capture at 100 Hz, compliant feet "
            "(`spidar/profiles/hardware.toml` says where each value comes from). What no source gives "
            "is a distribution in `profiles/priors/hardware.toml`: a *world* is one draw of all of "
            "them. Each world runs the paper's three experiments with our controller and with the "
            "authors' (`profiles/authors.toml`), the controller reading the robot's estimate of its "
            "base (motion capture fused with the IMU)."),
        new_code_cell(
            "import numpy as np\n"
            "import matplotlib.pyplot as plt\n"
            "from spidar import hardware_validation as hv\n\n"
            "priors = hv.load_priors(\"hardware\")\n"
            "for key, p in priors.items():\n"
            "    lo, hi = p[\"range\"]\n"
            "    print(f\"{key:40s} {p['shape']:10s} [{lo:g}, {hi:g}]  {p['reason'][:70]}...\")\n"
            "print(\"world 0:\", {k: round(v, 4) for k, v in hv.draw_world(0, priors).items()})"),
        new_markdown_cell(
            "## One world again, here\n\n"
            "The shipped collection (`hv.shipped_worlds()`, written by `scripts/hardware_tables.py`) "
            "is reproducible from the world's number: world 0's aerial transformation with both "
            "controllers, and with its gimbal offsets taken out, run here and compared with it (bit "
            "for bit on one machine; the check allows 1e-9 for another CPU's libm)."),
        new_code_cell(
            "shipped = hv.shipped_worlds()\n"
            "at = \"aerial_transformation\"\n"
            "runs = {f\"{c} world 0\": hv.world_overrides(0, c, priors) for c in hv.CONTROLLERS}\n"
            "runs[\"authors world 0 - gimbal offsets\"] = {**runs[\"authors world 0\"], **hv.WORLD_EFFECTS[\"gimbal offsets\"]}\n"
            "for label, overrides in runs.items():\n"
            "    fresh, want = hv.run(at, overrides), shipped[at][label]\n"
            "    for key in (\"rms_position_mm\", \"rms_rotation_deg\"):\n"
            "        np.testing.assert_allclose(fresh[key], want[key], rtol=1e-9, err_msg=label)\n"
            "        np.testing.assert_allclose(fresh[\"seen\"][key], want[\"seen\"][key], rtol=1e-9, err_msg=label)\n"
            "    print(f\"{label:34s} RMS position {np.round(fresh['rms_position_mm'], 2)} mm: as shipped\")"),
        new_markdown_cell(
            "## The bands over twenty worlds\n\n"
            "Per axis the 10-50-90 % band over the worlds beside the paper's number, from the robot's "
            "estimate (what the paper plots). \"width\" is the 90th over the 10th percentile; a band "
            "wider than 4x does not count as covering the paper. The leg lift and the walk are held "
            "out: a calibration may look at the aerial transformation only."),
        new_code_cell("print(hv.band_table(shipped, seen=True))"),
        new_code_cell(
            "kept = {c: hv.calibrate(shipped, c, seen=True) for c in hv.CONTROLLERS}\n"
            "print(\"calibrated on the aerial transformation: worlds\", {c: sorted(w) for c, w in kept.items()})\n"
            "print(hv.band_table(shipped, worlds=kept, seen=True))"),
        new_markdown_cell(
            "## Which effect makes which error\n\n"
            "Worlds 0-2 of the authors' controller, each effect taken out in turn: the change of each "
            "axis over the paper's number (median over the worlds; positive: the effect adds error)."),
        new_code_cell(
            "print(hv.sensitivity_table(shipped, \"authors\", seen=True))\n"
            "rows = hv.sensitivity_rows(shipped, \"authors\", seen=True)\n"
            "titles = [f\"{hv.SHORT[s]}: {t}\" for s, _, _, t in hv.AXES]\n"
            "grid = np.array([[np.nan if v is None else v for v in row.values()] for row in rows.values()])\n"
            "fig, ax = plt.subplots(figsize=(10, 7), constrained_layout=True)\n"
            "im = ax.imshow(100 * grid, cmap=\"RdBu_r\", vmin=-50, vmax=50, aspect=\"auto\")\n"
            "ax.set_xticks(range(len(titles)), titles, rotation=60, ha=\"right\")\n"
            "ax.set_yticks(range(len(rows)), list(rows))\n"
            "fig.colorbar(im, ax=ax, label=\"error added by the effect [% of the paper's number]\")\n"
            "plt.show()"),
        new_markdown_cell(
            "Everything again (about an hour on two cores; finished runs are kept, an interrupted "
            "collection goes on where it stopped):\n\n"
            "```sh\n"
            "python scripts/hardware_tables.py --worlds 20 --sensitivity 3 --out results/hardware_worlds.json --jobs 2\n"
            "```"),
    ],
    "gain_sweep.ipynb": [
        new_markdown_cell(
            "# A gain sweep\n\n"
            "A 2 x 2 grid of the yaw attitude gains (P and D of the z axis) over a short aerial "
            "transformation, two runs at a time in worker processes. The table is written as runs "
            "finish; running the cell again resumes (nothing is simulated twice)."),
        new_code_cell(
            "import tempfile\n"
            "from IPython.display import Image, display\n"
            "from spidar.sweep import sweep\n"
            "from spidar import sweep_plots\n\n"
            'out = tempfile.mkdtemp(prefix="spidar_sweep_")\n'
            'grid = {"gains.kt_p.2": [5.0, 15.0], "gains.kt_d.2": [2.0, 5.0]}\n'
            'base = {"duration": 3.0, "transform_start": 0.3, "sim.rotor_noise": True, "sim.seed": 4}\n'
            'res = sweep("aerial_transformation", grid=grid, jobs=2, out_dir=out, base_overrides=base, progress=False)\n'
            'print(res.executed, "runs,", res.failed, "failed")\n'
            'res.table[["run_id", "status", "gains.kt_p.2", "gains.kt_d.2", "rms_rotation_error_deg.2"]]'),
        new_code_cell(
            'again = sweep("aerial_transformation", grid=grid, jobs=2, out_dir=out, base_overrides=base, progress=False)\n'
            "assert again.executed == 0 and again.skipped == 4\n"
            'sweep_plots.heatmap(res, "gains.kt_p.2", "gains.kt_d.2", "rms_rotation_error_deg.2", f"{out}/heat.png")\n'
            'sweep_plots.metric_vs_gain(res, "gains.kt_p.2", "rms_rotation_error_deg.2", f"{out}/line.png", by="gains.kt_d.2")\n'
            'display(Image(f"{out}/heat.png"), Image(f"{out}/line.png"))'),
    ],
}


def main():
    for name, cells in NOTEBOOKS.items():
        nb = new_notebook(cells=cells, metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
            "language_info": {"name": "python"}})
        for i, cell in enumerate(nb.cells):  # stable ids: writing again changes nothing
            cell.id = f"{Path(name).stem}-{i}"
        nbformat.validate(nb)
        nbformat.write(nb, HERE / name)
        print("wrote", HERE / name)


if __name__ == "__main__":
    main()
