"""Lists of the parameters a ROS planner reads (``tests/data/*_parameter_names.txt``), and the parameter
file that sets each of them."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import yaml

from lpbench_core.params import nested

DATA = Path(__file__).resolve().parent / "data"


def parameter_names(filename: str) -> list[str]:
    """The dotted names in ``tests/data/filename``, comments left out."""
    lines = (DATA / filename).read_text().splitlines()
    return [line for line in lines if line and not line.startswith("#")]


def nested_file(path: Path, section: str, values: Mapping[str, Any]) -> Path:
    """``path`` written as a ROS parameter file: ``values`` under ``section``, dotted names as nested keys."""
    path.write_text(yaml.safe_dump({section: nested(values)}))
    return path
