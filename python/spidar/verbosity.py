"""The CLI's messages: the `spidar` logger on stderr, set by --quiet / --verbose.

A command's result (metrics JSON, the model summary, a tune's best point) goes to stdout;
everything said about the work (files written, phases, settings) goes through the `spidar`
logger, so a library user sees none of it unless they configure logging themselves.
"""
import argparse
import logging
import sys

logger = logging.getLogger("spidar")
logger.addHandler(logging.NullHandler())  # a library stays silent unless its user configures logging

_handler = None


def add_arguments(parser, top_level=True):
    """-q/--quiet and -v/--verbose on `parser`; on subcommands without a default of their own,
    so that `spidar -q run ...` and `spidar run ... -q` both work."""
    default = False if top_level else argparse.SUPPRESS
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-q", "--quiet", action="store_true", default=default, help="print errors only")
    group.add_argument("-v", "--verbose", action="store_true", default=default, help="also print debug messages")


def configure(args):
    """Send the `spidar` logger to the current stderr at the level --quiet/--verbose ask for."""
    global _handler
    quiet, verbose = getattr(args, "quiet", False), getattr(args, "verbose", False)
    if quiet and verbose:
        raise SystemExit("spidar: --quiet and --verbose exclude each other")
    if _handler is not None:  # main() may run many times in one process (tests, notebooks)
        logger.removeHandler(_handler)
    _handler = logging.StreamHandler(sys.stderr)
    _handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s" if verbose else "%(message)s"))
    logger.addHandler(_handler)
    logger.setLevel(logging.ERROR if quiet else logging.DEBUG if verbose else logging.INFO)
    return logger


def parse_and_run(parser, subparsers, argv=None):
    """Give every subcommand -q/-v, parse `argv` and run the chosen command's `func`; an
    exception it raises ends the program with one line naming it (its traceback with -v)."""
    for subparser in subparsers.choices.values():
        add_arguments(subparser, top_level=False)
    args = parser.parse_args(argv)
    configure(args)
    from . import interrupts

    try:
        with interrupts.sigterm_as_interrupt():  # SIGTERM stops a command like Ctrl-C
            return args.func(args)
    except KeyboardInterrupt as stop:  # Ctrl-C or SIGTERM: one line, the shell's exit code for the signal
        if getattr(args, "verbose", False):
            raise
        code = getattr(stop, "exit_code", 143 if isinstance(stop, interrupts.Terminated) else 130)
        print(f"spidar: {stop or 'interrupted'}" if isinstance(stop, interrupts.RunInterrupted)
              else f"spidar: interrupted by {interrupts.signal_name(stop)}", file=sys.stderr)
        raise SystemExit(code) from None
    except Exception as err:  # one line for the user; the traceback with -v
        if getattr(args, "verbose", False):
            raise
        from .cli_output import one_line

        raise SystemExit(one_line(err, getattr(args, "command", None))) from None
