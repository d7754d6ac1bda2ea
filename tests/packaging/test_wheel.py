"""lpbench as a user gets it from an index: a wheel built from a copy of the checkout, installed into a
fresh virtual environment, run from a folder outside the checkout. Every bundled component must import,
conform and, for the local planners, drive a trial to the goal."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from lpbench_core.registry import Registry

from ..venvs import ROOT, Venv, copy_source

pytestmark = pytest.mark.slow

BUNDLED = {kind: [e.component.name for e in Registry.load(autoload=True).entries(kind) if e.plugin.distribution
                  == "lpbench"] for kind in ("simulator", "global_planner", "local_planner", "metric", "world")}
"""The bundled components, as the checkout registers them."""

MAPPED_DIRS = {"lpbench_core": "lpbench_core", "lpbench_worlds": "worlds", "lpbench_reports": "reports",
               "lpbench_robot_description": "robot_description", "lpbench_campaigns": "campaigns",
               **{p.name: f"plugins/{p.name}" for p in (ROOT / "plugins").iterdir() if (p / "__init__.py").exists()}}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    source = copy_source(ROOT, tmp_path_factory.mktemp("source") / "lpbench")
    out = tmp_path_factory.mktemp("wheel")
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "--wheel-dir", str(out),
                            str(source)], capture_output=True, text=True, check=False)
    assert built.returncode == 0, built.stderr[-3000:]
    (path,) = out.glob("lpbench-*.whl")
    return path


@pytest.fixture(scope="module")
def venv(tmp_path_factory, wheel) -> Venv:
    env = Venv.create(tmp_path_factory.mktemp("venv") / "env")
    env.pip_install(wheel)
    return env


def test_the_wheel_holds_every_module_and_data_file_of_the_checkout(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    missing = []
    for package, directory in MAPPED_DIRS.items():
        for path in (ROOT / directory).rglob("*"):
            if path.is_file() and "__pycache__" not in path.parts:
                inside = f"{package}/{path.relative_to(ROOT / directory).as_posix()}"
                if inside not in names:
                    missing.append(inside)
    assert not missing


def test_every_bundled_component_is_listed_and_imports(venv):
    listed = venv.lpbench("plugins", "--json")
    assert listed.returncode == 0, listed.stderr
    data = json.loads(listed.stdout)
    assert data["failures"] == []
    for kind, names in BUNDLED.items():
        entries = {e["name"]: e for e in data[kind]}
        assert sorted(entries) == sorted(names), kind
        assert {n: e["error"] for n, e in entries.items() if e["status"] != "ok"} == {}


@pytest.mark.parametrize(("kind", "name"), [(k, n) for k, names in BUNDLED.items() for n in names])
def test_every_bundled_component_passes_lpbench_check(venv, kind, name):
    result = venv.lpbench("check", name)
    assert result.returncode == 0, result.stdout + result.stderr
    assert f"{kind.replace('_', ' ')} {name!r}: conforms" in result.stdout


@pytest.mark.parametrize("planner", BUNDLED["local_planner"])
def test_a_trial_per_bundled_local_planner(venv, planner):
    result = venv.lpbench("trial", "--world", "warehouse", "--planner", planner, "--json")
    assert result.returncode == 0, result.stderr[-3000:]
    summary = json.loads(result.stdout)
    assert summary["outcome"] == "succeeded", summary["message"]
    assert summary["components"]["local_planner"] == {"name": planner, "plugin": planner, "distribution": "lpbench",
                                                      "version": summary["versions"]["lpbench"]}
