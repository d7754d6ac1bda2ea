"""Descriptors that plugins return from the registration hooks: what a component is, never an instance.

A descriptor is cheap to build; the heavy imports (pybullet, casadi, ompl, fcl) belong in its factory.
"""

from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Callable, Literal, Mapping

from .errors import UserError
from .params import merge_params

KINDS = ("simulator", "global_planner", "local_planner", "metric", "world")
Kind = Literal["simulator", "global_planner", "local_planner", "metric", "world"]


def _frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class Component:
    """A named component.

    - ``factory`` builds it (see :mod:`lpbench_core.interfaces` for its arguments);
    - ``defaults`` are its parameters with their default values (the keys a user may set);
    - ``ignored`` are parameter names, or ``fnmatch`` patterns such as ``"*.enabled"``, that a user's file
      may hold and that the component accepts and ignores (settings of another implementation);
    - ``fixed`` maps settings of the implementation the component reproduces, which it models at one value
      only, to that value (teb's ``enable_homotopy_class_planning: false``): a user's file may give that
      value, which is accepted and dropped; any other is refused as not modelled;
    - ``module`` is the module the factory imports to build the component (``lpbench_dwb.planner``), so
      that ``lpbench plugins`` can tell a component whose code cannot be imported without building it;
      empty when that is the factory's own module;
    - ``check`` validates merged parameters by the component's own rules (ranges, combinations),
      raising :class:`~lpbench_core.errors.UserError`, so that a campaign is refused before its first
      trial rather than in a worker; it must be cheap (build nothing costly).
    """

    name: str
    factory: Callable[..., Any]
    description: str
    defaults: Mapping[str, Any] = field(default_factory=dict)
    ignored: tuple[str, ...] = ()
    fixed: Mapping[str, Any] = field(default_factory=dict)
    module: str = ""
    check: Callable[[Mapping[str, Any]], None] | None = None
    kind: Kind = field(init=False, default="simulator")

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").replace("-", "").isalnum():
            raise ValueError(f"component name {self.name!r} must be letters, digits, '_' or '-'")
        object.__setattr__(self, "defaults", _frozen(self.defaults))
        object.__setattr__(self, "ignored", tuple(self.ignored))
        object.__setattr__(self, "fixed", _frozen(self.fixed))

    def parameters(self, overrides: Mapping[str, Any], where: str) -> dict[str, Any]:
        """The defaults updated with ``overrides``, checked by type (see
        :func:`~lpbench_core.params.merge_params`) and by the component's own ``check``."""
        merged = merge_params(self.defaults, overrides, where, self.ignored, self.fixed)
        if self.check is not None:
            try:
                self.check(merged)
            except UserError as exc:
                raise UserError(f"{where}: {exc}") from None
        return merged

    def import_error(self) -> str | None:
        """Why the component's code cannot be imported (one line), or ``None`` when it can."""
        name = self.module or getattr(self.factory, "__module__", "")
        if not name:
            return None
        try:
            importlib.import_module(name)
        except Exception as exc:
            return f"{type(exc).__name__}: {exc}"
        return None

    def build(self, *args: Any, settings: Any = None, seed: int | None = None) -> Any:
        """``factory(*args)``, with ``settings=`` (the trial's :class:`~lpbench_core.scenario.RunSettings`)
        and ``seed=`` (the trial's seed) added where the factory declares a parameter of that name."""
        offered = {"settings": settings, "seed": seed}
        declared = _declared(self.factory)
        return self.factory(*args, **{k: v for k, v in offered.items() if v is not None and k in declared})


def _declared(factory: Callable[..., Any]) -> set[str]:
    """The names of ``factory``'s parameters (none when it has no signature to read)."""
    try:
        return set(inspect.signature(factory).parameters)
    except (TypeError, ValueError):
        return set()


@dataclass(frozen=True)
class SimulatorComponent(Component):
    kind: Kind = field(init=False, default="simulator")


@dataclass(frozen=True)
class GlobalPlannerComponent(Component):
    kind: Kind = field(init=False, default="global_planner")


@dataclass(frozen=True)
class LocalPlannerComponent(Component):
    kind: Kind = field(init=False, default="local_planner")


@dataclass(frozen=True)
class MetricValue:
    """One number a metric produces: its name, unit, which direction is better, and what it means."""

    name: str
    unit: str
    better: Literal["lower", "higher", "none"]
    description: str = ""


@dataclass(frozen=True)
class MetricComponent(Component):
    values: tuple[MetricValue, ...] = ()
    kind: Kind = field(init=False, default="metric")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.values:
            raise ValueError(f"metric {self.name!r} declares no values")


@dataclass(frozen=True)
class WorldComponent(Component):
    """A world; ``factory()`` returns a :class:`~lpbench_core.worlds.World`. Use :func:`world_file`."""

    kind: Kind = field(init=False, default="world")


def world_file(path: Path | str, description: str = "") -> WorldComponent:
    """The descriptor of a world stored in a YAML world file (named by the file's stem)."""
    from .worlds import load_world

    path = Path(path)
    return WorldComponent(name=path.stem, factory=lambda: load_world(path), description=description)


COMPONENT_TYPES: Mapping[str, type[Component]] = {
    "simulator": SimulatorComponent,
    "global_planner": GlobalPlannerComponent,
    "local_planner": LocalPlannerComponent,
    "metric": MetricComponent,
    "world": WorldComponent,
}
