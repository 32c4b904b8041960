"""`python -m spidar ...`: the `spidar` command line (spidar.cli) without the installed script."""
import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
