"""spidar.sweep: rows written as runs finish, failures recorded, resume, kill safety, Dask."""
import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

import spidar
from spidar import cli_sweep, config, sweep as sw
from spidar.sweep import ResultsTable, read_table, sweep

SCENARIO = "aerial_transformation"
BASE = {"duration": 2.0, "sim.rotor_noise": True, "sim.seed": 5}
# control_rate 5000 Hz is faster than the 1 kHz physics: the scenario's validation refuses it.
GRID = {"gains.kt_p.2": [8.0, 12.0], "control_rate": [100.0, 5000.0]}


class Counter:
    """Wraps sweep.run_task to count the runs actually simulated (serial sweeps only)."""

    def __init__(self, monkeypatch):
        self.count = 0
        real = sw.run_task

        def counted(task):
            self.count += 1
            return real(task)

        monkeypatch.setattr(sw, "run_task", counted)


def physics(frame):
    skip = set(config.TIMING_METRICS) | {"run_wall_time_s"}
    return frame.set_index("run_id").sort_index()[[c for c in frame.columns if c not in skip and c != "run_id"]]


def test_rows_are_written_as_runs_finish_and_a_failed_run_is_recorded(tmp_path):
    seen = []

    def on_result(row):  # the row is in the file when the next run is still to come
        with open(tmp_path / sw.TABLE, newline="") as f:
            ids = [r["run_id"] for r in csv.DictReader(f)]
        seen.append((row["run_id"], ids))

    res = sweep(SCENARIO, grid=GRID, jobs=2, out_dir=tmp_path, base_overrides=BASE, progress=False,
                on_result=on_result)
    assert (res.executed, res.skipped, res.failed) == (4, 0, 2)
    assert [len(ids) for _, ids in seen] == [1, 2, 3, 4]
    assert all(rid in ids for rid, ids in seen)
    table = res.table.set_index("run_id")
    failed = table[table["status"] == "failed"]
    assert set(failed["control_rate"]) == {5000.0}
    assert failed["error"].str.contains("control_rate = 5000 Hz is faster than the physics").all()
    ok = table[table["status"] == "ok"]
    assert set(ok["control_rate"]) == {100.0} and ok["rms_rotation_error_deg.2"].notna().all()
    for rid in ok.index:
        metrics = json.loads((tmp_path / "runs" / rid / "metrics.json").read_text())
        assert metrics["rms_rotation_error_deg"][2] == ok.loc[rid, "rms_rotation_error_deg.2"]
        saved = json.loads((tmp_path / "runs" / rid / config.CONFIG_FILE).read_text())
        assert saved["settings"]["gains.kt_p"][2] == ok.loc[rid, "gains.kt_p.2"]
    for rid in failed.index:
        assert "ModelError" in (tmp_path / "runs" / rid / "error.txt").read_text()


def test_resume_skips_finished_runs(tmp_path, monkeypatch):
    counter = Counter(monkeypatch)
    first = sweep(SCENARIO, grid=GRID, jobs=1, out_dir=tmp_path, base_overrides=BASE, progress=False)
    assert counter.count == 4 and first.failed == 2
    # Again: only the failed runs are run again (and fail again); one row per run id.
    again = sweep(SCENARIO, grid=GRID, jobs=1, out_dir=tmp_path, base_overrides=BASE, progress=False)
    assert counter.count == 6 and (again.executed, again.skipped) == (2, 2)
    rows = ResultsTable(tmp_path / sw.TABLE).rows()
    assert len(rows) == 4 and len({r["run_id"] for r in rows}) == 4
    # A wider grid runs only its new points (and the failed ones).
    wider = dict(GRID, **{"gains.kt_p.2": [8.0, 12.0, 16.0]})
    third = sweep(SCENARIO, grid=wider, jobs=1, out_dir=tmp_path, base_overrides=BASE, progress=False)
    assert counter.count == 6 + 2 + 2 and (third.executed, third.skipped) == (4, 2)
    # Other base overrides are other runs.
    sweep(SCENARIO, grid={"gains.kt_p.2": [8.0]}, jobs=1, out_dir=tmp_path, progress=False,
          base_overrides=dict(BASE, duration=1.0))
    assert counter.count == 11
    # So is the same point on an edited URDF (here: one more comment line).
    edited = tmp_path / "edited.urdf"
    edited.write_text(spidar.default_urdf().read_text() + "<!-- edited -->\n")
    fourth = sweep(SCENARIO, grid={"gains.kt_p.2": [8.0]}, jobs=1, out_dir=tmp_path, progress=False,
                   base_overrides=BASE, urdf=edited)
    assert counter.count == 12 and fourth.executed == 1
    with pytest.raises(FileNotFoundError, match="missing.urdf"):
        sweep(SCENARIO, grid={"gains.kt_p.2": [8.0]}, jobs=1, out_dir=tmp_path, progress=False,
              urdf=tmp_path / "missing.urdf")


