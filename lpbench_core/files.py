"""Reading the YAML files users write (worlds, robots, campaigns, planner parameters).

A file must be UTF-8 text of at most :data:`MAX_FILE_BYTES`, and its document may expand to at most
:data:`MAX_NODES` values, aliases counted at every use (so an alias bomb is refused before it is built);
anything else is one :class:`~lpbench_core.errors.UserError` naming the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import UserError

MAX_FILE_BYTES = 10 * 2**20
"""Largest YAML file read (bytes)."""

MAX_NODES = 1_000_000
"""Most values (scalars, lists, mappings) a YAML document may expand to, each alias counted at every use."""


def expanded_size(root: yaml.Node, limit: int) -> int:
    """How many nodes ``root`` stands for once every alias is expanded; stops counting past ``limit``.
    A document that contains itself (a recursive alias) is refused."""
    sizes: dict[int, int] = {}
    visiting: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        if id(node) in sizes:
            continue
        if isinstance(node, yaml.ScalarNode):
            sizes[id(node)] = 1
            continue
        children = [c for pair in node.value for c in pair] if isinstance(node, yaml.MappingNode) else node.value
        if done:
            visiting.discard(id(node))
            sizes[id(node)] = min(limit + 1, 1 + sum(sizes[id(c)] for c in children))
            continue
        if id(node) in visiting:
            raise ValueError("the document refers to itself")
        visiting.add(id(node))
        stack.append((node, True))
        stack.extend((c, False) for c in children if id(c) not in sizes)
        if any(id(c) in visiting for c in children):
            raise ValueError("the document refers to itself")
    return sizes[id(root)]


def read_yaml(path: Path | str) -> dict[str, Any]:
    """Parse a YAML mapping; an unreadable, oversized, non-UTF-8 or malformed file is a
    :class:`UserError` naming it."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise UserError(f"{path}: larger than {MAX_FILE_BYTES // 2**20} MiB; is it the right file?")
        raw = path.read_bytes()
    except OSError as exc:
        raise UserError(f"cannot read {path}: {exc.strerror or exc}") from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{path}: not UTF-8 text (byte {exc.start} is {raw[exc.start]:#04x})") from None
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return {}
        if expanded_size(node, MAX_NODES) > MAX_NODES:
            raise UserError(f"{path}: expands to more than {MAX_NODES} values (aliases counted at each use)")
        data = loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise UserError(f"{path}:{where}: malformed YAML: {problem}") from exc
    except ValueError as exc:
        raise UserError(f"{path}: {exc}") from exc
    finally:
        loader.dispose()
    if not isinstance(data, dict):
        raise UserError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    return data
