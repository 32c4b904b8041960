"""The `sweep` and `tune` subcommands of the spidar CLI, and `load_overrides` for
`spidar run --config FILE.toml`.

  spidar sweep SCENARIO --grid KEY=V1,V2 ... [--random N --range KEY=LO:HI ...] [--jobs N]
               [--scheduler ADDRESS] [--set KEY=VALUE ...] [--config FILE.toml] --out DIR
  spidar tune SCENARIO --param KEY=LO:HI ... --metric NAME [--algorithm bobyqa]
              [--max-evals N] [--set KEY=VALUE ...] [--config FILE.toml] --out DIR

Also runnable alone: python -m spidar.cli_sweep sweep ...
"""
import argparse
import json
import sys

from . import config as cfg
from . import cli_args, cli_output, verbosity

log = verbosity.logger

def _base_overrides(args):
    """--config FILE.toml (settings only), then --set KEY=VALUE (later wins); checked by the
    sweep against its scenario (config.resolve)."""
    base = {}
    if args.config:
        named, settings, phases = cfg.read_toml(args.config)
        if phases is not None:
            raise ValueError(f"--config {args.config}: the file has [[phases]]: give it with --mission")
        base.update(settings)
    base.update(cfg.parse_pairs(args.set))
    return base


def _progress(args):
    """The progress bar, unless --no-progress or --quiet."""
    return not args.no_progress and not getattr(args, "quiet", False)


def _common(parser):
    from .presets import available

    parser.add_argument("scenario", choices=available())
    parser.add_argument("--mission", metavar="FILE.toml", default=None,
                        help="run the [[phases]] of FILE.toml instead of the preset's (with scenario 'mission' "
                             "or a preset's settings); phase fields sweep as phases.<i>.<field>")
    parser.add_argument("--out", required=True, help="output directory (re-run to resume)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="a setting for every run, e.g. duration=5 or sim.rotor_noise=True")
    parser.add_argument("--config", metavar="FILE.toml", help="settings for every run from a TOML file")
    parser.add_argument("--urdf", default=None, help="URDF file (default: the shipped SPIDAR)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def cmd_sweep(args):
    from . import sweep as sw

    try:
        base = _base_overrides(args)
        grid = sw.parse_grid(args.grid)
        ranges = sw.parse_ranges(args.range)
        if args.random and not ranges:
            raise ValueError("--random N needs at least one --range KEY=LO:HI")
        if not grid and not args.random:
            raise ValueError("give --grid KEY=V1,V2 and/or --random N with --range KEY=LO:HI")
        result = sw.sweep(args.scenario, grid=grid, random=args.random, ranges=ranges, jobs=args.jobs,
                          scheduler=args.scheduler, out_dir=args.out, base_overrides=base,
                          seed=args.seed, urdf=args.urdf, progress=_progress(args), mission=args.mission)
    except (ValueError, RuntimeError) as err:
        raise SystemExit(f"spidar sweep: {err}")
    print(f"{len(result.table)} runs: {result.executed} run now, {result.skipped} already done, "
          f"{result.failed} failed; table {result.out_dir / sw.TABLE}")
    if result.executed and result.failed == result.executed:
        first = result.table["error"].dropna()
        log.error(f"spidar sweep: every run failed; the first error: {first.iloc[0] if len(first) else '?'}")
        return 1
    if args.plot:
        from . import sweep_plots

        keys = list(grid) or list(ranges)
        if len(keys) == 1:
            path = result.out_dir / "sweep_plot.png"
            sweep_plots.metric_vs_gain(result, keys[0], args.plot, path)
        else:
            path = result.out_dir / "sweep_heatmap.png"
            sweep_plots.heatmap(result, keys[0], keys[1], args.plot, path)
        log.info("wrote %s", path)
    return 0


def cmd_tune(args):
    from . import sweep as sw
    from . import tune as tn

    try:
        base = _base_overrides(args)
        params = sw.parse_ranges(args.param)
        if not params:
            raise ValueError("give at least one --param KEY=LO:HI")
        result = tn.tune(args.scenario, params, args.metric, algorithm=args.algorithm,
                         max_evals=args.max_evals, out_dir=args.out, base_overrides=base,
                         maximize=args.maximize, urdf=args.urdf, progress=_progress(args),
                         mission=args.mission)
    except (ValueError, ImportError, RuntimeError) as err:
        raise SystemExit(f"spidar tune: {err}")
    print(json.dumps({"best_params": result.best_params, args.metric: result.best_value,
                      "evaluations": result.evaluations, "stopped": result.message}))
    log.info(f"history {result.out_dir / sw.TABLE}, best {result.out_dir / 'best.json'}")
    return 0


def add_subcommands(subparsers):
    """Register `sweep` and `tune` on an argparse subparsers object."""
    from .tune import ALGORITHMS

    sweep = subparsers.add_parser("sweep", help="run a scenario over a grid or random samples of settings",
                                  description="Run SCENARIO at every point of the grid (and/or at random "
                                  "samples); writes DIR/results.csv as runs finish, resumes when re-run.")
    _common(sweep)
    sweep.add_argument("--grid", action="append", metavar="KEY=V1,V2",
                       help="values of one setting (vectors as [x,y,z]); several --grid make a product")
    sweep.add_argument("--random", type=cli_args.nonnegative_int, default=0, metavar="N", help="N random samples of the --range's")
    sweep.add_argument("--range", action="append", metavar="KEY=LO:HI", help="range for --random samples")
    sweep.add_argument("--seed", type=int, default=0, help="seed of the random samples (default 0)")
    sweep.add_argument("--jobs", type=cli_args.positive_int, default=None, help="worker processes (default: all cores)")
    sweep.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on the Dask cluster at ADDRESS, e.g. tcp://10.0.0.1:8786")
    sweep.add_argument("--plot", metavar="METRIC", default=None,
                       help="also draw METRIC against the swept setting (a heat map for two)")
    sweep.set_defaults(func=cmd_sweep)

    tune = subparsers.add_parser("tune", help="minimise a metric over settings with NLopt",
                                 description="Minimise METRIC of SCENARIO over the --param settings, "
                                 "each evaluation a full simulation; the history is written like a sweep's.")
    _common(tune)
    tune.add_argument("--param", action="append", metavar="KEY=LO:HI",
                      help="a setting to tune and its bounds (a vector's component: gains.kf_p.2)")
    tune.add_argument("--metric", required=True,
                      help="e.g. drift_yaw_deg, rms_position_error_m.2, rms_position_error_m.max")
    tune.add_argument("--algorithm", default="bobyqa", choices=list(ALGORITHMS))
    tune.add_argument("--max-evals", type=cli_args.positive_int, default=30, help="simulations at most (default 30)")
    tune.add_argument("--maximize", action="store_true", help="maximise the metric instead")
    tune.set_defaults(func=cmd_tune)
    return subparsers


def main(argv=None):
    parser = cli_output.Parser(prog="spidar", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    verbosity.add_arguments(parser)
    sub = add_subcommands(parser.add_subparsers(dest="command", required=True))
    return verbosity.parse_and_run(parser, sub, argv)


if __name__ == "__main__":
    sys.exit(main())
