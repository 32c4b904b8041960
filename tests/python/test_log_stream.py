"""Long runs: the log decimated (log_rate) and streamed to Parquet in chunks. The streamed
table is the in-memory log of the same settings, row for row; the file carries its units and
is written chunk by chunk; the metrics gathered from the chunks are those of the whole log."""
import json
import os

import numpy as np
import pyarrow.parquet as pq
import pytest

from spidar import _core, cli, experiments, logstream


def _assert_same_rows(table_log, log):
    names = [k for k in logstream.UNITS if k in log]
    assert set(names) <= set(table_log)
    for name in names:
        ours, theirs = table_log[name], np.asarray(log[name])
        assert ours.shape == theirs.shape and np.array_equal(ours, theirs), name


@pytest.mark.parametrize("log_rate,duration", [(0.0, 6.0), (20.0, 20.0)])
def test_the_streamed_table_is_the_in_memory_log(tmp_path, log_rate, duration):
    path = tmp_path / "hover.parquet"
    sizes = []

    def on_chunk(sim_time, rows):
        sizes.append((rows, os.path.getsize(path)))

    chunk = duration / 13.0 * 0.99  # 14 chunks, none on a row boundary
    streamed = experiments.run("hover", duration=duration, log_rate=log_rate, stream=path, chunk_time=chunk,
                               on_chunk=on_chunk)
    memory = experiments.run("hover", duration=duration, log_rate=log_rate)
    rows = 600 if log_rate == 0 else 400
    assert len(memory.log["time"]) == rows

    # Row for row, value for value (one table of every row group).
    table = pq.read_table(path)
    assert table.num_rows == rows
    _assert_same_rows(logstream.to_log(table), memory.log)
    frame = table.to_pandas()
    assert np.array_equal(frame["thrust.3"].to_numpy(), memory.log["thrust"][:, 3])

    # Written in chunks: one row group each, the file growing as they came.
    assert pq.ParquetFile(path).num_row_groups == len(sizes) == 14
    assert [r for r, _ in sizes] == sorted(r for r, _ in sizes) and sizes[0][0] < rows
    grown = [b for _, b in sizes]
    assert all(b2 > b1 for b1, b2 in zip(grown, grown[1:])), grown

    # Units in the schema, per field and for the whole file.
    units = logstream.units(path)
    assert units["time"] == "s" and units["thrust.0"] == "N" and units["q.11"] == "rad"
    assert units["joint_torque_peak.0"] == "N m" and units["base_velocity.2"] == "m/s"
    assert set(units) == set(table.column_names)
    assert table.schema.field("contact_normal.2").metadata[b"unit"] == b"N"
    meta = logstream.file_metadata(path)
    assert meta["scenario"] == "hover" and meta["log_rate"] == (log_rate or 100.0)
    assert meta["settings"]["duration"] == duration
    assert [p["label"] for p in meta["phases"]] == [p["label"] for p in memory.log["phases"]]

    # Metrics from the chunks: those of the whole log (sums in another order: 1e-12).
    ms, mm = streamed.metrics, memory.metrics
    for key in ("max_thrust_n", "max_abs_joint_torque_nm", "max_abs_joint_torque_peak_nm",
                "allocation_max_residual", "allocation_status_counts", "preset_mission", "fell",
                "run_max_tilt_deg", "run_min_base_height_m"):
        assert ms[key] == mm[key], key
    for key in ("rms_position_error_m", "rms_rotation_error_deg", "sim_time_s"):  # the loop's clock
        assert ms[key] == pytest.approx(mm[key], rel=1e-12), key
    assert len(ms["phases"]) == len(mm["phases"])
    for ps, pm in zip(ms["phases"], mm["phases"]):
        assert set(ps) == set(pm)
        for key, value in pm.items():
            assert ps[key] == (pytest.approx(value, rel=1e-12) if isinstance(value, (float, list)) else value), key
    assert ms["stream"] == {"path": str(path), "rows": rows, "row_groups": 14}
    assert streamed.stream == str(path) and "time" not in streamed.log


