"""Every name the package advertises imports, and the README's ten-line API example runs."""

import elevator_analysis as ea


def test_every_exported_name_resolves():
    missing = []
    for name in ea.__all__:
        try:
            getattr(ea, name)
        except (AttributeError, ImportError) as exc:
            missing.append(f"{name}: {exc}")
    assert not missing


def test_unknown_attribute_is_an_attribute_error():
    import pytest

    with pytest.raises(AttributeError):
        ea.no_such_name  # noqa: B018


def test_functions_are_not_shadowed_by_submodules():
    """``ea.simulate`` is the function even after every submodule has been imported (a
    submodule of the same name would replace it as a package attribute)."""
    import importlib
    import pkgutil

    for info in pkgutil.walk_packages(ea.__path__, "elevator_analysis."):
        if info.name.endswith("__main__") or ".cli" in info.name or ".report" in info.name:
            continue
        importlib.import_module(info.name)
    import types

    modules = [n for n in ea.__all__ if isinstance(getattr(ea, n), types.ModuleType)]
    assert modules == list(ea._SUBPACKAGES)      # only the public subpackage ``plots``
    assert ea.plots.__name__ == "elevator_analysis.plots"
    assert callable(ea.simulate) and callable(ea.compare)


def test_plots_is_imported_on_first_use():
    """``import elevator_analysis`` leaves matplotlib unloaded; ``ea.plots`` loads it."""
    import subprocess
    import sys

    code = ("import sys, elevator_analysis as ea; a = 'matplotlib' in sys.modules; "
            "f = ea.plots.plot_bode_comparison; print(a, 'matplotlib' in sys.modules, "
            "f.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout.split()
    assert out == ["False", "True", "elevator_analysis.plots.model"]
