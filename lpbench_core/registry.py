"""One registry per component kind, flattened from the plugins' registration hooks.

Core code asks the registry for components by name; it never calls ``pm.hook`` itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterable, Mapping

from .components import COMPONENT_TYPES, KINDS, Component, Kind, MetricComponent
from .errors import DuplicateComponentError, UnknownComponentError
from .faults import ComponentFault, call
from .names import unknown_name_message
from .plugins import PluginFailure, PluginInfo, Plugins, get_plugin_manager

if TYPE_CHECKING:
    from .results import TrialRecord
    from .worlds import World, WorldInstance

HOOKS: Mapping[Kind, str] = {
    "simulator": "lpbench_simulators",
    "global_planner": "lpbench_global_planners",
    "local_planner": "lpbench_local_planners",
    "metric": "lpbench_metrics",
    "world": "lpbench_worlds",
}


def kind_label(kind: Kind) -> str:
    return kind.replace("_", " ")


@dataclass(frozen=True)
class Registered:
    """A component and the plugin that registered it."""

    component: Component
    plugin: PluginInfo


class Registry:
    """Components by kind and name, with the plugins they came from."""

    def __init__(self, plugins: Plugins) -> None:
        self.plugins = plugins
        self.failures: list[PluginFailure] = list(plugins.failures)
        self._by_kind: dict[Kind, dict[str, Registered]] = {kind: {} for kind in KINDS}
        self._worlds: dict[str, World] = {}
        for kind in KINDS:
            self._collect(kind)

    @classmethod
    def load(cls, extra: Iterable[tuple[object, PluginInfo]] = (), *, autoload: bool | None = None) -> Registry:
        """The registry of every installed plugin (plus ``extra``)."""
        return cls(get_plugin_manager(extra, autoload=autoload))

    def _collect(self, kind: Kind) -> None:
        expected = COMPONENT_TYPES[kind]
        table = self._by_kind[kind]
        caller = getattr(self.plugins.manager.hook, HOOKS[kind])
        for impl in caller.get_hookimpls():
            info = self.plugins.info[impl.plugin_name]
            try:
                returned = list(impl.function() or ())
            except Exception as exc:  # one plugin's bug must not hide the others
                self.failures.append(
                    PluginFailure(info.name, info.distribution, f"{HOOKS[kind]}() raised {type(exc).__name__}: {exc}")
                )
                continue
            for component in returned:
                if not isinstance(component, expected):
                    self.failures.append(PluginFailure(
                        info.name, info.distribution,
                        f"{HOOKS[kind]}() returned {type(component).__name__}, expected {expected.__name__}",
                    ))
                    continue
                if component.name in table:
                    first = table[component.name].plugin
                    raise DuplicateComponentError(
                        f"{kind_label(kind)} {component.name!r} is registered twice: by {first.distribution} "
                        f"(plugin {first.name!r}) and by {info.distribution} (plugin {info.name!r})"
                    )
                table[component.name] = Registered(component, info)

    def names(self, kind: Kind) -> list[str]:
        return sorted(self._by_kind[kind])

    def entries(self, kind: Kind) -> list[Registered]:
        return [self._by_kind[kind][name] for name in self.names(kind)]

    def get(self, kind: Kind, name: str) -> Component:
        """The component ``name`` of ``kind``; an unknown name suggests the closest ones."""
        try:
            return self._by_kind[kind][name].component
        except KeyError:
            raise UnknownComponentError(unknown_name_message(kind_label(kind), name, self.names(kind))) from None

    def origin(self, kind: Kind, name: str) -> PluginInfo:
        """The plugin (and its distribution and version) that registered the component ``name``."""
        self.get(kind, name)
        return self._by_kind[kind][name].plugin

    def metric(self, name: str) -> MetricComponent:
        component = self.get("metric", name)
        assert isinstance(component, MetricComponent)
        return component

    def world(self, name: str) -> World:
        """The world ``name``, loaded on first use (a world is immutable; a trial process that runs many
        trials reads its file once)."""
        if name not in self._worlds:
            self._worlds[name] = self.get("world", name).factory()
        return self._worlds[name]

    def scene(self, world: str, variant: str) -> WorldInstance | None:
        """The scene of ``world``'s ``variant``; ``None`` when no installed plugin provides the world (a store
        read where its world pack is not installed)."""
        try:
            return self.world(world).instance(variant)
        except UnknownComponentError:
            return None

    def metric_values(self) -> dict[str, Any]:
        """Every metric value name with its unit and better-direction, for tables and reports."""
        return {v.name: v for entry in self.entries("metric") for v in entry.component.values}  # type: ignore[attr-defined]

    def trial_finished(self, record: TrialRecord) -> list[str]:
        """Call every plugin's ``lpbench_trial_finished``; a plugin that raises is reported (one line each,
        returned) and the others still run."""
        faults = []
        for impl in self.plugins.manager.hook.lpbench_trial_finished.get_hookimpls():
            try:
                call(f"plugin {impl.plugin_name!r} (lpbench_trial_finished)", impl.function,
                     *[{"record": record}[name] for name in impl.argnames])
            except ComponentFault as fault:
                faults.append(str(fault))
        return faults
