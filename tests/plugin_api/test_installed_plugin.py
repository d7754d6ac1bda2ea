"""The third-party path end to end: lpbench and the example plugin pip-installed into a fresh virtual
environment (no system site-packages, no editable checkout), then driven through the ``lpbench`` CLI.

Dependencies come from a wheelhouse kept between runs (``$LPBENCH_WHEELHOUSE``, default
``~/.cache/lpbench/wheelhouse``): the install is tried offline from it first, and only when something is
missing does ``pip wheel`` fill it from the package index. lpbench and the plugins themselves are always
built afresh from copies of their folders, so the working tree gets no build artefacts.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "lpbench-purepursuit"
BROKEN_MODULE = Path(__file__).with_name("broken_planners.py")
WHEELHOUSE = Path(os.environ.get("LPBENCH_WHEELHOUSE", Path.home() / ".cache" / "lpbench" / "wheelhouse"))
SOURCE_IGNORE = shutil.ignore_patterns(".git", ".venv", "__pycache__", "*.egg-info", "build", "dist",
                                       ".pytest_cache", ".ruff_cache", "lpbench-out", "out")
OWN_WHEELS = re.compile(r"^lpbench([_-].*)?-\d")
BROKEN_PYPROJECT = """\
[build-system]
requires = ["setuptools>=69"]
build-backend = "setuptools.build_meta"

[project]
name = "lpbench-broken"
version = "0.0.1"
dependencies = ["lpbench"]

[project.entry-points.lpbench]
broken = "lpbench_broken"

[tool.setuptools]
py-modules = ["lpbench_broken"]
"""

pytestmark = pytest.mark.slow


def normalise(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


class Venv:
    """A virtual environment and the environment variables to run its programs with."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.bin = path / "bin"
        self.env = {k: v for k, v in os.environ.items()
                    if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME") and not k.startswith("LPBENCH_")}
        self.env["PATH"] = f"{self.bin}{os.pathsep}{os.environ.get('PATH', '')}"

    def run(self, *args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
        return subprocess.run([str(a) for a in args], cwd=cwd or self.path, env=self.env, capture_output=True,
                              text=True, timeout=900, check=False)

    def pip_install(self, *targets: str | Path) -> None:
        """Install ``targets`` offline from the wheelhouse, filling it from the index when something is missing."""
        offline = ("--no-index", "--find-links", WHEELHOUSE)
        first = self.run(self.bin / "python", "-m", "pip", "install", "--quiet", *offline, *targets)
        if first.returncode == 0:
            return
        fill = self.run(self.bin / "python", "-m", "pip", "wheel", "--quiet", "--wheel-dir", WHEELHOUSE,
                        "--find-links", WHEELHOUSE, "setuptools>=69", *targets)
        for wheel in WHEELHOUSE.glob("*.whl"):
            if OWN_WHEELS.match(wheel.name):
                wheel.unlink()  # built from the copies; never reuse them
        assert fill.returncode == 0, f"could not fill the wheelhouse {WHEELHOUSE}:\n{fill.stderr[-3000:]}"
        second = self.run(self.bin / "python", "-m", "pip", "install", "--quiet", *offline, *targets)
        assert second.returncode == 0, f"pip install failed:\n{second.stderr[-3000:]}"

    def lpbench(self, *args: str) -> subprocess.CompletedProcess[str]:
        return self.run(self.bin / "lpbench", *args)


@pytest.fixture(scope="module")
def sources(tmp_path_factory) -> dict[str, Path]:
    """Copies of lpbench, the example and a broken plugin distribution, to build from."""
    base = tmp_path_factory.mktemp("sources")
    broken = base / "lpbench-broken"
    broken.mkdir()
    (broken / "pyproject.toml").write_text(BROKEN_PYPROJECT)
    shutil.copy(BROKEN_MODULE, broken / "lpbench_broken.py")
    return {
        "lpbench": Path(shutil.copytree(ROOT, base / "lpbench", ignore=SOURCE_IGNORE)),
        "example": Path(shutil.copytree(EXAMPLE, base / "lpbench-purepursuit", ignore=SOURCE_IGNORE)),
        "broken": broken,
    }


@pytest.fixture(scope="module")
def venv(tmp_path_factory, sources) -> Venv:
    WHEELHOUSE.mkdir(parents=True, exist_ok=True)
    path = tmp_path_factory.mktemp("venv") / "env"
    subprocess.run([sys.executable, "-m", "venv", str(path)], check=True)
    env = Venv(path)
    env.pip_install(sources["lpbench"], f"{sources['example']}[test]")
    return env


@pytest.fixture(scope="module")
def plugins(venv) -> dict:
    listed = venv.lpbench("plugins", "--json")
    assert listed.returncode == 0, listed.stderr
    return json.loads(listed.stdout)


def test_lpbench_runs_from_the_venv_not_the_checkout(venv):
    where = venv.run(venv.bin / "python", "-c", "import lpbench_core, lpbench_purepursuit as p; "
                     "print(lpbench_core.__file__); print(p.__file__)")
    assert where.returncode == 0, where.stderr
    for line in where.stdout.split():
        assert Path(line).is_relative_to(venv.path), f"{line} is not installed in the venv"


def test_the_plugin_is_listed_with_its_distribution_and_version(plugins):
    version = re.search(r'^version = "(.+)"$', (EXAMPLE / "pyproject.toml").read_text(), re.MULTILINE).group(1)
    entry = next(e for e in plugins["local_planner"] if e["name"] == "purepursuit")
    assert (normalise(entry["distribution"]), entry["version"], entry["plugin"]) == (
        "lpbench-purepursuit", version, "purepursuit")
    assert not [f for f in plugins["failures"] if f["plugin"] == "purepursuit"]


def test_a_trial_with_the_plugin(venv, plugins):
    result = venv.lpbench("trial", "--world", "playground", "--planner", "purepursuit", "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert "outcome" in summary
    names = {kind: {e["name"] for e in plugins[kind]} for kind in ("simulator", "global_planner", "world")}
    if "pybullet" in names["simulator"] and "ompl" in names["global_planner"] and "playground" in names["world"]:
        assert summary["outcome"] == "succeeded", summary["message"]


def test_the_plugin_passes_lpbench_check(venv):
    result = venv.lpbench("check", "purepursuit")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "local planner 'purepursuit': conforms" in result.stdout


def test_the_plugins_own_tests_pass_against_the_installed_package(venv, sources):
    result = venv.run(venv.bin / "python", "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests",
                      cwd=sources["example"])
    assert result.returncode == 0, result.stdout[-3000:]


def test_lpbench_check_lists_the_problems_of_a_broken_planner(venv, sources):
    venv.pip_install(sources["broken"])
    result = venv.lpbench("check", "reckless")
    assert result.returncode == 1, result.stdout + result.stderr
    assert result.stdout.splitlines() == [
        "local planner 'reckless': 3 problem(s)",
        "  - the descriptor has no description",
        "  - compute() exceeds the robot's velocity limits: Twist(vx=3.0, wz=4.0, vy=0.0)",
        "  - diagnostics() must map names to numbers",
    ]
