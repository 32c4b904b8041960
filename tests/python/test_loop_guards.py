"""Bindings that cannot be driven into undefined behaviour: one thread at a time, no
re-entrant stepping from hooks, ticks that stay valid past their call, loop properties whose
in-place edits either work or are refused, strict integers and callback results."""
import threading

import numpy as np
import pytest

import spidar
from spidar import experiments
from spidar.missions import Control, Hover


def _hover_loop(model, on_tick=None, duration=2.0):
    return experiments.loop("hover", model, on_tick=on_tick, duration=duration)


def test_a_second_thread_gets_loop_busy_error_not_a_crash(model):
    lp = _hover_loop(model, duration=30.0)
    started, errors = threading.Event(), []

    def slow_hook(tick):
        started.set()

    lp.set_hook(slow_hook)
    worker = threading.Thread(target=lambda: lp.step(1500))
    worker.start()
    started.wait(10)
    for _ in range(20):  # the loop is inside step in the other thread (the hook took the GIL)
        try:
            lp.step(1)
        except spidar.LoopBusyError as err:
            errors.append(str(err))
            break
    worker.join()
    assert errors and "another thread" in errors[0]
    assert lp.ticks == 1500 + (0 if errors else 1)


@pytest.mark.parametrize("call", ["step", "run", "reset", "take_log"])
def test_a_hook_cannot_step_or_reset_its_own_loop(model, call):
    lp = _hover_loop(model)
    lp.set_hook(lambda tick: getattr(lp, call)())
    with pytest.raises(spidar.LoopBusyError, match=f"ClosedLoop.{call}.*own tick hook"):
        lp.step(3)
    # The refused tick logged nothing twice: times strictly increase.
    lp.set_hook(None)
    lp.step(5)
    t = lp.log()["time"]
    assert np.all(np.diff(t) > 0)


def test_a_hook_may_read_the_loop_and_set_its_target(model):
    lp = _hover_loop(model)
    seen = []

    def hook(tick):
        seen.append((lp.ticks, lp.time))
        target = lp.cog_target
        target.position = np.asarray(target.position) + [0.0, 0.0, 1e-4]

    lp.set_hook(hook)
    z0 = lp.cog_target.position[2]
    lp.step(4)
    assert len(seen) == 4 and lp.cog_target.position[2] == pytest.approx(z0 + 4e-4)


def test_a_tick_kept_past_its_call_is_a_snapshot(model):
    kept = []
    lp = _hover_loop(model, on_tick=kept.append)
    lp.step(3)
    assert [k.time for k in kept] == pytest.approx([0.0, 0.01, 0.02])
    assert len({id(k) for k in kept}) == 3
    for k in kept:  # valid reads, and setting a command changes nothing any more
        assert np.asarray(k.thrust).shape == (model.num_rotors,) and np.all(np.isfinite(k.thrust))
        k.thrust = np.zeros(model.num_rotors)
    lp.step(1)
    assert np.all(np.asarray(lp.command.thrust) > 0)


def test_in_place_edits_of_gains_and_target_reach_the_loop(model):
    lp = _hover_loop(model)
    lp.gains.kf_p = [1.0, 2.0, 3.0]
    assert list(lp.gains.kf_p) == [1.0, 2.0, 3.0]
    lp.cog_target.position = [0.1, 0.2, 0.9]
    assert list(lp.cog_target.position) == pytest.approx([0.1, 0.2, 0.9])
    with pytest.raises(ValueError, match="read-only"):
        lp.gains.kf_p[0] = 5.0  # an item of a copy would be lost: refused
    with pytest.raises(spidar.ModelError, match="kf_p"):
        lp.gains.kf_p = [np.nan, 0.0, 0.0]


def test_the_loops_scenario_and_phases_are_read_only_copies(model):
    lp = _hover_loop(model)
    with pytest.raises(spidar.ModelError, match=r"ClosedLoop.scenario.duration = 5.0 is not set: .*build a new"):
        lp.scenario.duration = 5.0
    with pytest.raises(spidar.ModelError, match=r"ClosedLoop.scenario.sim.dt"):
        lp.scenario.sim.dt = 1e-3
    with pytest.raises(spidar.ModelError, match=r"ClosedLoop.mission\[0\].label.*extend"):
        lp.mission[0].label = "x"


@pytest.mark.parametrize("call, value, message", [
    ("step", True, r"ClosedLoop.step: ticks = True must be an int"),
    ("step", 2.5, r"ticks = 2.5 must be an int"),
    ("step", -1, r"ticks = -1 must be an int in \[0, "),
    ("step", 2 ** 40, r"ticks = 1099511627776 must be an int in \[0, 2147483647\]"),
    ("reset", 2 ** 70, r"ClosedLoop.reset: seed = 1180591620717411303424 must be an int"),
    ("reset", "3", r"seed = '3' must be an int"),
])
def test_integers_are_strict_and_named(model, call, value, message):
    lp = _hover_loop(model)
    with pytest.raises(spidar.ModelError, match=message):
        getattr(lp, call)(value)


def test_reset_refuses_a_state_that_is_not_a_robot_state(model):
    lp = _hover_loop(model)
    with pytest.raises(spidar.ModelError, match=r"state = 'hover' \(a str\) must be a RobotState"):
        lp.reset(state="hover")


@pytest.mark.parametrize("result, ok", [(None, True), (False, True), (np.bool_(False), True),
                                        ("False", False), (0, False), ([], False)])
def test_a_control_callback_returns_a_bool_or_none(model, result, ok):
    mission = [Control(duration=0.2, callback=lambda tick: result), Hover(duration=0.1)]
    lp = experiments.loop(mission=mission, model=model)
    if ok:
        lp.run()
        assert lp.phases[0]["end_time"] == pytest.approx(0.2, abs=0.011)
    else:
        with pytest.raises(TypeError, match=r"Control.callback returned .* it must return a bool"):
            lp.run()


def test_a_tick_hook_returns_none(model):
    lp = _hover_loop(model, on_tick=lambda tick: True)
    with pytest.raises(TypeError, match=r"on_tick returned True \(a bool\); a tick hook returns None"):
        lp.step(1)
