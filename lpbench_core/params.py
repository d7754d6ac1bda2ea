"""Component parameters: defaults merged with the user's values, ``--set key=value`` and parameter files.

Parameter files may be the ROS ones users already have (nav2 ``controller_server`` / teb YAML): the
mapping whose keys best match the component's parameters is taken, wherever it is nested, and nested
critic sections (``PathAlign: {scale: 32}``) become dotted keys (``PathAlign.scale``).
"""

from __future__ import annotations

import math
from fnmatch import fnmatchcase
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from .errors import UserError
from .files import read_yaml
from .names import unknown_name_message

ROS_PLUMBING = frozenset({
    "plugin", "use_sim_time", "class", "transform_tolerance", "debug_trajectory_details", "goal_checker_name",
    "stateful", "publish_cost_grid_pc", "publish_evaluation", "publish_global_plan", "publish_transformed_plan",
    "publish_local_plan", "publish_trajectories", "odom_topic", "map_frame", "odom_frame", "global_frame",
    "robot_base_frame", "update_frequency", "publish_frequency", "rolling_window", "plugins",
})
"""Keys of ROS parameter files that configure ROS itself (topics, frames, publishers, TF), not the planner;
ignored when reading files."""
ROS_PARAMETERS = "ros__parameters"


def parse_assignments(items: Iterable[str]) -> dict[str, Any]:
    """``["max_vel_x=0.5", "critics=[PathAlign]"]`` -> ``{"max_vel_x": 0.5, "critics": ["PathAlign"]}``
    (values are read as YAML scalars or lists)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise UserError(f"--set {item!r}: expected key=value")
        try:
            out[key.strip()] = yaml.safe_load(text) if text.strip() else ""
        except yaml.YAMLError:
            raise UserError(f"--set {item!r}: the value is not valid YAML") from None
    return out


def _flatten(mapping: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


def nested(params: Mapping[str, Any]) -> dict[str, Any]:
    """Dotted parameter names as nested sections, as nav2 and teb files write them (``PathAlign.scale`` ->
    ``PathAlign: {scale: ...}``); a name that another parameter's name extends stays dotted."""
    out: dict[str, Any] = {}
    for name, value in params.items():
        parts = name.split(".")
        if any(".".join(parts[:k]) in params for k in range(1, len(parts))):
            out[name] = value
            continue
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = list(value) if isinstance(value, tuple) else value
    return out


def _sections(mapping: Mapping[str, Any], label: str = "") -> Iterable[tuple[str, Mapping[str, Any]]]:
    """Every mapping in ``mapping`` with the name of the nearest key above it that is not ROS's own."""
    yield label, mapping
    for key, value in mapping.items():
        if isinstance(value, Mapping):
            yield from _sections(value, label if key == ROS_PARAMETERS else str(key))


def params_from_mapping(data: Mapping[str, Any], defaults: Mapping[str, Any]) -> dict[str, Any]:
    """The section of ``data`` (searched at every depth) that sets the most of ``defaults``, flattened,
    plus the parameters other sections set under their own name: a nav2 file's ``local_costmap`` section
    gives ``local_costmap.width`` and so on, where the component has such parameters."""
    best: dict[str, Any] = {}
    best_hits = 0
    named: dict[str, Any] = {}
    for label, section in _sections(data):
        flat = {k: v for k, v in _flatten(section).items() if k.rsplit(".", 1)[-1] not in ROS_PLUMBING}
        hits = sum(1 for k in flat if k in defaults)
        if hits > best_hits:
            best, best_hits = flat, hits
        if label:
            named.update({f"{label}.{k}": v for k, v in flat.items() if f"{label}.{k}" in defaults})
    return {**named, **best}


def read_param_file(path: Path | str, defaults: Mapping[str, Any]) -> dict[str, Any]:
    data = read_yaml(path)
    params = params_from_mapping(data, defaults)
    if not params:
        raise UserError(f"{path}: sets none of the component's parameters")
    return params


def _coerce(name: str, default: Any, value: Any, where: str) -> Any:
    if default is None or value is None:
        return value
    if isinstance(default, bool):
        if isinstance(value, bool):
            return value
    elif isinstance(default, int) and isinstance(value, int) and not isinstance(value, bool):
        return value
    elif isinstance(default, float) and isinstance(value, (int, float)) and not isinstance(value, bool):
        if not math.isfinite(value):
            raise UserError(f"{where}: parameter {name!r} must be a finite number, got {value!r}")
        return float(value)
    elif isinstance(default, str) and isinstance(value, str):
        return value
    elif isinstance(default, (list, tuple)) and isinstance(value, (list, tuple)):
        return list(value)
    elif isinstance(default, dict) and isinstance(value, dict):
        return value
    raise UserError(f"{where}: parameter {name!r} must be {type(default).__name__}, got {value!r}")


def is_ignored(name: str, ignored: Iterable[str]) -> bool:
    """Whether ``name`` matches one of the ``ignored`` names or ``fnmatch`` patterns (``"*.enabled"``)."""
    return any(fnmatchcase(name, pattern) for pattern in ignored)


def merge_params(defaults: Mapping[str, Any], overrides: Mapping[str, Any], where: str,
                 ignored: Iterable[str] = (), fixed: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """``defaults`` updated with ``overrides``, less the keys the component accepts and ignores (names or
    patterns in ``ignored``) and the keys of ``fixed`` given the one value the component behaves as with.
    A ``fixed`` key with another value is a UserError naming all such keys at once; so is any other unknown
    key, or a value of the wrong type."""
    merged = dict(defaults)
    ignored, fixed = tuple(ignored), fixed or {}
    unmodelled = []
    for name, value in overrides.items():
        if name in defaults:
            merged[name] = _coerce(name, defaults[name], value, where)
        elif name in fixed:
            if not _same_setting(value, fixed[name]):
                unmodelled.append(f"{name} {_yaml_scalar(value)} (it runs as with {_yaml_scalar(fixed[name])})")
        elif not is_ignored(name, ignored):
            raise UserError(f"{where}: " + unknown_name_message("parameter", name, defaults))
    if unmodelled:
        raise UserError(f"{where}: settings it does not model: {'; '.join(unmodelled)}; set them so, or leave them out")
    return merged


def _same_setting(value: Any, fixed: Any) -> bool:
    """Whether ``value`` (as a user wrote it) is the setting ``fixed``: booleans only equal booleans,
    numbers equal numbers of the same value (``1`` is ``1.0``)."""
    if isinstance(fixed, bool) or isinstance(value, bool):
        return value is fixed
    if isinstance(fixed, (int, float)):
        return isinstance(value, (int, float)) and float(value) == float(fixed)
    return bool(value == fixed)


def _yaml_scalar(value: Any) -> str:
    """``value`` as YAML writes a scalar (``true``, ``2.0``, ``''``)."""
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()
