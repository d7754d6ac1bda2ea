"""Every hook of lpbench_core.hookspecs is documented in docs/plugins.md with its exact signature."""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

from lpbench_core import hookspecs

DOCS = Path(__file__).resolve().parents[2] / "docs" / "plugins.md"
HOOKS = [fn for _, fn in inspect.getmembers(hookspecs, inspect.isfunction) if hasattr(fn, f"{hookspecs.PROJECT}_spec")]


def signature(fn) -> str:
    """``name(args) -> return`` as the source writes it (the annotations are strings, shown unquoted)."""
    return fn.__name__ + str(inspect.signature(fn)).replace("'", "")


def test_every_hookspec_is_found():
    assert len(HOOKS) >= 6


@pytest.mark.parametrize("hook", HOOKS, ids=lambda fn: fn.__name__)
def test_documented_with_its_exact_signature(hook):
    text = DOCS.read_text(encoding="utf-8")
    assert f"def {signature(hook)}" in text, f"docs/plugins.md lacks `def {signature(hook)}`"
    assert f"### `{hook.__name__}`" in text, f"docs/plugins.md has no section for {hook.__name__}"
