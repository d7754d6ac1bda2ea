"""Which campaign a store's trials belong to: the fingerprint leaves out what holds its default, so a
setting added in a later lpbench keeps a folder resumable; a store fingerprinted with the defaults in it
is still its campaign's; a default changed since the trials ran refuses the resume and names the setting.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json

import pytest

from lpbench_core.errors import UserError
from lpbench_core.scenario import ComponentConfig, RunSettings, Scenario
from lpbench_core.store_owner import Claim, Owner, admit, fingerprint, stored_form


def scenario(seed: int = 3, **settings) -> Scenario:
    return Scenario(world="line", variant="static", task="main",
                    local_planner=ComponentConfig("gotogoal", {"speed": 1}), global_planner=ComponentConfig("straight"),
                    simulator=ComponentConfig("kinematic"), seed=seed, settings=RunSettings(**settings))


def claim_of(*scenarios: Scenario) -> Claim:
    planned = {f"A|ok#{i}": stored_form(sc) for i, sc in enumerate(scenarios)}
    return Claim(Owner("campaign", "c", fingerprint("c", planned)), planned, _full_fingerprint(planned))


def _full_fingerprint(planned: dict) -> str:
    """The fingerprint of every field and setting, defaults included, as stores recorded it before."""
    return hashlib.sha256(json.dumps({"name": "c", "trials": planned}, sort_keys=True).encode()).hexdigest()


@pytest.mark.parametrize("name", [f.name for f in dataclasses.fields(RunSettings)])
def test_each_setting_at_its_default_leaves_the_fingerprint_as_it_was_without_it(name):
    planned = {"A|ok#0": stored_form(scenario()), "A|ok#1": stored_form(scenario(seed=4))}
    before = json.loads(json.dumps(planned))
    for form in before.values():
        del form["settings"][name]  # as an lpbench without the setting stored it
    assert fingerprint("c", before) == fingerprint("c", planned)


def test_a_field_at_its_default_leaves_the_fingerprint_as_it_was_without_it():
    planned = {"k": stored_form(scenario())}
    before = {"k": {k: v for k, v in planned["k"].items() if k not in ("plan_seed", "payload_mass", "metrics")}}
    assert fingerprint("c", before) == fingerprint("c", planned)


def test_what_a_campaign_sets_is_in_its_fingerprint():
    base = fingerprint("c", {"k": stored_form(scenario())})
    others = [fingerprint("d", {"k": stored_form(scenario())}), fingerprint("c", {"j": stored_form(scenario())}),
              fingerprint("c", {"k": stored_form(scenario(seed=4))}),
              fingerprint("c", {"k": stored_form(scenario(timeout=60.0))}),
              fingerprint("c", {"k": stored_form(dataclasses.replace(scenario(), plan_seed=9))})]
    assert len({base, *others}) == 6


def test_a_campaign_stored_before_a_setting_existed_resumes():
    claim = claim_of(scenario(), scenario(seed=4))
    before = json.loads(json.dumps(dict(claim.planned)))
    for form in before.values():
        del form["settings"]["trace_rate"]
    stored = Owner("campaign", "c", fingerprint("c", before))
    admit("store", stored, before, claim, extend=False)  # nothing raised


def test_a_store_fingerprinted_with_the_defaults_in_it_is_still_its_campaigns():
    claim = claim_of(scenario(), scenario(seed=4))
    assert claim.full_fingerprint != claim.owner.fingerprint
    admit("store", Owner("campaign", "c", claim.full_fingerprint), dict(claim.planned), claim, extend=False)
    with pytest.raises(UserError, match="not this campaign 'c'"):
        admit("store", Owner("campaign", "c", "0" * 64), dict(claim.planned), claim, extend=False)


def test_a_default_changed_since_the_trials_ran_refuses_the_resume_and_names_the_setting():
    claim = claim_of(scenario(), scenario(seed=4))
    ran = json.loads(json.dumps(dict(claim.planned)))
    ran["A|ok#1"]["settings"]["timeout"] = 999.0  # the default when it ran; the fingerprint cannot tell
    with pytest.raises(UserError) as refused:
        admit("store", claim.owner, ran, claim, extend=False)
    assert str(refused.value) == (
        "store holds trial 'A|ok#1' as it ran, and campaign 'c' now plans it otherwise (settings.timeout: 999.0 as "
        f"it ran, {RunSettings().timeout!r} now); choose another --out")


PARAMS = {"local_planner": {"speed": 1, "mode": "ok"}, "global_planner": {"fail": False}, "simulator": {}}
"""The parameters the components of :func:`scenario` run with, as a trial's meta records them."""


def claim_with_params(*scenarios: Scenario) -> Claim:
    claim = claim_of(*scenarios)
    return dataclasses.replace(claim, params={key: PARAMS for key in claim.planned})


def ran_with(claim: Claim, **changes: dict) -> dict:
    """Each planned trial's recorded parameters, with ``changes`` (kind -> name -> value, None: absent)."""
    ran = {kind: {**values, **changes.get(kind, {})} for kind, values in PARAMS.items()}
    ran = {kind: {k: v for k, v in values.items() if v is not None} for kind, values in ran.items()}
    return {key: ran for key in claim.planned}


def test_a_component_default_changed_since_the_trials_ran_refuses_the_resume_and_names_the_parameter():
    claim = claim_with_params(scenario(), scenario(seed=4))
    with pytest.raises(UserError) as refused:
        admit("store", claim.owner, dict(claim.planned), claim, False, ran_with(claim, local_planner={"speed": 2}))
    assert str(refused.value) == (
        "store holds trial 'A|ok#0' as it ran, and campaign 'c' would now run it otherwise "
        "(params.local_planner.speed: 2 as it ran, 1 now); choose another --out")


def test_a_parameter_a_component_has_dropped_since_the_trials_ran_refuses_the_resume():
    claim = claim_with_params(scenario())
    with pytest.raises(UserError, match=r"\(params.global_planner.old: 0.5 as it ran, no such parameter now\)"):
        admit("store", claim.owner, dict(claim.planned), claim, False, ran_with(claim, global_planner={"old": 0.5}))


def test_a_parameter_added_since_and_parameters_never_recorded_leave_the_resume_as_it_was():
    claim = claim_with_params(scenario(), scenario(seed=4))
    admit("store", claim.owner, dict(claim.planned), claim, False, ran_with(claim, local_planner={"mode": None}))
    admit("store", claim.owner, dict(claim.planned), claim, False, {key: None for key in claim.planned})
    admit("store", claim.owner, dict(claim.planned), claim, False, ran_with(claim))
    admit("store", claim.owner, dict(claim.planned), claim_of(scenario(), scenario(seed=4)), False,
          ran_with(claim, local_planner={"speed": 2}))  # a claim that knows no parameters compares none

