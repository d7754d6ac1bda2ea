"""Loading plugins: the pluggy manager, entry points of group ``lpbench``, and what failed to load.

Bundled plugins are found the same way as third-party ones: through their distribution's entry points.

Environment:
- ``LPBENCH_DISABLE_PLUGIN_AUTOLOAD=1`` loads no entry point (plugins passed explicitly still load).
- ``LPBENCH_DISABLED_PLUGINS=name,name`` skips those entry points (by entry-point name).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from importlib import metadata
from typing import Iterable

import pluggy

from . import hookspecs

ENTRY_POINT_GROUP = "lpbench"
AUTOLOAD_ENV = "LPBENCH_DISABLE_PLUGIN_AUTOLOAD"
DISABLED_ENV = "LPBENCH_DISABLED_PLUGINS"


@dataclass(frozen=True)
class PluginInfo:
    """Where a plugin comes from: its registered name, distribution and version."""

    name: str
    distribution: str
    version: str


@dataclass(frozen=True)
class PluginFailure:
    """A plugin that could not be loaded, and why."""

    name: str
    distribution: str
    reason: str

    def __str__(self) -> str:
        return f"plugin {self.name!r} from {self.distribution} was skipped: {self.reason}"


@dataclass
class Plugins:
    """A plugin manager together with what lpbench knows of each registered plugin."""

    manager: pluggy.PluginManager
    info: dict[str, PluginInfo] = field(default_factory=dict)
    failures: list[PluginFailure] = field(default_factory=list)
    disabled: tuple[str, ...] = ()

    def register(self, plugin: object, info: PluginInfo) -> None:
        """Register ``plugin``; one that is registered already (an installed plugin also given as a module)
        counts once, and one whose hooks do not match a hookspec is skipped as a failure."""
        if self.manager.is_registered(plugin):
            return
        self.manager.register(plugin, name=info.name)
        try:
            self.manager.check_pending()
        except pluggy.PluginValidationError as exc:
            self.manager.unregister(name=info.name)
            self.failures.append(PluginFailure(info.name, info.distribution, str(exc)))
            return
        self.info[info.name] = info


def _truthy(value: str | None) -> bool:
    return (value or "").strip().lower() not in ("", "0", "false", "no")


def _disabled_names() -> tuple[str, ...]:
    return tuple(n.strip() for n in os.environ.get(DISABLED_ENV, "").split(",") if n.strip())


def get_plugin_manager(extra: Iterable[tuple[object, PluginInfo]] = (), *, autoload: bool | None = None) -> Plugins:
    """A fresh plugin manager with the entry-point plugins loaded and ``extra`` (plugin, info) pairs added.

    A plugin whose import raises, or whose hooks are unknown, is recorded in ``failures`` and skipped.
    """
    manager = pluggy.PluginManager(hookspecs.PROJECT)
    manager.add_hookspecs(hookspecs)
    disabled = _disabled_names()
    plugins = Plugins(manager, disabled=disabled)
    if autoload is None:
        autoload = not _truthy(os.environ.get(AUTOLOAD_ENV))
    if autoload:
        for ep in sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
            if ep.name in disabled or ep.name in plugins.info:
                continue
            dist = ep.dist.name if ep.dist else "unknown distribution"
            version = ep.dist.version if ep.dist else "unknown"
            try:
                module = ep.load()
            except Exception as exc:  # a broken plugin must not take lpbench down
                plugins.failures.append(PluginFailure(ep.name, dist, f"import failed: {type(exc).__name__}: {exc}"))
                continue
            plugins.register(module, PluginInfo(ep.name, dist, version))
    for plugin, info in extra:
        if info.name not in disabled:
            plugins.register(plugin, info)
    return plugins
