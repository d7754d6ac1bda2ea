"""Plugin discovery through entry points, and the registry's errors."""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from lpbench_core.errors import DuplicateComponentError, UnknownComponentError
from lpbench_core.registry import Registry
from lpbench_core.worker import registry_for

from .fakes import FAKE

PLUGIN_SOURCE = """
from lpbench_core.components import LocalPlannerComponent
from lpbench_core.geometry import Twist
from lpbench_core.hookspecs import hookimpl


class Creep:
    def __init__(self, params, robot):
        self.speed = params["speed"]

    def set_plan(self, path, goal, known_map):
        pass

    def compute(self, obs):
        return Twist(self.speed, 0.0)

    def diagnostics(self):
        return {{}}


@hookimpl
def lpbench_local_planners():
    return [LocalPlannerComponent("{name}", Creep, "creeps forward", {{"speed": 0.1}})]
"""


BUNDLED = [ep.name for ep in importlib.metadata.distribution("lpbench").entry_points if ep.group == "lpbench"]
"""The plugins lpbench itself declares (pybullet, ompl, dwb, teb, mppi, metrics, worlds)."""


def install_distribution(root: Path, dist: str, module: str, source: str, entry_name: str | None = None) -> None:
    """Lay out an installed distribution (module + .dist-info with entry points) under ``root``."""
    (root / f"{module}.py").write_text(textwrap.dedent(source))
    info = root / f"{dist.replace('-', '_')}-1.2.3.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.2.3\n")
    (info / "entry_points.txt").write_text(f"[lpbench]\n{entry_name or module} = {module}\n")


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A fresh site directory on sys.path; bundled plugins are switched off to keep the tests about discovery."""
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("LPBENCH_DISABLED_PLUGINS", ",".join(BUNDLED))
    yield tmp_path
    for name in list(sys.modules):
        if name.startswith("thirdparty_"):
            del sys.modules[name]


def test_an_installed_distribution_is_discovered(site):
    install_distribution(site, "lpbench-creep", "thirdparty_creep", PLUGIN_SOURCE.format(name="creep"))
    registry = Registry.load()
    assert registry.names("local_planner") == ["creep"]
    entry = registry.entries("local_planner")[0]
    assert (entry.plugin.distribution, entry.plugin.version) == ("lpbench-creep", "1.2.3")
    planner = registry.get("local_planner", "creep").factory({"speed": 0.2}, None)
    assert planner.compute(None).vx == 0.2


def test_a_duplicate_name_names_both_distributions(site):
    install_distribution(site, "lpbench-creep", "thirdparty_creep", PLUGIN_SOURCE.format(name="creep"))
    install_distribution(site, "lpbench-other", "thirdparty_other", PLUGIN_SOURCE.format(name="creep"))
    with pytest.raises(DuplicateComponentError) as err:
        Registry.load()
    assert "lpbench-creep" in str(err.value) and "lpbench-other" in str(err.value)
    assert "local planner 'creep' is registered twice" in str(err.value)


def test_a_plugin_that_fails_to_import_is_reported_and_skipped(site):
    install_distribution(site, "lpbench-creep", "thirdparty_creep", PLUGIN_SOURCE.format(name="creep"))
    install_distribution(site, "lpbench-broken", "thirdparty_broken", "import not_a_module_anywhere\n")
    registry = Registry.load()
    assert registry.names("local_planner") == ["creep"]
    [failure] = registry.failures
    assert failure.distribution == "lpbench-broken"
    assert "ModuleNotFoundError" in failure.reason


def test_unknown_hook_names_are_rejected(site):
    source = "from lpbench_core.hookspecs import hookimpl\n\n@hookimpl\ndef lpbench_planners():\n    return []\n"
    install_distribution(site, "lpbench-typo", "thirdparty_typo", source)
    registry = Registry.load()
    [failure] = registry.failures
    assert failure.distribution == "lpbench-typo"
    assert "lpbench_planners" in failure.reason


def test_disabled_plugins_and_autoload(site, monkeypatch):
    install_distribution(site, "lpbench-creep", "thirdparty_creep", PLUGIN_SOURCE.format(name="creep"))
    monkeypatch.setenv("LPBENCH_DISABLED_PLUGINS", ",".join([*BUNDLED, "thirdparty_creep"]))
    assert Registry.load().names("local_planner") == []
    monkeypatch.delenv("LPBENCH_DISABLED_PLUGINS")
    monkeypatch.setenv("LPBENCH_DISABLE_PLUGIN_AUTOLOAD", "1")
    registry = Registry.load([FAKE])
    assert registry.names("local_planner") == ["gotogoal"]
    assert registry.failures == []


def test_an_installed_plugin_also_given_as_a_module_counts_once(site):
    """``--plugin thirdparty_creep`` beside the entry point that loads the same module."""
    install_distribution(site, "lpbench-creep", "thirdparty_creep", PLUGIN_SOURCE.format(name="creep"))
    registry = registry_for(("thirdparty_creep",))
    assert registry.names("local_planner") == ["creep"]
    assert registry.failures == []
    assert registry.entries("local_planner")[0].plugin.distribution == "lpbench-creep"


def test_a_hook_that_raises_is_reported(site):
    source = ("from lpbench_core.hookspecs import hookimpl\n\n@hookimpl\ndef lpbench_metrics():\n"
              "    raise ValueError('bad metric table')\n")
    install_distribution(site, "lpbench-raises", "thirdparty_raises", source)
    [failure] = Registry.load().failures
    assert "lpbench_metrics() raised ValueError: bad metric table" in failure.reason


def test_unknown_names_suggest_the_closest():
    registry = Registry.load([FAKE], autoload=False)
    with pytest.raises(UnknownComponentError) as err:
        registry.get("local_planner", "gotogaol")
    assert str(err.value) == "unknown local planner 'gotogaol'; did you mean 'gotogoal'?; choose one of: gotogoal"
    with pytest.raises(UnknownComponentError, match="unknown world 'lime'; did you mean 'line'"):
        registry.world("lime")


RESULTS_ONLY_SCIPY = ("scipy.stats", "scipy.signal", "scipy.integrate")
"""scipy modules that only metrics and statistics use, and that take about 1.4 s to import together."""

STARTUP_PROBE = """
import sys
import numpy as np
import lpbench_core.cli
from lpbench_core.registry import Registry
Registry.load()
print(*[m in sys.modules for m in MODULES])
from lpbench_core.statistics import cell_stats
from lpbench_metrics.signals import smoothed_derivative, time_integral
t = np.linspace(0.0, 1.0, 41)
cell_stats(t), time_integral(t, t), smoothed_derivative(t, t, 1, 0.25, 2)
print(*[m in sys.modules for m in MODULES])
"""


def test_starting_lpbench_with_its_plugins_leaves_out_the_scipy_that_only_results_need():
    probe = f"MODULES = {RESULTS_ONLY_SCIPY!r}" + STARTUP_PROBE
    env = {**os.environ, "LPBENCH_DISABLE_PLUGIN_AUTOLOAD": "0"}
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    loaded, computed = done.stdout.splitlines()
    assert loaded.split() == ["False"] * 3, f"imported at start: {RESULTS_ONLY_SCIPY}: {loaded}"
    assert computed.split() == ["True"] * 3
