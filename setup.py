"""The package list, found rather than written out: every package under each directory that
``PACKAGE_DIRS`` maps to an import name, so a new subpackage can never be left out of a wheel.
Directories of data only (the report's templates and static files) count as packages too, as Python
sees them.

The rest of the build configuration is in pyproject.toml.
"""

from pathlib import Path

from setuptools import find_namespace_packages, setup

ROOT = Path(__file__).parent

PACKAGE_DIRS = {
    "lpbench_core": "lpbench_core",
    "lpbench_worlds": "worlds",
    "lpbench_robot_description": "robot_description",
    "lpbench_reports": "reports",
    "lpbench_campaigns": "campaigns",
    **{p.name: f"plugins/{p.name}" for p in sorted((ROOT / "plugins").iterdir()) if (p / "__init__.py").exists()},
}
"""Import name -> directory (relative to this file) of each top-level package of the distribution."""

PACKAGES = [
    name
    for top, directory in PACKAGE_DIRS.items()
    for name in (top, *(f"{top}.{sub}" for sub in find_namespace_packages(str(ROOT / directory), exclude=["__pycache__", "*.__pycache__"])))
]

setup(package_dir=PACKAGE_DIRS, packages=PACKAGES)
