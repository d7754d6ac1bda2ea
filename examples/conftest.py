"""lpbench's own test run collects the example plugin's tests (``testpaths`` in pyproject.toml) and runs them
against this checkout. Where the example is not installed, its ``src`` goes on ``sys.path`` and, for the
example's tests alone, a ``dist-info`` made from its pyproject.toml declares its entry point, as an editable
install would: ``Registry.load()`` finds it as it finds an installed plugin, and no other test sees it.
(``tests/plugin_api/test_installed_plugin.py`` tests the real installation.) To run them alone from the
repository's root: ``pytest -c pyproject.toml examples/lpbench-purepursuit/tests`` (by its own
pyproject.toml the example expects to be installed).
"""

from __future__ import annotations

import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pytest depends on tomli before 3.11
    import tomli as tomllib

EXAMPLE = Path(__file__).resolve().parent / "lpbench-purepursuit"
PROJECT = tomllib.loads((EXAMPLE / "pyproject.toml").read_text(encoding="utf-8"))["project"]


def installed(distribution: str) -> bool:
    """Whether ``distribution`` is installed (then the example is tested as it is installed)."""
    try:
        metadata.distribution(distribution)
    except metadata.PackageNotFoundError:
        return False
    return True


INSTALLED = installed(PROJECT["name"])

if not INSTALLED:  # the example's conftest and test modules import it as they are collected
    sys.path.insert(0, str(EXAMPLE / "src"))


def write_dist_info(project: dict[str, Any], folder: Path) -> Path:
    """``folder``, now holding the ``.dist-info`` of ``project`` (a pyproject.toml's ``[project]`` table):
    its name, version and entry points, which is what ``importlib.metadata`` reads."""
    info = folder / f"{project['name'].replace('-', '_')}-{project['version']}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {project['name']}\nVersion: {project['version']}\n",
                                   encoding="utf-8")
    groups = project.get("entry-points", {})
    (info / "entry_points.txt").write_text(
        "".join(f"[{group}]\n" + "".join(f"{name} = {target}\n" for name, target in entries.items())
                for group, entries in groups.items()), encoding="utf-8")
    return folder


@pytest.fixture(scope="session")
def example_metadata(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder whose ``.dist-info`` declares the example's distribution and entry points."""
    return write_dist_info(PROJECT, tmp_path_factory.mktemp("example-metadata"))


@pytest.fixture(autouse=True)
def example_entry_point(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    """The example's entry point on ``sys.path`` for the duration of each of its tests, unless installed."""
    if not INSTALLED:
        monkeypatch.syspath_prepend(str(request.getfixturevalue("example_metadata")))
