"""The CLI for people: a table of the run's numbers beside the paper's (or one JSON line with
--json), a progress line for long runs, "did you mean" for a mistyped name, one-line errors
(the traceback with -v) and the extra to install for a missing package."""
import functools
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import spidar
from spidar import cli, cli_output, metrics


def _hover(tmp_path, *flags):
    return cli.main(["run", "hover", "--out", str(tmp_path / "out"), "--duration", "0.3", "--no-figures", *flags])


def test_a_run_prints_a_table_of_its_numbers_beside_the_papers(tmp_path, capsys):
    assert _hover(tmp_path) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("hover: 0.3 s simulated in ") and "real time" in out[0]
    header = out[1].split()
    assert header == ["metric", "ours", "paper", "unit"]
    rows = {line.split()[0]: line for line in out[2:]}
    assert set(rows) == {"rms_position_error_m", "rms_rotation_error_deg", *metrics.OVERALL_HEADLINES}
    assert "[0.014, 0.023, 0.038]" in rows["rms_position_error_m"] and rows["rms_position_error_m"].endswith(" m")
    assert rows["fell"].split()[1] == "no"
    assert all(len(line) < 100 for line in out)


def test_json_gives_the_machine_readable_line(tmp_path, capsys):
    assert _hover(tmp_path, "--json") == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 1 and json.loads(out[0])["scenario"] == "hover"


@pytest.mark.parametrize("value,text", [(1.2563425740655282e-14, "0"), (0.0123456, "0.0123"), (12345.6, "1.23e+04"),
                                        (True, "yes"), (3, "3"), ([0.1, 2e-13], "[0.1, 0]"), (None, "-")])
def test_numbers_are_rounded_for_reading(value, text):
    assert cli_output.number(value) == text


@pytest.mark.parametrize("argv,near", [(["rn", "hover"], "'run'"), (["run", "hovr", "--out", "x"], "'hover'"),
                                       (["run", "seamles", "--out", "x"], "'seamless'"),
                                       (["tune", "hover", "--out", "x", "--metric", "m", "--algorithm", "bobyqua"],
                                        "'bobyqa'")])
def test_a_mistyped_name_gets_did_you_mean(argv, near, capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(argv)
    assert done.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"did you mean {near}" in err[0], err


def test_errors_are_one_line_and_the_traceback_comes_with_verbose(tmp_path):
    with pytest.raises(SystemExit) as done:
        cli.main(["info", "--urdf", str(tmp_path / "missing.urdf")])
    assert str(done.value).startswith("spidar info: ") and "missing.urdf" in str(done.value)
    assert "\n" not in str(done.value)
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint")
    with pytest.raises(SystemExit) as done:
        cli.main(["info", "--urdf", str(bad)])
    assert "bad.urdf" in str(done.value) and "\n" not in str(done.value)
    with pytest.raises(Exception) as raised:
        cli.main(["-v", "info", "--urdf", str(bad)])
    assert not isinstance(raised.value, SystemExit)


def test_a_missing_package_names_the_extra_that_installs_it():
    err = ModuleNotFoundError("No module named 'meshcat'", name="meshcat")
    assert cli_output.one_line(err, "view") == \
        "spidar view: needs the Python package meshcat: pip install 'spidar-testbed[viz]'"
    assert "[ros]" in cli_output.one_line(ModuleNotFoundError("x", name="mcap_ros2.writer"), "export")
    full = OSError(28, "No space left on device", "/data/out/log.npz")
    assert cli_output.one_line(full, "run") == \
        "spidar run: the disk is full (/data/out/log.npz): free space or give another --out"


def test_the_progress_line_shows_time_speed_and_eta_then_goes():
    stream = io.StringIO()
    progress = cli_output.Progress(100.0, stream=stream, after=0.0, every=0.0)
    progress(25.0, 2500)
    text = stream.getvalue()
    assert "25.0/100.0 s simulated" in text and "real time" in text and "ETA" in text and "[#####" in text
    progress.close()
    assert stream.getvalue().endswith("\r")
    quiet = io.StringIO()
    slow_to_start = cli_output.Progress(100.0, stream=quiet, after=3600.0)
    slow_to_start(50.0)
    slow_to_start.close()
    assert quiet.getvalue() == ""  # a short run draws nothing


def test_a_run_in_memory_shows_the_progress_line_too_and_quiet_hides_it(tmp_path, capsys, monkeypatch):
    # The line drawn from the first call on: a short run stands for a long one.
    monkeypatch.setattr(cli_output, "Progress", functools.partial(cli_output.Progress, after=0.0, every=0.0))
    assert _hover(tmp_path) == 0
    err = capsys.readouterr().err
    drawn = [part for part in err.split("\r") if "s simulated" in part]
    assert drawn and all("/0.3 s simulated" in d and "real time" in d and "ETA" in d for d in drawn)
    assert _hover(tmp_path, "-q") == 0
    assert "s simulated" not in capsys.readouterr().err


def test_python_dash_m_spidar_is_the_command_line():
    env = {**os.environ, "PYTHONPATH": str(Path(spidar.__file__).resolve().parents[1])}
    done = subprocess.run([sys.executable, "-m", "spidar", "--version"], capture_output=True, text=True, env=env,
                          timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == f"spidar {spidar.__version__}", done.stderr
    wrong = subprocess.run([sys.executable, "-m", "spidar", "rn"], capture_output=True, text=True, env=env,
                           timeout=120)
    assert wrong.returncode == 2 and "did you mean 'run'" in wrong.stderr
