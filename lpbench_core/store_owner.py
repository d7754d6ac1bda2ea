"""What a results store holds: the trials of one campaign, or single trials (``lpbench trial --out``).

A store belongs to the campaign that first stores trials in it, known by its name and a fingerprint of
its resolved trials (each trial's key and scenario, less what is at its default), so the same campaign
file run again matches, also under a later lpbench that has added settings, and a changed one does not.
Another campaign, or single trials, are refused; ``--extend`` adds planners, scenarios and trials to the
stored campaign: same name, and every stored trial still planned, with the scenario it ran and its
components' parameters as they ran (a default changed since refuses; a parameter added since does not).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping

from .campaign import Campaign
from .errors import UserError
from .registry import Registry
from .runner import component_configs, resolve
from .scenario import ComponentConfig, Scenario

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
    full_fingerprint: str | None = None
    """The sha256 of every field and setting, defaults included: the fingerprint stores recorded before it
    left defaults out. A store that recorded it still resumes."""
    params: Mapping[str, Any] = field(default_factory=dict)
    """key -> the parameters each component of that planned trial would run with (kind -> name -> value,
    as a trace's ``meta["params"]`` stores them); empty when not known, and then not compared."""

    @classmethod
    def of_campaign(cls, campaign: Campaign, registry: Registry | None = None) -> Claim:
        """The claim of ``campaign``; with the ``registry`` it runs on, its components' parameters too."""
        planned = {t.key: stored_form(t.scenario) for t in campaign.trials}
        owner = Owner(CAMPAIGN, campaign.name, fingerprint(campaign.name, planned))
        params = planned_params(campaign, registry) if registry is not None else {}
        return cls(owner, planned, _digest(campaign.name, planned), params)

    def accepts(self, fingerprint: str | None) -> bool:
        """Whether ``fingerprint`` is this claim's campaign's, with defaults left out or not."""
        return fingerprint is not None and fingerprint in (self.owner.fingerprint, self.full_fingerprint)


SINGLE_TRIALS = Claim(Owner(TRIALS, "trial"))


def as_stored(value: Any) -> Any:
    """``value`` as the store gives it back: its JSON (anything JSON lacks written as text), read back."""
    return json.loads(json.dumps(value, default=str))


def stored_form(scenario: Scenario) -> Any:
    """``scenario`` as the store holds it, so a planned and a stored one compare."""
    return as_stored(scenario.to_dict())


_DEFAULT = stored_form(Scenario(world="", variant="", local_planner=ComponentConfig("")))


def fingerprint(name: str, planned: Mapping[str, Any]) -> str:
    """The fingerprint of campaign ``name`` with ``planned`` trials (key -> scenario as stored): the sha256
    of each scenario without the fields and settings that hold their defaults. A setting a later lpbench
    adds takes its default in every trial stored before, so it leaves the fingerprint as it was."""
    return _digest(name, {key: _without_defaults(scenario) for key, scenario in planned.items()})


def _without_defaults(scenario: Mapping[str, Any]) -> dict[str, Any]:
    kept = _changed({k: v for k, v in scenario.items() if k != "settings"}, _DEFAULT)
    settings = _changed(scenario.get("settings", {}), _DEFAULT["settings"])
    return kept | {"settings": settings} if settings else kept


def _changed(values: Mapping[str, Any], defaults: Mapping[str, Any]) -> dict[str, Any]:
    """The entries of ``values`` that ``defaults`` lacks or holds otherwise."""
    return {k: v for k, v in values.items() if k not in defaults or v != defaults[k]}


def _digest(name: str, trials: Mapping[str, Any]) -> str:
    return hashlib.sha256(json.dumps({"name": name, "trials": trials}, sort_keys=True).encode()).hexdigest()


def planned_params(campaign: Campaign, registry: Registry) -> dict[str, Any]:
    """key -> the parameters each component of the campaign's trial would run with, as stored (resolved
    once per distinct component)."""
    resolved: dict[str, Any] = {}

    def params(kind: str, config: ComponentConfig) -> Any:
        which = json.dumps([kind, config.plugin, config.params], sort_keys=True, default=str)
        if which not in resolved:
            resolved[which] = as_stored(resolve(registry, kind, config)[1])
        return resolved[which]

    return {t.key: {kind: params(kind, config) for kind, config in component_configs(t.scenario).items()}
            for t in campaign.trials}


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


def admit(where: str, stored: Owner | None, stored_trials: Mapping[str, Any], claim: Claim, extend: bool,
          ran_params: Mapping[str, Any] | None = None) -> None:
    """Refuse (:class:`UserError`) ``claim`` on a store that holds ``stored_trials`` (key -> scenario) of
    ``stored``, ran with ``ran_params`` (key -> their ``meta["params"]``, where recorded), unless they are its
    own, or ``extend`` asks to add to them. A store without trials is anyone's: nothing in it is lost. A
    campaign's own stored trials are checked one by one even when the fingerprint matches: a default
    changed since they ran, of a setting or of a component's parameter, would leave it as it was."""
    wanted = claim.owner
    if stored is None or not stored_trials or (stored == wanted and stored.kind == TRIALS):
        return
    if stored.kind != wanted.kind:
        raise UserError(f"{where} holds {stored.describe()}, not {wanted.describe()}; choose another --out")
    if stored.fingerprint is not None and not extend and not claim.accepts(stored.fingerprint):
        raise UserError(f"{where} holds {stored.describe()}, not this {wanted.describe()}; choose another --out, "
                        "or pass --extend to add this campaign's planners, scenarios and trials to it")
    if stored.name != wanted.name:
        raise UserError(f"{where} holds {stored.describe()}, not campaign {wanted.name!r}; choose another --out "
                        "(--extend adds to a campaign of the same name)")
    for key, scenario in stored_trials.items():
        if key not in claim.planned:
            raise UserError(f"{where} holds trial {key!r}, which campaign {wanted.name!r} no longer plans; "
                            "a campaign may add planners, scenarios and trials, not drop them")
        planned = claim.planned[key]
        if scenario != planned and (ran := current_form(scenario)) != planned:  # read it only when it differs
            raise UserError(f"{where} holds trial {key!r} as it ran, and campaign {wanted.name!r} now plans it "
                            f"otherwise ({_difference(ran, planned)}); choose another --out")
        if key in claim.params and (changed := _params_difference((ran_params or {}).get(key), claim.params[key])):
            raise UserError(f"{where} holds trial {key!r} as it ran, and campaign {wanted.name!r} would now run it "
                            f"otherwise ({changed}); choose another --out")


def _params_difference(ran: Mapping[str, Any] | None, planned: Mapping[str, Any]) -> str | None:
    """The first parameter a trial ran with (``meta["params"]``, kind -> name -> value) that its components
    would now take otherwise, with both values; ``None`` when there is none or none was recorded. A
    parameter added since the trial ran is not compared: it ran as that parameter's default has it."""
    for kind in sorted(planned):
        for name, then in sorted(((ran or {}).get(kind) or {}).items()):
            if name not in planned[kind]:
                return f"params.{kind}.{name}: {json.dumps(then)} as it ran, no such parameter now"
            if json.dumps(then, sort_keys=True) != json.dumps(now := planned[kind][name], sort_keys=True):
                return f"params.{kind}.{name}: {json.dumps(then)} as it ran, {json.dumps(now)} now"
    return None


def _difference(ran: Any, planned: Any, path: str = "") -> str:
    """Where two scenarios as stored first differ, with both values: ``settings.timeout: 300 as it ran,
    120 now``."""
    if isinstance(ran, dict) and isinstance(planned, dict):
        for key in sorted(set(ran) | set(planned)):
            if ran.get(key) != planned.get(key):
                return _difference(ran.get(key), planned.get(key), f"{path}{key}.")
    return f"{path[:-1]}: {json.dumps(ran)} as it ran, {json.dumps(planned)} now"
