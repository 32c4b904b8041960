"""Stopping a long run: Ctrl-C (SIGINT) and SIGTERM end it between two control ticks.

The compiled loop calls Python's signal handlers between ticks (every 50 ms of wall time), so
KeyboardInterrupt reaches the caller of a run, a `ClosedLoop.step` or a sweep within that time.
SIGTERM, which by default kills the process at once (a streamed file left half-written, an
in-memory log lost), is turned into `Terminated`, a KeyboardInterrupt, while a run goes on: the
run stops the same way as on Ctrl-C. A run stopped either way raises `RunInterrupted`, which
carries the partial RunResult (its metrics marked ``partial``); the CLI writes it as the run's
outputs and exits with 130 (SIGINT) or 143 (SIGTERM).
"""
import contextlib
import signal
import threading


class Terminated(KeyboardInterrupt):
    """SIGTERM during a run (a KeyboardInterrupt, so that everything that cleans up after
    Ctrl-C cleans up after it too)."""


class RunInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C or SIGTERM: `result` is the partial RunResult (log and metrics up
    to the last tick, metrics["partial"] says where it stopped), `signal` 'SIGINT' or 'SIGTERM'."""

    def __init__(self, result, signal_name):
        super().__init__(f"{result.scenario}: run interrupted by {signal_name} at t = "
                         f"{result.metrics['partial']['sim_time_s']:.3f} s")
        self.result = result
        self.signal = signal_name

    @property
    def exit_code(self):
        return 143 if self.signal == "SIGTERM" else 130


def signal_name(err):
    """'SIGTERM' for Terminated, else 'SIGINT'."""
    return "SIGTERM" if isinstance(err, Terminated) else "SIGINT"


def _raise_terminated(signum, frame):
    raise Terminated("SIGTERM")


@contextlib.contextmanager
def sigterm_as_interrupt():
    """SIGTERM raises Terminated while the block runs (main thread only, and only where nobody
    has set a handler of their own); the handler that was there before is put back."""
    if threading.current_thread() is not threading.main_thread() \
            or signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield
        return
    signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
