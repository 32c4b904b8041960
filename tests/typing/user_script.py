"""A user's script as a type checker sees it: `mypy --strict` must pass on it with spidar
installed (tests/python/test_typing.py runs it; it is type-checked, not run)."""
from pathlib import Path

import numpy as np

import spidar
from spidar import experiments
from spidar.missions import Control, FlyTo, Hover, Land, Takeoff, Walk, Yaw


def slower(tick: spidar.ControlTick) -> None:
    tick.thrust = 0.99 * np.asarray(tick.thrust)


def main(out: Path) -> float:
    model = spidar.load_model()
    result = experiments.run("aerial_transformation", model=model, control_rate=40.0)
    rms: list[float] = result.metrics["rms_position_error_m"]
    experiments.write_outputs(result, out, figures=False)
    mission = [Walk(cycles=1), Takeoff(), FlyTo(waypoints=[np.array([0.0, 1.0, 0.0])], relative=True),
               Yaw(angle=0.5), Hover(duration=1.0), Control(callback=lambda tick: None, duration=0.1), Land()]
    lp = experiments.loop(mission=mission, duration=5.0)
    lp.step(100)
    state: spidar.SimulationState = lp.state
    print(state.base_position, experiments.measure(lp).metrics["fell"])
    experiments.run("hover", on_tick=slower, duration=0.5)
    return max(rms)


if __name__ == "__main__":
    print(main(Path("out")))
