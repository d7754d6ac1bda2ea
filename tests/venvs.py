"""Fresh virtual environments for the tests that install lpbench as a user does (no editable checkout).

Dependencies come from a wheelhouse kept between runs (``$LPBENCH_WHEELHOUSE``, default
``~/.cache/lpbench/wheelhouse``): an install is tried offline from it first, and only when something is
missing does ``pip wheel`` fill it from the package index. lpbench and plugins themselves are always built
afresh from copies of their folders, so the working tree gets no build artefacts.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WHEELHOUSE = Path(os.environ.get("LPBENCH_WHEELHOUSE", Path.home() / ".cache" / "lpbench" / "wheelhouse"))
SOURCE_IGNORE = shutil.ignore_patterns(".git", ".venv", "__pycache__", "*.egg-info", "build", "dist",
                                       ".pytest_cache", ".ruff_cache", "lpbench-out", "out")
OWN_WHEELS = re.compile(r"^lpbench([_-].*)?-\d")
BUILD_REQUIREMENT = "setuptools>=77"
"""What building lpbench needs (pyproject.toml's build-system), kept in the wheelhouse for offline builds."""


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
                        "--find-links", WHEELHOUSE, BUILD_REQUIREMENT, *targets)
        for wheel in WHEELHOUSE.glob("*.whl"):
            if OWN_WHEELS.match(wheel.name):
                wheel.unlink()  # built from the copies; never reuse them
        assert fill.returncode == 0, f"could not fill the wheelhouse {WHEELHOUSE}:\n{fill.stderr[-3000:]}"
        second = self.run(self.bin / "python", "-m", "pip", "install", "--quiet", *offline, *targets)
        assert second.returncode == 0, f"pip install failed:\n{second.stderr[-3000:]}"

    def lpbench(self, *args: str) -> subprocess.CompletedProcess[str]:
        return self.run(self.bin / "lpbench", *args)

    @classmethod
    def create(cls, path: Path) -> Venv:
        """A new virtual environment at ``path``, without the system's site-packages."""
        WHEELHOUSE.mkdir(parents=True, exist_ok=True)
        subprocess.run([sys.executable, "-m", "venv", str(path)], check=True)
        return cls(path)


def copy_source(source: Path, dest: Path) -> Path:
    """A copy of the project folder ``source`` at ``dest``, without build artefacts and environments."""
    return Path(shutil.copytree(source, dest, ignore=SOURCE_IGNORE))
