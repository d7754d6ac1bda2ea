"""The third-party path end to end: lpbench and the example plugin pip-installed into a fresh virtual
environment (no system site-packages, no editable checkout; see :mod:`tests.venvs`), then driven through
the ``lpbench`` CLI.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from ..venvs import ROOT, Venv, copy_source, normalise

EXAMPLE = ROOT / "examples" / "lpbench-purepursuit"
BROKEN_MODULE = Path(__file__).with_name("broken_planners.py")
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


@pytest.fixture(scope="module")
def sources(tmp_path_factory) -> dict[str, Path]:
    """Copies of lpbench, the example and a broken plugin distribution, to build from."""
    base = tmp_path_factory.mktemp("sources")
    broken = base / "lpbench-broken"
    broken.mkdir()
    (broken / "pyproject.toml").write_text(BROKEN_PYPROJECT)
    shutil.copy(BROKEN_MODULE, broken / "lpbench_broken.py")
    return {
        "lpbench": copy_source(ROOT, base / "lpbench"),
        "example": copy_source(EXAMPLE, base / "lpbench-purepursuit"),
        "broken": broken,
    }


@pytest.fixture(scope="module")
def venv(tmp_path_factory, sources) -> Venv:
    env = Venv.create(tmp_path_factory.mktemp("venv") / "env")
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
    version = re.search(r'^version = "(.+)"$', (EXAMPLE / "pyproject.toml").read_text(), re.MULTILINE).group(1)
    used = summary["components"]["local_planner"]
    assert (used["name"], normalise(used["distribution"]), used["version"]) == ("purepursuit", "lpbench-purepursuit",
                                                                               version)
    assert {normalise(k): v for k, v in summary["versions"].items()}["lpbench-purepursuit"] == version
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
