"""The README's two set-up commands, run in order in a fresh virtual environment, leave a
working install that is used from another directory.

The toolkit is installed into the new environment from a copy of the repository, exactly by
the README's commands (the first with ``report --quick``, the second without its test run,
which is this suite). The environment sees the system's site-packages, so that numpy, SciPy,
CasADi and the test dependencies come from there and the test needs neither the network nor
ten minutes; the toolkit itself is installed afresh, first as a copy in the environment's
``site-packages`` and then, by the second command, as an editable install over it. That is
the order in which a leftover ``__pycache__`` of compiled code would shadow the editable
install, which is what this test guards against.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def _setup_commands() -> tuple[str, str]:
    """The README's two set-up commands, as written under "Set-up on a fresh machine"."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text.split("## Set-up on a fresh machine", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```bash\n(.*?)\n```", section, flags=re.S)
    assert len(blocks) == 2, "the README's set-up section has two bash blocks"
    return blocks[0].strip(), blocks[1].strip()


def _copy_repository(dest: Path) -> None:
    """The files a fresh clone has: git's tracked files, or the tree without build output."""
    try:
        listed = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True,
                                check=True).stdout.decode().split("\0")
        files = [f for f in listed if f and (REPO / f).is_file()]
    except (OSError, subprocess.CalledProcessError):
        skip = {".git", "build", "reports", "__pycache__", ".pytest_cache", ".ruff_cache"}
        files = [str(p.relative_to(REPO)) for p in REPO.rglob("*")
                 if p.is_file() and not skip.intersection(p.relative_to(REPO).parts)
                 and not any(part.endswith(".egg-info") for part in p.parts)]
    for rel in files:
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / rel, target)


def _run(command: str, cwd: Path, env: dict[str, str], timeout: float) -> str:
    proc = subprocess.run(["bash", "-c", command], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)
    assert proc.returncode == 0, (
        f"{command!r} in {cwd} exited {proc.returncode}\n--- stdout\n{proc.stdout[-3000:]}"
        f"\n--- stderr\n{proc.stderr[-3000:]}")
    return proc.stdout + proc.stderr


def test_readme_setup_commands_in_order_leave_a_working_install_used_elsewhere(tmp_path):
    install, test = _setup_commands()
    assert "elevator-analysis report" in install and "pytest" in test
    first = install.replace("elevator-analysis report",
                            f"elevator-analysis report --quick --out {tmp_path / 'report'}")
    second = test.split("&&")[0].strip()             # the install; its test run is this suite
    assert "pip install" in second

    clone = tmp_path / "clone"
    _copy_repository(clone)
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    home = tmp_path / "home"
    home.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME", "PYTHONPATH", "VIRTUAL_ENV")}
    env.update(PATH=f"{env_dir / 'bin'}{os.pathsep}{env.get('PATH', '')}", HOME=str(home),
               VIRTUAL_ENV=str(env_dir), MPLBACKEND="Agg", PIP_DISABLE_PIP_VERSION_CHECK="1")
    python = env_dir / "bin" / "python"

    _run(first, clone, env, timeout=900)
    assert (tmp_path / "report" / "index.html").is_file()
    site = Path(subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        env=env, capture_output=True, text=True, check=True).stdout.strip())
    installed = site / "elevator_analysis"
    assert installed.is_dir(), "the first command installs a copy into the environment"
    left = [p for p in installed.rglob("*") if p.suffix in (".nbi", ".nbc")]
    assert not left, f"compiled code cached inside the installed package: {left[:3]}"
    cached = list((home / ".cache" / "elevator-analysis").rglob("*.nbi"))
    assert cached, "the compiled code is cached in the user's cache directory"

    _run(second, clone, env, timeout=900)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = _run("elevator-analysis --version", elsewhere, env, timeout=120)
    from elevator_analysis import __version__

    assert __version__ in out
    _run(f"{python} -c 'import elevator_analysis as ea; ea.ElevatorParams(); "
         f"print(ea.__file__)'", elsewhere, env, timeout=120)
    where = subprocess.run([str(python), "-c", "import elevator_analysis; "
                            "print(elevator_analysis.__file__)"], cwd=elsewhere, env=env,
                           capture_output=True, text=True, check=True).stdout.strip()
    assert Path(where).resolve().is_relative_to(clone.resolve()), (
        f"the editable install is imported from any directory, got {where}")
    tour_env = dict(env, EA_TOUR_OUT=str(tmp_path / "tour"), EA_TOUR_H="0.005")
    _run(f"{python} {clone / 'examples' / 'api_tour.py'}", elsewhere, tour_env, timeout=600)
