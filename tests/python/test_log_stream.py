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

    def on_chunk(sim_time, rows):  # each chunk reported is a closed part file, readable at once
        sizes.append((rows, len(list(path.glob("part-*.parquet"))), logstream.read(path).num_rows))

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
    assert np.array_equal(frame["thrust_3"].to_numpy(), memory.log["thrust"][:, 3])
    assert logstream.read(path).equals(table)

    # Written in chunks: one closed part file each, readable as they came.
    assert len(list(path.glob("part-*.parquet"))) == len(sizes) == 14
    assert [s[0] for s in sizes] == sorted(s[0] for s in sizes) and sizes[0][0] < rows
    assert [s[1] for s in sizes] == list(range(1, 15))
    assert all(read_rows == reported for reported, _, read_rows in sizes), sizes

    # Units in the schema, per field and for the whole file.
    units = logstream.units(path)
    assert units["time"] == "s" and units["thrust_0"] == "N" and units["q_11"] == "rad"
    assert units["joint_torque_peak_0"] == "N m" and units["base_velocity_2"] == "m/s"
    assert set(units) == set(table.column_names)
    assert table.schema.field("contact_normal_2").metadata[b"unit"] == b"N"
    meta = logstream.file_metadata(path)
    assert meta["closed"] is True and meta["partial"] is None and meta["rows"] == rows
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
    assert table.num_rows == 30 and len(list((out / "log.parquet").glob("part-*.parquet"))) == 3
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


def test_columns_have_plain_names_and_labels(tmp_path):
    path = tmp_path / "s.parquet"
    experiments.run("hover", duration=0.2, stream=path)
    labels = logstream.labels(path)
    names = experiments.load_model().joint_names
    assert labels["q_3"] == f"q[{names[3]}]" and labels["thrust_2"] == "thrust[rotor 2]"
    assert labels["contact_force_4"] == "contact_force[foot 1 y]" and labels["base_rpy_1"] == "base_rpy[pitch]"
    assert labels["time"] == "time" and set(labels) == set(logstream.units(path))
    assert all(c.replace("_", "").isalnum() for c in labels)  # usable unquoted in SQL and dataframes
    frame = logstream.read(path).to_pandas()
    assert frame.query("thrust_0 > 0").shape[0] == 20


def test_a_single_file_stream_of_the_earlier_format_still_reads(tmp_path):
    import pyarrow as pa
    path = tmp_path / "old.parquet"
    table = pa.table({"time": [0.0, 0.01], "thrust.0": [1.0, 2.0], "thrust.1": [3.0, 4.0]})
    table = table.replace_schema_metadata({"spidar.units": json.dumps({"time": "s", "thrust.0": "N",
                                                                      "thrust.1": "N"})})
    pq.write_table(table, path)
    log = logstream.to_log(logstream.read(path))
    assert np.array_equal(log["thrust"], [[1.0, 3.0], [2.0, 4.0]])
    assert logstream.units(path)["thrust.0"] == "N"


def test_reading_what_is_not_a_stream_names_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nope.parquet: no such log stream"):
        logstream.read(tmp_path / "nope.parquet")
    (tmp_path / "d").mkdir()
    with pytest.raises(ValueError, match=r"d: not a spidar log stream"):
        logstream.read(tmp_path / "d")
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(b"PAR1 truncated")
    with pytest.raises(ValueError, match=r"bad.parquet: not a readable Parquet file"):
        logstream.read(bad)
    path = tmp_path / "s.parquet"
    experiments.run("hover", duration=0.2, stream=path)
    (path / "part-000000.parquet").write_bytes(b"garbage")
    with pytest.raises(ValueError, match=r"part-000000.parquet: not a readable Parquet file"):
        logstream.read(path)
