"""The reproducibility block: versions, machines, the campaign file, seeds and dates of a results folder."""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from datetime import datetime, timezone
from typing import Any, Mapping

import pandas as pd
import yaml


@dataclass(frozen=True)
class Variants:
    """Distinct values of a JSON column (e.g. package versions) with the number of trials each holds."""

    values: tuple[tuple[Mapping[str, Any], int], ...]

    @property
    def uniform(self) -> bool:
        return len(self.values) <= 1


@dataclass(frozen=True)
class SeedRow:
    scenario: str
    seeds: tuple[tuple[int, int], ...]
    """(trial index, seed) pairs; every planner of the scenario met the same seed in trial k."""


@dataclass(frozen=True)
class Provenance:
    campaign: str
    source: str | None
    campaign_yaml: str
    base_seed: Any
    versions: Variants
    machines: Variants
    seeds: tuple[SeedRow, ...]
    first_trial: str
    last_trial: str
    generated: str


def _variants(column: pd.Series) -> Variants:
    counts = Counter(column)
    return Variants(tuple((json.loads(text), n) for text, n in counts.most_common()))


def provenance(trials: pd.DataFrame, info: Mapping[str, Any]) -> Provenance:
    """What reproduces the stored trials: each trial is determined by (scenario, planner config, seed, versions)."""
    campaign = info.get("campaign") or {}
    spec = campaign.get("spec") or {}
    scenario = trials["cell"].str.split("|").str[0]
    seeds = (trials.assign(scenario=scenario)[["scenario", "trial_index", "seed"]]
             .drop_duplicates().sort_values(["trial_index"], kind="stable"))
    rows = tuple(
        SeedRow(label, tuple(zip(group["trial_index"].astype(int), group["seed"].astype(int))))
        for label, group in seeds.groupby("scenario", sort=False)
    )
    return Provenance(
        campaign=str(campaign.get("name") or (trials["campaign"].iloc[0] if len(trials) else "")),
        source=campaign.get("source"),
        campaign_yaml=yaml.safe_dump(spec, sort_keys=False, allow_unicode=True) if spec else "",
        base_seed=spec.get("base_seed", 0),
        versions=_variants(trials["versions"]),
        machines=_variants(trials["machine"]),
        seeds=rows,
        first_trial=str(trials["created"].min()) if len(trials) else "",
        last_trial=str(trials["created"].max()) if len(trials) else "",
        generated=datetime.now(timezone.utc).isoformat(timespec="seconds"),
    )
