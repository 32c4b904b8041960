"""The fly-over mission (examples/fly_over_gap.toml): walk to a 0.6 m gap, take off, fly over it,
land on the far side at a chosen spot, walk one cycle there; the numbers the README states. And
a walk toward a ledge too high to step is refused before a foot moves, naming the foot."""
from pathlib import Path

import numpy as np
import pytest

import spidar
from spidar import _core, config, experiments, rotations
from spidar.missions import Stand, Walk

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "examples" / "fly_over_gap.toml"
NEAR_EDGE, FAR_EDGE = 1.0, 1.6     # m, the gap's sides in the example


@pytest.fixture(scope="module")
def model():
    return spidar.load_model()


def test_fly_over_a_gap_and_walk_on(model):
    plan = config.resolve(mission=MISSION).plan()
    lp = _core.ClosedLoop(model, plan.scenario, plan.phases())
    lp.run()
    phases = experiments.measure(lp).metrics["phases"]
    assert [p["type"] for p in phases] == ["Stand", "Walk", "Takeoff", "Land", "Walk"]
    assert phases[1]["cycles"] == 1 and phases[4]["cycles"] == 1
    land = phases[3]
    print(f"\nfly over the gap: touchdown speed {land['touchdown_speed_mps']:.3f} m/s, largest foot force "
          f"{land['touchdown_max_foot_force_n']:.1f} N, "
          f"settled error {1000 * land['settled_position_error_m']:.1f} mm, "
          f"tilt {land['settled_tilt_deg']:.2f} deg; walk after: drift {phases[4]['drift_m']} m; "
          f"largest tilt {max(p['max_tilt_deg'] for p in phases):.2f} deg; {lp.time:.1f} s simulated")
    assert 0.0 < land["touchdown_speed_mps"] < 0.2 and not land["foot_left_floor"]
    assert land["settled_tilt_deg"] < 1.0 and land["settled_position_error_m"] < 0.01
    assert max(p["max_tilt_deg"] for p in phases) < 5.0
    log = lp.log()
    base = np.asarray(log["base_position"])
    rows = np.asarray(log["phase"])
    # Walked toward the edge on the near side, stood on the far side after the landing and
    # walked 0.2 m on there, the feet on its top (z = 0), clear of its edge.
    assert base[rows == 1][-1, 0] - base[0, 0] == pytest.approx(0.2, abs=0.03)
    assert base[rows == 4][-1, 0] - base[rows == 4][0, 0] == pytest.approx(0.2, abs=0.03)
    feet = model.compute(lp.state.robot_state()).contact_position_world
    assert np.allclose(feet[:, 2], 0.0, atol=3e-3)
    assert feet[:, 0].min() > FAR_EDGE
    # At the end of the first walk no foot stood nearer the near edge than the gait's margin.
    end = int(np.flatnonzero(rows == 1)[-1])
    quaternion = rotations.rpy_quaternion(np.asarray(log["base_rpy"])[end])
    state = _core.RobotState(base[end], quaternion, np.asarray(log["q"])[end], np.asarray(log["phi"])[end],
                             np.asarray(log["theta"])[end])
    before = model.compute(state).contact_position_world
    assert before[:, 0].max() <= NEAR_EDGE - plan.scenario.gait.edge_margin + 2e-3


def test_a_walk_onto_a_ledge_too_high_is_refused_naming_the_foot(model):
    cfg = config.resolve(mission=[Stand(duration=0.2), Walk(cycles=1)])
    sc = cfg.build()
    sc.terrain = _core.Terrain(boxes=[_core.TerrainBox(position=[0.95, 0.0, 0.0], size=[1.0, 2.0, 0.5])])
    lp = _core.ClosedLoop(model, sc, cfg.plan().phases())
    with pytest.raises(spidar.ModelError, match=r"creeping gait, cycle 1: foot \d \('.+'\).*out of reach.*"
                                                r"(the leg reaches|outside its range)"):
        lp.run()
