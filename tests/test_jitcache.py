"""The compiled code's cache: outside the package, healed when damaged, never a hard failure.

Each check runs a small module of its own in a fresh process, with its function made by
``elevator_analysis._jitcache.compiled`` exactly as the laws are, so that compiling it takes
a fraction of a second; the cache machinery is the one the laws use.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

MODULE = '''
from elevator_analysis._jitcache import compiled

@compiled(nogil=True, error_model="numpy")
def twice(x):
    return 2.0 * x

if __name__ == "__main__":
    print(twice(2.0), sum(twice.stats.cache_hits.values()))
'''


@pytest.fixture
def module(tmp_path):
    path = tmp_path / "src" / "cached_module.py"
    path.parent.mkdir()
    path.write_text(MODULE)
    return path


def _run(module: Path, **env):
    full = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR",
                                                             "NUMBA_DISABLE_JIT")}
    full.update(env)
    proc = subprocess.run([sys.executable, str(module)], env=full, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    value, hits = proc.stdout.split()
    assert float(value) == 4.0
    return int(hits), [line for line in proc.stderr.splitlines() if line.strip()]


def _files(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.suffix in (".nbi", ".nbc"))


@pytest.mark.slow
def test_cache_lives_in_numba_cache_dir_and_is_loaded_by_the_next_process(module, tmp_path):
    cache = tmp_path / "cache"
    hits, notes = _run(module, NUMBA_CACHE_DIR=str(cache))
    assert hits == 0 and notes == []
    assert _files(cache), "the first process writes the cache"
    assert not list(module.parent.rglob("*.nb*")), "nothing is written beside the sources"
    assert all(p.relative_to(cache).parts[0].startswith("laws-") for p in _files(cache))
    hits, notes = _run(module, NUMBA_CACHE_DIR=str(cache))
    assert hits == 1 and notes == []


def test_default_cache_is_the_users_cache_directory(module, tmp_path):
    xdg = tmp_path / "xdg"
    _run(module, XDG_CACHE_HOME=str(xdg))
    assert _files(xdg / "elevator-analysis" / "numba")


@pytest.mark.parametrize("damage", ["scrambled", "truncated", "empty"])
@pytest.mark.slow
def test_a_damaged_cache_is_set_aside_and_rebuilt_with_one_note(module, tmp_path, damage):
    cache = tmp_path / "cache"
    _run(module, NUMBA_CACHE_DIR=str(cache))
    for path in _files(cache):
        data = path.read_bytes()
        if damage == "scrambled":
            path.write_bytes(data[:40] + bytes(b ^ 0x5A for b in data[40:]))
        elif damage == "truncated":
            path.write_bytes(data[: len(data) // 2])
        else:
            path.write_bytes(b"")
    hits, notes = _run(module, NUMBA_CACHE_DIR=str(cache))
    assert hits == 0
    assert len(notes) == 1 and "damaged" in notes[0] and "compiling afresh" in notes[0], notes
    assert list(cache.rglob("*.damaged")), "the damaged files are kept aside, not deleted"
    hits, notes = _run(module, NUMBA_CACHE_DIR=str(cache))
    assert hits == 1 and notes == [], "the rebuilt cache is used by the next process"


@pytest.mark.slow
def test_an_unwritable_cache_falls_back_to_the_temporary_directory(module, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    hits, notes = _run(module, NUMBA_CACHE_DIR=str(blocker / "cache"), TMPDIR=str(tmp))
    assert len(notes) == 1 and "not writable" in notes[0], notes
    assert _files(tmp)
    hits, _ = _run(module, NUMBA_CACHE_DIR=str(blocker / "cache"), TMPDIR=str(tmp))
    assert hits == 1


def test_no_writable_place_compiles_without_a_cache(module, tmp_path):
    # no folder at all can be written (a read-only file system): the fallback itself is
    # refused, which the environment alone cannot arrange for the system's /tmp
    nowhere = module.with_name("nowhere.py")
    nowhere.write_text("import elevator_analysis._jitcache as J\n"
                       "J._writable = lambda folder: False\n" + MODULE)
    hits, notes = _run(nowhere, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    assert hits == 0
    assert len(notes) == 1 and "built afresh in every process" in notes[0], notes
    assert not (tmp_path / "cache").exists()


# ------------------------------------------------------------ the cache rule
def _compiled_functions():
    """Every compiled function the package defines: ``(module name, name, dispatcher)``."""
    import importlib
    import pkgutil

    import numba

    import elevator_analysis

    found = []
    for info in pkgutil.walk_packages(elevator_analysis.__path__, "elevator_analysis."):
        if info.name.endswith("__main__"):
            continue                        # the command line itself, not a module of code
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if (isinstance(value, numba.core.registry.CPUDispatcher)
                    and value.py_func.__module__ == info.name):
                found.append((info.name, name, value))
    return found


def test_every_module_with_compiled_code_is_covered_by_the_cache_hash():
    # the rule: no cached compiled function may call compiled code of a file the hash of
    # COMPILED_SOURCES does not cover (numba stamps a cached function with its own file)
    if os.environ.get("NUMBA_DISABLE_JIT") == "1":
        pytest.skip("nothing is compiled under NUMBA_DISABLE_JIT=1")
    import numba

    from elevator_analysis import _jitcache

    package = Path(_jitcache.__file__).resolve().parent
    covered = {str(package / rel) for rel in _jitcache.COMPILED_SOURCES}
    functions = _compiled_functions()
    files = {str(Path(d.py_func.__code__.co_filename).resolve()) for _, _, d in functions}
    # guard: the walk found the laws, the loop and the ride quality
    names = {name for _, name, _ in functions}
    assert {"control_step", "run_batch", "observer_step", "plant_step"} <= names
    assert str(package / "profiles" / "ride.py") in files
    assert files <= covered, f"compiled code outside COMPILED_SOURCES: {files - covered}"
    for module, name, d in functions:          # and every compiled callee it names
        for ref in d.py_func.__code__.co_names:
            callee = d.py_func.__globals__.get(ref)
            if isinstance(callee, numba.core.registry.CPUDispatcher):
                where = str(Path(callee.py_func.__code__.co_filename).resolve())
                assert where in covered, (module, name, ref, where)


def test_every_module_a_kernel_imports_is_covered_by_the_cache_hash():
    # numba freezes a compiled function's globals (the log slots, the law kinds) into its
    # machine code: a module the kernels take values from must change the hash too
    import ast

    from elevator_analysis import _jitcache

    package = Path(_jitcache.__file__).resolve().parent
    covered = set(_jitcache.COMPILED_SOURCES)
    for rel in [r for r in covered if r.startswith("_kernels/")]:
        tree = ast.parse((package / rel).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                    "elevator_analysis"):
                name = node.module.removeprefix("elevator_analysis").lstrip(".")
                if name == "_jitcache":
                    continue                      # the compiler's settings, not a value
                path = name.replace(".", "/")
                target = f"{path}.py" if (package / f"{path}.py").exists() else \
                    f"{path}/__init__.py"
                assert target in covered, (rel, node.module)


_CALLER = '''
import numpy as np
import elevator_analysis._kernels as K
from elevator_analysis.controllers.gain_classes import ObserverGains

rec = K.records(K.OBSERVER_DTYPE, 1)
K.observer_setup(rec, ObserverGains(), 1e-3, 0.32, 0.0104, explicit=False, auxiliary=False)
out = np.empty(1)
values = []
for v in (0.0, 0.01, 0.03):                      # observer_batch (observer.py) calls
    K.observer_batch(rec, np.array([v]), np.array([100.0]), out)   # power (common.py)
    values.append(float(out[0]))
print(repr(values))
'''


@pytest.mark.slow
def test_editing_a_callee_in_another_file_recompiles_its_cached_caller(tmp_path):
    # a copy of the package whose power() (in _kernels/common.py) is edited between two
    # processes sharing one cache: the caller observer_batch (in _kernels/observer.py) must
    # use the new callee, not its machine code cached by the first process
    import shutil

    import elevator_analysis

    src = Path(elevator_analysis.__file__).resolve().parent
    root = tmp_path / "tree"
    shutil.copytree(src, root / "elevator_analysis",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    script = tmp_path / "caller.py"
    script.write_text(_CALLER)
    cache = tmp_path / "cache"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    env.update(NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(root))

    def run():
        p = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                           text=True, timeout=600, cwd=tmp_path)
        assert p.returncode == 0, p.stderr
        return p.stdout.strip()

    before = run()
    assert _files(cache), "the first process cached its compiled code"
    common = root / "elevator_analysis" / "_kernels" / "common.py"
    text = common.read_text()
    edited = text.replace("        return math.sqrt(x)\n", "        return 3.0 * math.sqrt(x)\n")
    assert edited != text, "the line edited is no longer in common.py"
    common.write_text(edited)
    after = run()
    assert after != before, "the cached caller kept the old callee"
    common.write_text(text)
    assert run() == before          # and the first version's cache is still valid
    assert len({p.relative_to(cache).parts[0] for p in _files(cache)}) == 2
