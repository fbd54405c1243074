"""The controller registry is the one list of controllers: every other list derives from it,
it loads without compiled code, and a controller added through it alone runs everywhere."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from elevator_analysis.controllers import registry
from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.gain_classes import PIGains
from elevator_analysis.controllers.gains import default_gains, gain_set_to_dict, gains_from_dict
from elevator_analysis.simulation.cases import Case
from elevator_analysis.simulation.simulator import simulate

ROOT = Path(__file__).resolve().parents[1]


def test_every_list_of_controllers_derives_from_the_registry():
    from elevator_analysis.cli import build_parser
    from elevator_analysis.plots import CONTROLLER_COLORS, CONTROLLER_LABELS
    from elevator_analysis.robustness.pareto import SEARCH_SPACE
    from elevator_analysis.robustness.sweep import CONTROLLERS

    names = tuple(registry.REGISTRY)
    assert registry.CONTROLLER_NAMES == names == CONTROLLERS
    assert registry.OBSERVER_NAMES == tuple(n for n in names
                                            if registry.spec(n).has_observer)
    assert dict(SEARCH_SPACE) == {n: registry.spec(n).search for n in names}
    for n in names:
        s = registry.spec(n)
        assert CONTROLLER_COLORS[n] == s.colour and CONTROLLER_LABELS[n] == s.label
        assert type(controller(n).gains) is s.gains_class
        assert (controller(n).observer is not None) == s.has_observer
        assert type(controller(n)).__name__ == s.block.rpartition(":")[2]
    assert list(default_gains()) == list(names)
    # the registry's laws are the kernels', and each controller runs the law it names
    import elevator_analysis._kernels as K

    assert registry.KINDS == K.KINDS
    for n in names:
        kind = controller(n).prepare(1, 1e-3).ctrl.kind[0]
        assert K.KINDS[kind] == registry.spec(n).kind
    # the command line offers exactly the registry's names
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    simulate_cmd = sub.choices["simulate"]
    choices = next(a.choices for a in simulate_cmd._actions if a.dest == "controller")
    assert tuple(choices) == names


def test_registry_and_command_line_help_need_no_compiled_code():
    code = ("import sys; import elevator_analysis.controllers.registry as r; "
            "from elevator_analysis.cli import build_parser; build_parser(); "
            "r.spec('pi').default_gains(); "
            "print(sorted(m for m in sys.modules if m == 'numba' or m.startswith('numba.') "
            "or m.startswith('elevator_analysis._kernels')))")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=120, cwd=Path.home())
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"


def test_bad_entries_are_refused_with_the_field_named():
    with pytest.raises(ValueError, match="kind of 'x' must be one of"):
        registry.ControllerSpec("x", "X", "x", "k", "lqr", PIGains,
                                "elevator_analysis.controllers.speed:PI", False, ())
    with pytest.raises(ValueError, match="gains_class of 'x'"):
        registry.ControllerSpec("x", "X", "x", "k", "pi", dict,
                                "elevator_analysis.controllers.speed:PI", False, ())
    with pytest.raises(ValueError, match="registered already"):
        registry.register(registry.spec("pi"))
    with pytest.raises(ValueError, match="built-in"):
        registry.unregister("pi")
    with pytest.raises(ValueError, match=r"unknown controller 'lqr'; valid names: \['fosmc-obs'"):
        registry.spec("lqr")


@pytest.fixture
def toy():
    """A slow PI registered through the registry alone (the PI law, its own gains, label,
    colour and search space)."""
    entry = registry.register(registry.ControllerSpec(
        "pi-slow", "PI (slow)", "the slow PI", "tab:brown", "pi", PIGains,
        "elevator_analysis.controllers.speed:PI", False, ("proportional_gain",),
        {"gains": {"proportional_gain": 12.0, "integral_gain": 30.0}}))
    yield entry
    registry.unregister("pi-slow")


def test_a_controller_added_through_the_registry_alone_runs_everywhere(toy):
    from elevator_analysis.plots import CONTROLLER_COLORS, CONTROLLER_LABELS
    from elevator_analysis.robustness.pareto import search_space

    c = controller("pi-slow")
    assert c.name == "pi-slow" and c.gains == PIGains(proportional_gain=12.0,
                                                      integral_gain=30.0)
    case = Case("toy", payload=325.0, h=2e-3, duration=2.0)
    r = simulate(case, c, ride=False)
    assert r.controller == "pi-slow" and not r.diverged
    # it is the PI law with these gains, bit for bit
    same = simulate(case, controller("pi", proportional_gain=12.0, integral_gain=30.0),
                    ride=False)
    assert np.array_equal(r.torque, same.torque)
    assert not np.array_equal(r.torque, simulate(case, controller("pi"), ride=False).torque)
    # the derived lists see it: defaults, gain files, figures, the tuner
    assert gain_set_to_dict(default_gains())["pi-slow"]["gains"]["integral_gain"] == 30.0
    assert gains_from_dict({"pi-slow": {"gains": {"integral_gain": 5.0}}})[
        "pi-slow"]["gains"].proportional_gain == 12.0
    assert CONTROLLER_COLORS["pi-slow"] == "tab:brown"
    assert CONTROLLER_LABELS["pi-slow"] == "PI (slow)"
    assert [d.name for d in search_space("pi-slow").dims] == ["proportional_gain"]
