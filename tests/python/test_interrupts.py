"""Ctrl-C and SIGTERM stop every long call into C++ between two ticks, and the run so far is
kept (written as a partial run); a streamed run killed with SIGKILL keeps every chunk it
reported written. Each case runs in a subprocess that is signalled mid-run; the time from the
signal to the process's exit is printed (the bound asserted is generous: machines are loaded)."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import spidar
from spidar import logstream

PACKAGE_ROOT = Path(spidar.__file__).resolve().parents[1]  # the package under test: a checkout's or the wheel's
BOUND_S = 5.0  # exit after the signal; typically well under 1 s (the loop checks every 50 ms)


def _env():
    return {**os.environ, "PYTHONPATH": str(PACKAGE_ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _start(tmp_path, body):
    script = tmp_path / "job.py"
    script.write_text("import sys\nif __name__ == '__main__':\n" + textwrap.indent(textwrap.dedent(body), "    "))
    # SIGINT as a terminal gives it: a suite started in the background of a shell without job
    # control (`cmd &` in a script) has SIGINT ignored, and a child would inherit that.
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=_env(), start_new_session=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    return p


def _wait_line(p, prefix):
    while True:
        line = p.stdout.readline()
        assert line, f"the job ended before printing {prefix!r}: {p.stderr.read()[-2000:]}"
        if line.startswith(prefix):
            return line


def _signal_and_time(p, sig, what):
    t0 = time.perf_counter()
    p.send_signal(sig)
    try:
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    latency = time.perf_counter() - t0
    print(f"{what}: {signal.Signals(sig).name} -> exit {p.returncode} in {latency:.3f} s")
    return latency, out, err


def _cli(argv):
    return f"""
    from spidar import cli
    print("start", flush=True)
    sys.exit(cli.main({argv!r}))
    """


def test_ctrl_c_stops_an_in_memory_run_at_once_and_writes_the_partial_run(tmp_path):
    out = tmp_path / "run"
    p = _start(tmp_path, _cli(["run", "hover", "--duration", "600", "--out", str(out)]))
    _wait_line(p, "start")
    time.sleep(1.5)
    latency, _, err = _signal_and_time(p, signal.SIGINT, "spidar run (in memory)")
    assert p.returncode == 130, err
    assert latency < BOUND_S
    assert "interrupted by SIGINT" in err and "Traceback" not in err
    metrics = json.loads((out / "metrics.json").read_text())
    mark = metrics["partial"]
    assert mark["signal"] == "SIGINT" and 0 < mark["sim_time_s"] < 600 and mark["planned_duration_s"] == 600
    with np.load(out / "log.npz") as log:
        assert len(log["time"]) == mark["ticks"] > 0
        assert log["time"][-1] == pytest.approx(mark["sim_time_s"] - 0.01)
    assert metrics["sim_time_s"] == pytest.approx(mark["sim_time_s"])


def test_sigterm_closes_a_streamed_run_like_ctrl_c(tmp_path):
    out = tmp_path / "run"
    p = _start(tmp_path, _cli(["run", "hover", "--duration", "600", "--out", str(out), "--stream", "--chunk-time",
                               "2", "-q"]))
    _wait_line(p, "start")
    time.sleep(1.5)
    latency, _, err = _signal_and_time(p, signal.SIGTERM, "spidar run --stream")
    assert p.returncode == 143, err
    assert latency < BOUND_S
    meta = logstream.file_metadata(out / "log.parquet")
    assert meta["closed"] is True and meta["partial"]["signal"] == "SIGTERM"
    table = logstream.read(out / "log.parquet")
    metrics = json.loads((out / "metrics.json").read_text())
    # Every row that ran is on disk, the chunk in progress too.
    assert table.num_rows == metrics["stream"]["rows"] == meta["rows"] == meta["partial"]["ticks"] > 0
    assert metrics["partial"]["signal"] == "SIGTERM"


def test_sigkill_mid_stream_loses_no_chunk_reported_written(tmp_path):
    path = tmp_path / "log.parquet"
    p = _start(tmp_path, f"""
    from spidar import experiments
    def report(sim_time, rows):
        print("chunk", rows, flush=True)
    experiments.run("hover", duration=600, stream={str(path)!r}, chunk_time=0.5, on_chunk=report)
    """)
    reported = [int(_wait_line(p, "chunk").split()[1]) for _ in range(6)]
    p.kill()  # SIGKILL: no handler, no cleanup
    p.communicate(timeout=30)
    table = logstream.read(path)
    parts = sorted(path.glob("part-*.parquet"))
    print(f"SIGKILL after {len(reported)} chunks reported ({reported[-1]} rows): {len(parts)} part files, "
          f"{table.num_rows} rows read back")
    assert len(parts) >= len(reported) and table.num_rows >= reported[-1]
    assert table.num_rows == 50 * len(parts)  # whole chunks only
    t = table.column("time").to_numpy()
    assert np.allclose(np.diff(t), 0.01)  # in order, none missing, none twice
    assert logstream.file_metadata(path)["closed"] is False


def test_ctrl_c_stops_a_long_step_of_the_loop(tmp_path):
    p = _start(tmp_path, """
    from spidar import experiments
    lp = experiments.loop("hover", duration=3600.0)
    print("start", flush=True)
    try:
        lp.step(10 ** 7)
    except KeyboardInterrupt:
        print("stopped at", lp.ticks, flush=True)
        lp.step(3)  # the loop is between two ticks and steps on
        print("then", lp.ticks, flush=True)
        raise
    """)
    _wait_line(p, "start")
    time.sleep(1.0)
    latency, out, err = _signal_and_time(p, signal.SIGINT, "ClosedLoop.step(10**7)")
    assert latency < BOUND_S and "KeyboardInterrupt" in err
    stopped = int(out.split("stopped at")[1].split()[0])
    assert stopped > 0 and f"then {stopped + 3}" in out


def test_ctrl_c_stops_a_long_physics_step(tmp_path):
    p = _start(tmp_path, """
    import spidar
    sim = spidar.Simulation(spidar.load_model())
    print("start", flush=True)
    sim.step(10 ** 8)
    """)
    _wait_line(p, "start")
    time.sleep(1.0)
    latency, _, err = _signal_and_time(p, signal.SIGINT, "Simulation.step(10**8)")
    assert latency < BOUND_S and "KeyboardInterrupt" in err


@pytest.mark.parametrize("command", [
    ["sweep", "hover", "--set", "duration=600", "--grid", "sim.seed=1,2,3", "--jobs", "2", "--no-progress"],
    ["tune", "hover", "--set", "duration=600", "--param", "gains.kf_p.2=1:10", "--metric",
     "rms_position_error_m.2", "--max-evals", "3", "--no-progress"],
], ids=["sweep", "tune"])
def test_ctrl_c_stops_sweeps_and_tuning(tmp_path, command):
    p = _start(tmp_path, _cli([*command, "--out", str(tmp_path / "out")]))
    _wait_line(p, "start")
    time.sleep(5.0)  # the workers are in their runs
    latency, _, err = _signal_and_time(p, signal.SIGINT, f"spidar {command[0]}")
    assert p.returncode == 130, err
    assert latency < BOUND_S and "Traceback" not in err
