"""Fixtures of the report tests: the campaign a report is built of, and the browser that opens it."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import pytest

from lpbench_core.registry import Registry

from . import browser
from .campaigns import barn_campaign, crowd_campaign, fake_campaign

Campaign = tuple[Path, Registry]


@pytest.fixture(scope="session")
def make_campaign(tmp_path_factory: pytest.TempPathFactory) -> Callable[..., Campaign]:
    """``make_campaign(scenarios=(open, walled), planners=(fast, slow))`` runs the test campaign with those
    labels into a fresh folder and returns (folder, registry). The one place that decides what a report
    is built of: swap :func:`fake_campaign` for a small real campaign here."""

    def make(**labels: tuple[str, str]) -> Campaign:
        folder = tmp_path_factory.mktemp("campaign")
        return folder, fake_campaign(folder, **labels)

    return make


@pytest.fixture(scope="session")
def campaign(make_campaign: Callable[..., Campaign]) -> Campaign:
    return make_campaign()


@pytest.fixture(scope="session")
def crowd(tmp_path_factory: pytest.TempPathFactory) -> Campaign:
    """A real campaign with people in one of its two scenarios (:data:`~tests.report.campaigns.CROWD_CAMPAIGN`),
    run by ``lpbench run``, which left its report and trial pages in the folder too: (folder, registry)."""
    folder = tmp_path_factory.mktemp("crowd") / "out"
    crowd_campaign(folder)
    return folder, Registry.load()


@pytest.fixture(scope="session")
def barn(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of a real campaign over six generated BARN worlds (:func:`~tests.report.campaigns.barn_campaign`),
    run by ``lpbench run``, with its report."""
    folder = tmp_path_factory.mktemp("barn") / "out"
    barn_campaign(folder)
    return folder


@pytest.fixture(scope="session")
def chromium() -> str:
    return browser.chromium()
