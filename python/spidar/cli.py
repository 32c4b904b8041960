"""spidar command line.

  spidar info                                  the robot's model summary
  spidar run SCENARIO --out DIR [options]      run a preset, write metrics, log and figures
  spidar run --mission FILE.toml --out DIR     run a mission of your own ([[phases]] tables)
  spidar run hover --duration 86400 --log-rate 10 --stream --out DIR
                                               a long run: the log streamed to DIR/log.parquet
  spidar preset-path NAME                      the TOML file of a preset (copy it, edit it, run it with --mission)
  spidar view RUN_DIR                          write RUN_DIR/replay.html, a 3D replay of the run
  spidar sweep / tune ...                      many runs over settings (spidar sweep -h)
"""
import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

from . import cli_output, config, interrupts, load_model, presets, verbosity
from .cli_sweep import add_subcommands

log = verbosity.logger

SCENARIOS = tuple(presets.available())


def cmd_info(args):
    model = load_model(args.urdf)
    print(f"robot '{model.name}' from {model.source}")
    print(f"  mass {model.total_mass:.4f} kg, {model.num_joints} leg joints, "
          f"{model.num_rotors} rotor modules, {model.num_feet} feet, {model.num_segments} segments")
    print(f"  max thrust per rotor {model.max_thrust.min():.1f} N; "
          f"hover thrust {model.total_mass * 9.80665 / model.num_rotors:.2f} N per rotor")
    data = model.compute(model.neutral_state())
    span = np.ptp(data.contact_position_world[:, :2], axis=0)
    print(f"  extended pose: CoG {np.round(data.cog_base, 4)} m, feet span {np.round(span, 3)} m")
    print("  inertia about the CoG [kg m^2]:")
    for row in data.inertia:
        print("   ", np.array2string(row, precision=5, suppress_small=True))
    return 0


def cmd_run(args):
    flags = {"duration": args.duration, "control_rate": args.control_rate, "sim.seed": args.seed,
             "log_rate": args.log_rate}
    if args.realistic:
        flags.update({f"sim.{key}": True for key in ("rotor_lag", "rotor_noise", "mocap_noise", "encoder_noise")})
        flags["sim.mocap_rate"] = 100.0
    flags = {k: v for k, v in flags.items() if v is not None}
    try:
        if args.scenario is None and not args.mission:
            names = ", ".join(p for p in presets.available() if p != presets.MISSION)
            raise ValueError(f"name a scenario ({names}) or give --mission FILE.toml")
        if args.scenario == presets.MISSION and not args.mission:
            raise ValueError("the 'mission' scenario needs --mission FILE.toml")
        if args.config and presets.read(args.config).phases is not None:
            raise ValueError(f"--config {args.config}: the file has [[phases]]: give a mission file with --mission "
                             f"(--config takes settings only)")
        # One value per setting, never one silently lost: an option and --set/--config both naming it.
        given = {**(config.read_toml(args.config)[1] if args.config else {}), **config.parse_pairs(args.set)}
        for key, value in flags.items():
            if key in given and given[key] != value:
                raise ValueError(f"setting '{key}' given twice: {given[key]!r} (--set/--config) and "
                                 f"{value!r} (its own option); give it once")
    except (ValueError, FileNotFoundError) as err:
        raise SystemExit(f"spidar run: {err}")
    overrides = flags
    log.debug("settings given: %s", overrides or "none")
    from . import experiments

    # Everything checked, then the output place: a run must not end in a directory that cannot be made.
    try:
        cfg = config.resolve(args.scenario, toml=args.config, overrides=overrides, pairs=args.set, urdf=args.urdf,
                             mission=args.mission, profile=args.profile, terrain=args.terrain)
    except (ValueError, FileNotFoundError) as err:
        raise SystemExit(f"spidar run: {err}")
    log.debug("scenario %s, URDF %s", cfg.scenario, cfg.urdf)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SystemExit(f"spidar run: --out {out}: cannot create the directory ({err.strerror or err})")
    if not os.access(out, os.W_OK):
        raise SystemExit(f"spidar run: --out {out}: the directory is not writable")
    stream = out / "log.parquet" if args.stream else None
    progress = None if getattr(args, "quiet", False) else cli_output.Progress(cfg.plan().scenario.duration)
    try:
        result = config.run(cfg, load_model(args.urdf), stream=stream, chunk_time=args.chunk_time,
                            on_chunk=progress)
    except (ValueError, FileNotFoundError) as err:
        raise SystemExit(f"spidar run: {err}")
    except interrupts.RunInterrupted as stop:  # Ctrl-C or SIGTERM: the partial run written, then out
        if progress:
            progress.close()
            progress = None
        _write_partial(cfg, stop, out, stream)
        raise
    finally:
        if progress:
            progress.close()
    if stream is not None:  # the log is on disk only: no log.npz, no figures (they need it whole)
        files = [config.save(cfg, out), *experiments.write_streamed_outputs(result, out)]
    else:
        files = [config.save(cfg, out), *experiments.write_outputs(result, out, figures=not args.no_figures)]
    m = result.metrics
    # The result on stdout (a table, or one JSON line with --json); the phases and the files
    # written are messages.
    if args.json:
        print(cli_output.result_json(m))
    else:
        print(f"{result.scenario}: {m['sim_time_s']:.1f} s simulated in {m['wall_time_s']:.2f} s "
              f"(x{m['real_time_factor']:.1f} real time)")
        print(cli_output.metrics_table(m, (result.meta or {}).get("kind", presets.MISSION)))
    log.info(cli_output.phase_table(m))
    if args.json and "paper" in m:
        log.info("paper: %s", json.dumps(m["paper"]))
    log.info("wrote %s", ", ".join(str(f) for f in files))
    return 0


