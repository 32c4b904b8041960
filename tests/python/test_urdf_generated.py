"""The checked-in URDFs are what urdf/generate.py writes (they are generated, never edited)."""
import subprocess
import sys

import pytest

from conftest import REPO

CASES = [("spidar.urdf", []), ("variants/spidar_3legs.urdf", ["--legs", "3"]),
         ("variants/spidar_6legs.urdf", ["--legs", "6"]), ("variants/spidar_3links.urdf", ["--links-per-leg", "3"])]


@pytest.mark.parametrize("path,args", CASES, ids=[c[0] for c in CASES])
def test_checked_in_urdf_is_generated(path, args):
    generator = REPO / "urdf" / "generate.py"
    if not generator.is_file():
        pytest.skip("urdf/generate.py is in the source tree only")
    out = subprocess.run([sys.executable, str(generator), *args], check=True, capture_output=True, text=True).stdout
    assert out == (REPO / "urdf" / path).read_text(), f"urdf/{path} is stale: regenerate it (urdf/README.md)"