def test_a_decimated_row_keeps_its_intervals_peaks():
    full = experiments.run("leg_lift", duration=2.0)
    dec = experiments.run("leg_lift", duration=2.0, log_rate=10.0)
    assert len(dec.log["time"]) == 20
    for name in ("joint_torque_peak", "contact_normal_peak"):
        peaks = full.log[name].reshape(20, 10, -1).max(axis=1)
        assert np.array_equal(dec.log[name], peaks), name
    for name in ("time", "q", "contact_normal", "thrust"):
        assert np.array_equal(dec.log[name], full.log[name][::10]), name
    # The peak metric stays the run's peak; the sampled maximum is over fewer samples.
    assert dec.metrics["max_abs_joint_torque_peak_nm"] == full.metrics["max_abs_joint_torque_peak_nm"]
    assert dec.metrics["max_abs_joint_torque_nm"] <= full.metrics["max_abs_joint_torque_nm"]
    assert dec.metrics["sim_time_s"] == pytest.approx(full.metrics["sim_time_s"])


def test_take_log_drains_the_loop():
    lp = experiments.loop("hover", duration=2.0, log_rate=25.0)
    lp.step(10)
    first = lp.take_log()
    assert first["first_row"] == 0 and len(first["time"]) == 2  # rows of ticks 0 and 4; 8 still open
    assert len(lp.log()["time"]) == 1 and lp.rows == 3
    lp.run()
    rest = lp.take_log()
    assert rest["first_row"] == 2 and len(rest["time"]) == 48
    assert len(lp.take_log()["time"]) == 0 and len(lp.log()["time"]) == 0 and lp.rows == 50


def test_stream_and_log_rate_are_checked_before_the_run(tmp_path):
    with pytest.raises(ValueError, match=r"log_rate = 30 Hz does not divide control_rate = 100 Hz"):
        experiments.run("hover", duration=1.0, log_rate=30.0, stream=tmp_path / "x.parquet")
    with pytest.raises(ValueError, match=r"chunk_time = 0 must be a positive"):
        experiments.run("hover", duration=1.0, stream=tmp_path / "x.parquet", chunk_time=0)
    with pytest.raises(ValueError, match=r"is a directory"):
        experiments.run("hover", duration=1.0, stream=tmp_path)
    assert not (tmp_path / "x.parquet").exists()


def test_spidar_run_streams_with_its_options(tmp_path):
    out = tmp_path / "o"
    assert cli.main(["run", "hover", "--out", str(out), "--duration", "3", "--log-rate", "10", "--stream",
                     "--chunk-time", "1"]) == 0
    table = logstream.read(out / "log.parquet")
    assert table.num_rows == 30 and pq.ParquetFile(out / "log.parquet").num_row_groups == 3
    assert json.loads((out / "config.json").read_text())["settings"]["log_rate"] == 10.0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["stream"]["rows"] == 30 and len(metrics["rms_position_error_m"]) == 3
    assert not (out / "log.npz").exists()
    with pytest.raises(SystemExit, match=r"log_rate = 7 Hz does not divide"):
        cli.main(["run", "hover", "--out", str(out), "--duration", "1", "--log-rate", "7", "--stream"])


def test_streaming_a_preset_says_which_metrics_it_left_out(tmp_path):
    r = experiments.run("leg_lift", duration=0.5, stream=tmp_path / "l.parquet")
    assert r.metrics["not_computed"] == [experiments.StreamMetrics.NOT_COMPUTED["leg_lift"]]
    assert "final_position_error_m" not in r.metrics and len(r.metrics["phases"]) >= 1


def test_the_scenario_knows_its_log_interval():
    sc = _core.Scenario()
    assert sc.log_rate == 0.0
    sc.log_rate = 20.0
    assert sc.log_rate == 20.0
