"""Running a campaign's trials into a results store, skipping those already stored (resume)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .campaign import Campaign, PlannedTrial
from .errors import UserError
from .registry import Registry
from .results import ResultsStore, TrialRecord
from .runner import run_trial

Progress = Callable[[PlannedTrial, TrialRecord], None]


@dataclass(frozen=True)
class CampaignRun:
    """What a run did: trials run now, trials found already stored, and how many of those run failed."""

    ran: int
    skipped: int
    failed: int


def pending_trials(campaign: Campaign, store: ResultsStore, resume: bool) -> list[PlannedTrial]:
    """The trials still to run; without ``resume`` a store holding any of them is an error."""
    stored = store.keys()
    done = [t for t in campaign.trials if t.key in stored]
    if done and not resume:
        raise UserError(
            f"{store.path} already holds {len(done)} trials of this campaign; pass --resume to run only the "
            "missing ones, or choose another --out"
        )
    return [t for t in campaign.trials if t.key not in stored]


def run_campaign(campaign: Campaign, registry: Registry, store: ResultsStore, *, resume: bool = False,
                 progress: Progress | None = None) -> CampaignRun:
    """Run every pending trial in this process, storing each as soon as it ends."""
    todo = pending_trials(campaign, store, resume)
    store.set_info("campaign", {"name": campaign.name, "spec": campaign.spec,
                                "source": str(campaign.source) if campaign.source else None})
    failed = 0
    for planned in todo:
        result = run_trial(planned.scenario, registry)
        record = TrialRecord(planned.key, campaign.name, planned.cell, planned.trial_index, planned.scenario,
                             result.trace, result.metrics)
        store.add(record)
        registry.trial_finished(record)
        failed += not result.trace.succeeded
        if progress:
            progress(planned, record)
    return CampaignRun(len(todo), len(campaign.trials) - len(todo), failed)
