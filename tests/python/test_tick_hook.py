"""The per-tick Python hook of run_scenario: the optional path for custom controllers."""
import numpy as np
import pytest

import spidar
from spidar import experiments


def test_a_hook_that_changes_nothing_changes_nothing(model):
    times = []
    plain = experiments.run("hover", model, duration=1.0)
    hooked = experiments.run("hover", model, duration=1.0, on_tick=lambda tick: times.append(tick.time))
    assert len(times) == len(plain.log["time"]) == 100
    assert np.allclose(times, plain.log["time"], atol=1e-12)
    for key in ("base_position", "q", "thrust", "joint_torque"):
        assert np.array_equal(plain.log[key], hooked.log[key]), key


def test_the_hook_sees_sensors_and_its_commands_are_applied_and_logged(model):
    seen = {}

    def more_thrust(tick):
        seen.setdefault("aerial", tick.aerial)
        seen.setdefault("q", np.array(tick.sensors.q))
        tick.thrust = 1.05 * tick.thrust

    plain = experiments.run("hover", model, duration=1.0)
    boosted = experiments.run("hover", model, duration=1.0, on_tick=more_thrust)
    assert seen["aerial"] and seen["q"].shape == (model.num_joints,)
    # The first tick starts from the same state: the logged command is the hook's.
    assert np.allclose(boosted.log["thrust_command"][0], 1.05 * plain.log["thrust_command"][0])
    # 5 % more thrust than the controller asked for: the robot climbs away from its target.
    assert boosted.log["base_position"][-1, 2] - plain.log["base_position"][-1, 2] > 0.05


def test_joint_targets_from_the_hook_are_held_over_the_tick(model):
    """On the ground the built-in profiles are sampled every physics step; targets set by the
    hook are held, so the servos follow the hook, not the planner."""
    lifted = model.standing_joint_angles(np.radians(-16.0), 1.5)
    lifted[1] -= 0.05  # leg 1's inner pitch, raised a little against the planner's targets

    def hold(tick):
        tick.joint_targets = lifted

    plain = experiments.run("leg_lift", model, duration=1.5, lift_start=10.0)
    r = experiments.run("leg_lift", model, duration=1.5, lift_start=10.0, on_tick=hold)
    assert np.allclose(r.log["q_target"], lifted)
    # The hip follows (as far as the foot on the floor lets it); without the hook it stays.
    assert abs(plain.log["q"][-1, 1] - (lifted[1] + 0.05)) < 0.002
    assert r.log["q"][-1, 1] < lifted[1] + 0.05 - 0.02


@pytest.mark.parametrize("field, value, message", [
    ("thrust", np.ones(3), "thrust has size 3, expected 8"),
    ("phi", np.full(8, np.nan), r"phi\[0\] is not finite"),
    ("joint_feedforward", np.full(16, np.inf), r"joint_feedforward\[0\] is not finite"),
])
def test_bad_commands_from_the_hook_are_refused(model, field, value, message):
    def bad(tick):
        setattr(tick, field, value)

    with pytest.raises(spidar.ModelError, match=message):
        experiments.run("hover", model, duration=0.1, on_tick=bad)


def test_an_exception_in_the_hook_ends_the_run_and_propagates(model):
    def broken(tick):
        if tick.time > 0.05:
            raise RuntimeError("my controller broke")

    with pytest.raises(RuntimeError, match="my controller broke"):
        experiments.run("hover", model, duration=1.0, on_tick=broken)
    with pytest.raises(TypeError, match="on_tick must be callable"):
        sc = experiments.make_scenario("hover")
        spidar._core.run_scenario(model, sc, experiments.make_mission("hover"), 3)