KILLED = """
import sys
from spidar.sweep import sweep
sweep("aerial_transformation", grid={"gains.kt_p.2": [6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0]}, jobs=1,
      out_dir=sys.argv[1], base_overrides={"duration": 5.0, "transform_start": 0.3}, progress=False)
"""


def test_killing_the_sweep_loses_no_finished_run(tmp_path, monkeypatch):
    table_path = tmp_path / sw.TABLE
    proc = subprocess.Popen([sys.executable, "-c", KILLED, str(tmp_path)])
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if table_path.is_file() and len(ResultsTable(table_path).rows()) >= 1:
                break
            time.sleep(0.005)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    done = [r["run_id"] for r in ResultsTable(table_path).rows() if r["status"] == "ok"]
    assert 1 <= len(done) < 8
    for rid in done:
        assert json.loads((tmp_path / "runs" / rid / "metrics.json").read_text())["scenario"] == SCENARIO
    # Run the same sweep again: the finished runs are kept, the rest run.
    counter = Counter(monkeypatch)
    res = sweep(SCENARIO, grid={"gains.kt_p.2": [6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0]}, jobs=1,
                out_dir=tmp_path, base_overrides={"duration": 5.0, "transform_start": 0.3}, progress=False)
    assert counter.count == 8 - len(done) and res.skipped == len(done)
    rows = ResultsTable(table_path).rows()
    assert len(rows) == 8 and {r["status"] for r in rows} == {"ok"} and set(done) <= {r["run_id"] for r in rows}


