"""What a results store holds: the trials of one campaign, or single trials (``lpbench trial --out``).

A store belongs to the campaign that first stores trials in it, known by its name and a fingerprint of
its resolved trials (each trial's key and scenario), so the same campaign file run again matches and a
changed one does not. Another campaign, or single trials, are refused; ``--extend`` adds planners,
scenarios and trials to the stored campaign: same name, and every stored trial still planned, with
the scenario it ran.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping

from .campaign import Campaign
from .errors import UserError
from .scenario import Scenario

CAMPAIGN = "campaign"
TRIALS = "trials"


@dataclass(frozen=True)
class Owner:
    """Whose trials a store holds: a campaign (``name``, ``fingerprint``), or single trials."""

    kind: str
    name: str
    fingerprint: str | None = None
    """``None`` for single trials, and for a campaign stored before stores recorded fingerprints."""

    def describe(self) -> str:
        if self.kind == TRIALS:
            return "single trials (lpbench trial --out)"
        return f"campaign {self.name!r}" + (f" (fingerprint {self.fingerprint[:12]})" if self.fingerprint else "")

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def from_json(cls, text: str) -> Owner:
        data = json.loads(text)
        return cls(str(data["kind"]), str(data["name"]), data.get("fingerprint"))


@dataclass(frozen=True)
class Claim:
    """What a writer would store: its owner, and the trials it plans (key -> scenario as stored)."""

    owner: Owner
    planned: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def of_campaign(cls, campaign: Campaign) -> Claim:
        planned = {t.key: stored_form(t.scenario) for t in campaign.trials}
        text = json.dumps({"name": campaign.name, "trials": planned}, sort_keys=True)
        return cls(Owner(CAMPAIGN, campaign.name, hashlib.sha256(text.encode()).hexdigest()), planned)


SINGLE_TRIALS = Claim(Owner(TRIALS, "trial"))


def stored_form(scenario: Scenario) -> Any:
    """``scenario`` as the store holds it (its JSON, read back), so a planned and a stored one compare."""
    return json.loads(json.dumps(scenario.to_dict()))


def current_form(stored: Any) -> Any:
    """A stored scenario as this lpbench would store it: settings added since it ran take their defaults
    (they change nothing a trial of before did). One that cannot be read stays as it is."""
    try:
        return stored_form(Scenario.from_dict(stored))
    except (KeyError, TypeError, ValueError, UserError):
        return stored


def recorded_owner(info: Mapping[str, str], has_trials: bool) -> Owner | None:
    """The owner a store's ``info`` table names; for a store written before owners were recorded, the
    campaign ``lpbench run`` described there, else single trials when it holds any."""
    if "owner" in info:
        return Owner.from_json(info["owner"])
    if "campaign" in info:
        return Owner(CAMPAIGN, str(json.loads(info["campaign"])["name"]))
    return SINGLE_TRIALS.owner if has_trials else None


def admit(where: str, stored: Owner | None, stored_trials: Mapping[str, Any], claim: Claim, extend: bool) -> None:
    """Refuse (:class:`UserError`) ``claim`` on a store that holds ``stored_trials`` (key -> scenario) of
    ``stored``, unless they are its own, or ``extend`` asks to add to them. A store without trials is
    anyone's: nothing in it is lost."""
    wanted = claim.owner
    if stored is None or not stored_trials or stored == wanted:
        return
    if stored.kind != wanted.kind:
        raise UserError(f"{where} holds {stored.describe()}, not {wanted.describe()}; choose another --out")
    if stored.fingerprint is not None and not extend:
        raise UserError(f"{where} holds {stored.describe()}, not this {wanted.describe()}; choose another --out, "
                        "or pass --extend to add this campaign's planners, scenarios and trials to it")
    if stored.name != wanted.name:
        raise UserError(f"{where} holds {stored.describe()}, not campaign {wanted.name!r}; choose another --out "
                        "(--extend adds to a campaign of the same name)")
    for key, scenario in stored_trials.items():
        if key not in claim.planned:
            raise UserError(f"{where} holds trial {key!r}, which campaign {wanted.name!r} no longer plans; "
                            "a campaign may add planners, scenarios and trials, not drop them")
        if claim.planned[key] != current_form(scenario):
            raise UserError(f"{where} holds trial {key!r} as it ran, and campaign {wanted.name!r} now plans it "
                            "otherwise (seed, parameters or settings); choose another --out")
