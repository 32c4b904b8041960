"""Types of the CLI's numeric options: argparse refuses a value outside them with a message
naming the option ("argument --jobs: -1 is not an int >= 1")."""
import argparse
import math


def _int(text, low):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an int >= {low}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"{value} is not an int >= {low}")
    return value


def positive_int(text):
    """An int >= 1 (--jobs, --max-evals)."""
    return _int(text, 1)


def nonnegative_int(text):
    """An int >= 0 (--random, --seed)."""
    return _int(text, 0)


def positive_float(text):
    """A finite number > 0 (--fps)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text} is not a positive, finite number")
    return value