def test_dask_local_cluster_gives_the_local_metrics(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    grid = {"gains.kt_p.2": [8.0, 12.0], "control_rate": [100.0, 5000.0]}
    local = sweep(SCENARIO, grid=grid, jobs=1, out_dir=tmp_path / "local", base_overrides=BASE, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        remote = sweep(SCENARIO, grid=grid, scheduler=cluster.scheduler_address, out_dir=tmp_path / "dask",
                       base_overrides=BASE, progress=False)
    assert (remote.executed, remote.failed) == (4, 2)
    assert physics(remote.table).equals(physics(local.table))


def test_random_samples_are_seeded_and_within_their_ranges():
    ranges = {"gains.kf_p.2": (1.0, 4.0), "gait.cycles": (1, 3), "gains.kt_p": ([5, 5, 5], [10, 10, 20])}
    walk = config.resolve("walk")  # gait.cycles: a parameter of the walk preset
    a = sw.points({"duration": [1.0, 2.0]}, random=3, ranges=ranges, seed=4, probe=walk)
    assert a == sw.points({"duration": [1.0, 2.0]}, random=3, ranges=ranges, seed=4, probe=walk)
    assert a != sw.points({"duration": [1.0, 2.0]}, random=3, ranges=ranges, seed=5, probe=walk)
    assert len(a) == 6
    for p in a:
        assert 1.0 <= p["gains.kf_p.2"] <= 4.0 and isinstance(p["gait.cycles"], int) and 1 <= p["gait.cycles"] <= 3
        assert all(5 <= v <= 10 for v in p["gains.kt_p"][:2]) and 5 <= p["gains.kt_p"][2] <= 20
    with pytest.raises(ValueError, match="unknown setting 'gains.kfp.2'"):
        sw.points(random=1, ranges={"gains.kfp.2": (1, 2)})


def test_grid_and_range_parsing():
    assert sw.parse_grid(["gains.kf_p=[3,3,2],[4,4,3]", "allocation.solver=PROXQP,NLOPT_SLSQP", "duration=1,2.5"]) == {
        "gains.kf_p": [[3, 3, 2], [4, 4, 3]], "allocation.solver": ["PROXQP", "NLOPT_SLSQP"], "duration": [1, 2.5]}
    assert sw.parse_ranges(["gains.kf_p.2=1:3.5"]) == {"gains.kf_p.2": (1, 3.5)}
    for bad in (["gains.kf_p.2=3:1"], ["duration=a:b"], ["duration"]):
        with pytest.raises(ValueError):
            sw.parse_ranges(bad)


def test_table_survives_a_partial_last_line_and_widens_its_header(tmp_path):
    path = tmp_path / "t.csv"
    table = ResultsTable(path)
    table.append({"run_id": "a", "status": "failed", "error": "boom, with a comma", "x": 1.0})
    table.append({"run_id": "b", "status": "ok", "x": 2.0, "m.0": 0.5, "v": [1.0, 2.0]})
    with open(path, "a") as f:
        f.write("c,ok,,0.1,3.0,0.")       # a kill in the middle of a row
    table = ResultsTable(path)
    table.append({"run_id": "d", "status": "ok", "x": 4.0, "m.0": 0.25})
    frame = read_table(path)
    assert list(frame["run_id"]) == ["a", "b", "d"]
    assert frame.loc[0, "error"] == "boom, with a comma" and frame.loc[1, "v"] == [1.0, 2.0]
    assert frame.loc[2, "m.0"] == 0.25


def test_cli_sweep_and_its_errors(tmp_path, capsys):
    out = tmp_path / "cli"
    toml = tmp_path / "base.toml"
    toml.write_text("duration = 1.0\n[sim]\nseed = 2\n")
    argv = ["sweep", SCENARIO, "--grid", "gains.kt_p.2=8,12", "--config", str(toml), "--set", "duration=1.5",
            "--jobs", "1", "--out", str(out), "--no-progress", "--plot", "rms_rotation_error_deg.2"]
    assert cli_sweep.main(argv) == 0
    assert "2 runs: 2 run now, 0 already done, 0 failed" in capsys.readouterr().out
    assert (out / "sweep_plot.png").is_file()
    frame = read_table(out)
    saved = json.loads((out / "runs" / frame.loc[0, "run_id"] / config.CONFIG_FILE).read_text())
    assert saved["settings"]["duration"] == 1.5 and saved["seed"] == 2
    assert cli_sweep.main(argv) == 0
    assert "0 run now, 2 already done" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="unknown setting 'gains.kfp'; did you mean gains.kf_p"):
        cli_sweep.main(["sweep", SCENARIO, "--grid", "gains.kfp=1,2", "--out", str(out)])
    with pytest.raises(SystemExit, match="--random N needs at least one --range"):
        cli_sweep.main(["sweep", SCENARIO, "--random", "3", "--out", str(out)])


UNGUARDED = """
import sys
from spidar.sweep import sweep
sweep("hover", grid={"gains.kf_p.2": [2.0, 3.0]}, jobs=2, out_dir=sys.argv[1], base_overrides={"duration": 0.1},
      progress=False)
"""


def test_a_script_without_a_main_guard_is_told_what_is_wrong(tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text(UNGUARDED)
    proc = subprocess.run([sys.executable, str(script), str(tmp_path / "sw")], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode != 0
    assert 'if __name__ == "__main__":' in proc.stderr and "every run failed" in proc.stderr