def _write_partial(cfg, stop, out, stream):
    """The outputs of a run stopped by Ctrl-C or SIGTERM (no figures: the process is leaving);
    metrics.json says where it stopped (metrics["partial"])."""
    from . import experiments

    result = stop.result
    if stream is not None:
        files = [config.save(cfg, out), *experiments.write_streamed_outputs(result, out)]
    else:
        files = [config.save(cfg, out), *experiments.write_outputs(result, out, figures=False)]
    mark = result.metrics["partial"]
    log.warning("%s: stopped by %s at t = %.2f s of %.2f s; the partial run is in %s", result.scenario,
                mark["signal"], mark["sim_time_s"], mark["planned_duration_s"], ", ".join(str(f) for f in files))


def cmd_preset_path(args):
    try:
        print(presets.preset_path(args.name))
    except ValueError as err:
        raise SystemExit(f"spidar preset-path: {err}")
    return 0


def main(argv=None):
    from . import __version__

    parser = cli_output.Parser(prog="spidar", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"spidar {__version__}")
    verbosity.add_arguments(parser)
    sub = parser.add_subparsers(dest="command", required=True, metavar="{info,run,preset-path,view,export,sweep,tune}")
    info = sub.add_parser("info", help="load the robot and print its model summary")
    info.add_argument("--urdf", default=None, help="URDF file (default: the shipped SPIDAR)")
    info.set_defaults(func=cmd_info)

    run = sub.add_parser("run", help="run a scenario and write metrics.json, log.npz and figures")
    run.add_argument("scenario", nargs="?", choices=SCENARIOS, default=None,
                     help="a preset (its settings and mission); with --mission, its settings only")
    run.add_argument("--mission", metavar="FILE.toml", default=None,
                     help="run the [[phases]] of FILE.toml (its other keys are settings)")
    run.add_argument("--out", required=True, help="output directory")
    run.add_argument("--terrain", metavar="FILE.toml", default=None,
                     help="the ground: a TOML file of a [terrain] table, in place of the preset's or the mission's")
    run.add_argument("--urdf", default=None)
    run.add_argument("--duration", type=float, default=None, help="simulated seconds")
    run.add_argument("--control-rate", type=float, default=None, help="controller rate, Hz (default 100)")
    run.add_argument("--realistic", action="store_true",
                     help="rotor lag and noise, 100 Hz motion capture with noise, encoder noise")
    run.add_argument("--seed", type=int, default=None)
    run.add_argument("--log-rate", type=float, default=None, metavar="HZ",
                     help="log rows per second (the setting log_rate; default: every control tick)")
    run.add_argument("--stream", action="store_true",
                     help="stream the log to OUT/log.parquet in chunks (bounded memory; no log.npz, no figures)")
    run.add_argument("--chunk-time", type=float, default=60.0, metavar="S",
                     help="with --stream: simulated seconds per chunk written (default 60)")
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON line instead of a table")
    run.add_argument("--no-figures", action="store_true",
                     help="write the metrics, the log and the config only (figures cost seconds per run)")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="any scenario setting, e.g. gains.kf_p=[3.6,3.6,2.8] or allocation.w2=1")
    run.add_argument("--config", metavar="FILE.toml", help="settings from a TOML file; --set wins")
    run.add_argument("--profile", metavar="NAME", action="append",
                     help="a shipped settings profile (hardware, authors) or a profile TOML; repeat it or join "
                          "names with commas (later ones win); --config and --set win")
    run.set_defaults(func=cmd_run)
    path = sub.add_parser("preset-path", help="print the TOML file of a preset (a mission file to copy and edit)")
    path.add_argument("name", help="a preset: " + ", ".join(SCENARIOS))
    path.set_defaults(func=cmd_preset_path)
    add_subcommands(sub)
    from . import viewer  # spidar view
    viewer.add_subcommand(sub)
    from . import export  # spidar export
    export.add_subcommand(sub)
    return verbosity.parse_and_run(parser, sub, argv)


if __name__ == "__main__":
    sys.exit(main())
