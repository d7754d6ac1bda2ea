"""``lpbench tune``: a search of one local planner's parameters for the best value of one metric, with Optuna.

Candidates. A candidate is the planner's base parameters (what the campaign's configuration of it sets,
or nothing for a plugin named alone: its defaults) updated with parameters drawn from the search space
(:mod:`lpbench_core.tune_space`). Candidate 0 is the base itself. Each candidate runs as a campaign of
its own over the campaign's scenarios and trials, on the executor ``lpbench run`` uses, under the planner
label ``NAME@<number>``; a trial's seed does not depend on the planner, so every candidate meets the same
trials. Candidates run one after another; a candidate's trials run in parallel.

Sampler. Optuna's TPE sampler with its defaults (its first 10 candidates drawn at random), seeded per
candidate from (``--seed``, the candidate's number), so a tune that was interrupted and resumed draws the
candidates an uninterrupted one draws. The base is enqueued as candidate 0; where its values lie in the
space it informs the sampler like any other candidate, else it is scored without drawn parameters.

Score. A candidate scores the mean of the objective over its trials; the study minimises it for an
objective whose better-direction is ``lower`` and maximises it for ``higher``. A trial that did not
succeed, or whose value is not finite, scores its scenario's :func:`penalty`: the worst value among the
successful trials of that scenario of every candidate so far (this one included), made worse by the
larger of their spread and the worst value's magnitude (so a failure ranks below every success of its
scenario so far, and more failures lower a candidate further). Where no trial of the scenario has succeeded yet, the
successful trials of every scenario stand in. A candidate with nothing to score against (no trial of
any candidate has succeeded yet) is recorded as failed in the study: it counts towards ``N`` and is
never the best. A candidate whose parameters the planner refuses (its own check: a drawn combination it
cannot take) runs nothing and scores as if every trial had failed, which steers TPE away from it.

The folder. ``results.db`` holds every candidate's trials (one campaign store, readable by ``lpbench
show`` and ``lpbench report``), ``study.db`` the Optuna study (SQLite); ``best_params.yaml``, ``tune.html``
and ``best_vs_base.html`` are written at the end. Running the same command again resumes: finished
candidates are kept, a candidate interrupted midway keeps what it had drawn and runs only its missing
trials, and ``N`` is the total. Another campaign, planner, space, objective or seed is refused.
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Protocol

import numpy as np
import optuna
import pandas as pd
import yaml
from optuna.trial import TrialState

from . import results
from .campaign import MAX_TRIALS, Campaign, PlannedTrial, derive_seed, load_campaign, parse_campaign
from .components import Component, MetricValue
from .errors import UserError
from .executor import Executor, run_campaign
from .files import read_yaml
from .names import unknown_name_message
from .outcome import Outcome
from .params import nested
from .registry import Registry
from .results import ResultsStore, TrialRecord
from .store_owner import Claim
from .summary import format_number
from .tune_space import Space, load_space
from .whole_files import write_text_whole

STUDY_DB = "study.db"
BEST_PARAMS = "best_params.yaml"
REPORT = "tune.html"
COMPARISON = "best_vs_base.html"

CONTROLLER = "FollowPath"
"""The controller's name in nav2's controller_server (its default ``controller_plugins`` entry)."""

FINISHED = (TrialState.COMPLETE, TrialState.FAIL)
"""The states of a candidate that counts towards ``N``."""


@dataclass(frozen=True)
class TuneSetup:
    """What a tune searches, checked before anything runs: the campaign file (as read, and where), the
    planner (its label, plugin, base parameters and those merged with its defaults), the space, the
    objective, the sampler's seed, and the scenario label of each trial a candidate runs."""

    spec: Mapping[str, Any]
    source: Path
    name: str
    planner: str
    plugin: str
    base: Mapping[str, Any]
    merged_base: Mapping[str, Any]
    space: Space
    objective: MetricValue
    seed: int
    trial_scenarios: tuple[str, ...]

    @property
    def study_name(self) -> str:
        return f"{self.name}/{self.planner}"

    @property
    def direction(self) -> str:
        return "minimize" if self.objective.better == "lower" else "maximize"

    @property
    def enqueued(self) -> dict[str, Any]:
        """The base's value of each space parameter, when the space holds them all (then the base informs
        the sampler as candidate 0); else nothing."""
        return {n: self.merged_base[n] for n in self.space.names} if self.space.contains(self.merged_base) else {}

    def label(self, number: int) -> str:
        """The planner label of candidate ``number`` in the store: ``dwb@3``."""
        return f"{self.planner}@{number}"

    def campaign(self, registry: Registry, candidates: Mapping[int, Mapping[str, Any]]) -> Campaign:
        """The campaign of ``candidates`` (number -> the parameters each sets): the campaign file with its
        planners (and grid) replaced by them."""
        spec = {k: v for k, v in self.spec.items() if k not in ("planners", "grid")}
        spec["planners"] = {self.label(n): {"plugin": self.plugin, "params": dict(params)}
                            for n, params in sorted(candidates.items())}
        return parse_campaign(spec, registry, self.source)

    def claim(self, registry: Registry) -> Claim:
        """The store claim of the campaign with the base as its planner: its fingerprint names the campaign."""
        return Claim.of_campaign(self.campaign(registry, {0: self.base}), registry)

    def identity(self, claim: Claim) -> dict[str, Any]:
        """What a resumed tune must share with the stored one, as JSON: the fingerprint of the campaign's
        ``claim``, the planner, the space, the objective and the seed."""
        return json.loads(json.dumps({"campaign": claim.owner.fingerprint, "planner": self.planner,
                                      "plugin": self.plugin, "space": self.space.to_json(),
                                      "objective": self.objective.name, "seed": self.seed}))


def _objective(registry: Registry, campaign: Campaign, name: str) -> MetricValue:
    """The metric value ``name``, which must have a better-direction and be computed by the campaign."""
    values = registry.metric_values()
    if name not in values:
        raise UserError("--objective: " + unknown_name_message("metric value", name, values))
    value = values[name]
    if value.better not in ("lower", "higher"):
        raise UserError(f"--objective {name}: its better-direction is {value.better!r}, so it can be neither "
                        "minimised nor maximised; choose a metric value whose better-direction is lower or higher")
    listed = campaign.trials[0].scenario.metrics
    metric = next(e.component.name for e in registry.entries("metric")
                  if value in e.component.values)  # type: ignore[attr-defined]
    if listed is not None and metric not in listed:
        raise UserError(f"--objective {name}: {campaign.source}'s metrics leave out {metric!r}, which computes it")
    return value


def prepare(path: Path, registry: Registry, planner: str, space_path: Path, objective: str, seed: int,
            n_trials: int) -> TuneSetup:
    """The setup of a tune of ``planner`` (a planner label of the campaign in ``path``, or a local-planner
    plugin) over the space in ``space_path`` for ``objective``, with ``n_trials`` candidates; every mistake
    a :class:`UserError` before anything runs or is written."""
    campaign = load_campaign(path, registry)
    if planner in (campaign.spec.get("grid") or {}):
        raise UserError(f"--planner {planner}: the campaign sweeps it (grid:); name one of its configurations: "
                        + ", ".join(label for label in campaign.planner_labels if label.startswith(f"{planner}[")))
    config = next((t.scenario.local_planner for t in campaign.trials if t.scenario.local_planner.name == planner), None)
    if config is None and planner not in registry.names("local_planner"):
        choices = [*campaign.planner_labels, *registry.names("local_planner")]
        raise UserError("--planner: " + unknown_name_message("planner label or local-planner plugin", planner, choices))
    plugin, base = (config.plugin, dict(config.params)) if config is not None else (planner, {})
    component = registry.get("local_planner", plugin)
    value = _objective(registry, campaign, objective)
    space = load_space(space_path, component, base)
    setup = TuneSetup(read_yaml(path), Path(path), campaign.name, planner, plugin, base,
                      component.parameters(base, planner), space, value, seed, ())
    scenarios = tuple(t.scenario_label for t in setup.campaign(registry, {0: base}).trials)
    if n_trials * len(scenarios) > MAX_TRIALS:
        raise UserError(f"--n-trials {n_trials}: {n_trials} candidates of {len(scenarios)} trials are more than the "
                        f"{MAX_TRIALS} trials a campaign may have")
    return dataclasses.replace(setup, trial_scenarios=scenarios)


def penalty(values: np.ndarray, better: str) -> float | None:
    """What a failed trial scores beside successful trials' ``values`` (finite, in the objective's unit):
    the worst of them moved away from the better side by the larger of their spread and the worst's
    magnitude, or by 1 when both are 0 (time_taken of 30 to 42 s: 84 s; a success flag of 1: 0);
    ``None`` without values."""
    if not len(values):
        return None
    worst = float(values.max() if better == "lower" else values.min())
    margin = max(float(values.max() - values.min()), abs(worst)) or 1.0
    return worst + margin if better == "lower" else worst - margin


def score(trials: pd.DataFrame, label: str, better: str) -> float | None:
    """The score of candidate ``label`` (module docstring) among ``trials``, every trial of every candidate
    so far (columns ``scenario``, ``planner``, ``ok``: it succeeded, ``value``: the objective's); ``None``
    when no trial of any candidate has succeeded, or ``label`` has no trials."""
    scored = trials.ok & np.isfinite(trials.value)
    good = trials[scored]
    anywhere = penalty(good.value.to_numpy(), better)
    mine = trials[trials.planner == label]
    if anywhere is None or mine.empty:
        return None
    per_scenario = {s: penalty(good.value[good.scenario == s].to_numpy(), better) for s in mine.scenario.unique()}
    fill = np.array([anywhere if per_scenario[s] is None else per_scenario[s] for s in mine.scenario])
    return float(np.where(scored[mine.index], mine.value, fill).mean())


def scored_text(value: float | None, objective: MetricValue) -> str:
    """``29.3 s``: a score to 3 significant digits with the objective's unit (none for ``1``); ``—`` for none."""
    if value is None:
        return "—"
    return format_number(value) + (f" {objective.unit}" if objective.unit not in ("", "1") else "")


@dataclass(frozen=True)
class Candidate:
    """A candidate of the study: its number and planner label, the parameters it sets (base and drawn)
    and the drawn ones, its score (``None`` until scored, and when it could not be), whether it finished,
    why the planner refused it (or ``""``), and its trials stored and how many of them succeeded."""

    number: int
    label: str
    params: Mapping[str, Any]
    drawn: Mapping[str, Any]
    value: float | None
    finished: bool
    refused: str = ""
    trials: int = 0
    succeeded: int = 0

    def describe(self, objective: MetricValue) -> str:
        """``dwb@3: time_taken 29.1 s, 4/4 succeeded (max_vel_x=0.712, sim_time=2.3)``."""
        drawn = ", ".join(f"{k}={format_number(v) if isinstance(v, float) else v}" for k, v in self.drawn.items())
        value = f"{objective.name} {scored_text(self.value, objective)}" if self.value is not None else "not scored"
        what = f"refused: {self.refused}" if self.refused else f"{value}, {self.succeeded}/{self.trials} succeeded"
        return f"{self.label}{' (the base)' if self.number == 0 else ''}: {what}" + (f" ({drawn})" if drawn else "")


class TuneProgress(Protocol):
    """What a running tune tells: a candidate starting with ``pending`` trials to run, each trial stored,
    and each candidate finished (with the best so far)."""

    def started(self, label: str, pending: int) -> None: ...

    def trial_stored(self, planned: PlannedTrial, record: TrialRecord) -> None: ...

    def finished(self, candidate: Candidate, best: Candidate | None) -> None: ...


@dataclass(frozen=True)
class TuneSummary:
    """A tune as it stands: its setup and folder, every candidate, the best and the base (``None`` when
    none could be scored, or the base has not run), and Optuna's parameter importances (a note saying
    why there are none otherwise)."""

    setup: TuneSetup
    folder: Path
    candidates: tuple[Candidate, ...]
    best: Candidate | None
    base: Candidate | None
    importances: Mapping[str, float]
    importance_note: str


class Tuning:
    """A tune's folder open for writing: its results store (locked: one writer at a time) and its Optuna
    study, created with the base enqueued as candidate 0, or resumed when its setup is this one."""

    def __init__(self, setup: TuneSetup, registry: Registry, out: Path) -> None:
        self.setup, self.registry, self.out = setup, registry, Path(out)
        self.component: Component = registry.get("local_planner", setup.plugin)
        self.store = ResultsStore(self.out)
        try:
            owner = self.store.owner()
            if owner is not None and not (self.out / STUDY_DB).exists():
                raise UserError(f"{self.out} holds {owner.describe()}, not a tune; choose another --out")
            self.study = _open_study(setup, registry, self.out)
        except BaseException:
            self.store.close()
            raise

    def close(self) -> None:
        self.store.close()

    def __enter__(self) -> Tuning:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def finished(self) -> int:
        """Candidates that count towards ``N``: scored, refused, or recorded as failed."""
        return len(self.study.get_trials(deepcopy=False, states=FINISHED))

    def run(self, n_trials: int, executor: Executor, *, limit_s: float, plugin_modules: tuple[str, ...] = (),
            progress: TuneProgress | None = None) -> int:
        """Run candidates until ``n_trials`` have finished, first one an interrupted run left unfinished;
        return how many ran."""
        ran = 0
        while self.finished < n_trials:
            trial = self._next_trial()
            # the sampler is consulted when a parameter is drawn, so it is seeded here, by the trial's number
            seed = derive_seed(self.setup.seed, "candidate", trial.number)
            self.study.sampler = optuna.samplers.TPESampler(seed=seed)
            base = trial.user_attrs.get("base", False)
            drawn = self.setup.space.suggest(trial) if not base or self.setup.enqueued else {}
            params = {**self.setup.base, **drawn}
            trial.set_user_attr("params", params)
            try:
                self.component.parameters(params, self.setup.label(trial.number))
            except UserError as exc:
                trial.set_user_attr("refused", str(exc))
                self._tell(trial.number, self._refused_score(trial.number), progress)
            else:
                self._run(trial.number, params, executor, limit_s, plugin_modules, progress)
            ran += 1
        return ran

    def _next_trial(self) -> optuna.Trial:
        """The candidate an interrupted run left running (the parameters it had drawn are kept: drawing
        returns them), else a new one (the base first, as enqueued)."""
        stale = self.study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
        # Optuna has no public way to take up a running trial; its Trial is built from the trial's id
        return optuna.trial.Trial(self.study, stale[0]._trial_id) if stale else self.study.ask()

    def _run(self, number: int, params: Mapping[str, Any], executor: Executor, limit_s: float,
             plugin_modules: tuple[str, ...], progress: TuneProgress | None) -> None:
        """Run candidate ``number``'s missing trials (in the campaign of every candidate run so far, which the
        store then holds), score it and tell the study."""
        candidates = {c.number: c.params for c in self.candidates() if c.params and not c.refused}
        campaign = self.setup.campaign(self.registry, {**candidates, number: params})
        claim = Claim.of_campaign(campaign, self.registry)
        self.store.admit(claim, extend=True)
        self.store.set_owner(claim.owner)
        if progress:
            stored = self.store.keys()
            progress.started(self.setup.label(number), sum(t.key not in stored for t in campaign.trials))
        run_campaign(campaign, self.registry, self.store, executor, resume=True, limit_s=limit_s,
                     plugin_modules=plugin_modules, progress=progress.trial_stored if progress else None)
        self._tell(number, score(self.objective_trials(), self.setup.label(number), self.setup.objective.better),
                   progress)

    def _refused_score(self, number: int) -> float | None:
        """The score of a refused candidate: every trial of the campaign failed."""
        label = self.setup.label(number)
        failed = pd.DataFrame({"scenario": self.setup.trial_scenarios, "planner": label, "ok": False, "value": np.nan})
        trials = pd.concat([self.objective_trials(), failed], ignore_index=True)
        return score(trials, label, self.setup.objective.better)

    def _tell(self, number: int, value: float | None, progress: TuneProgress | None) -> None:
        if value is None:
            self.study.tell(number, state=TrialState.FAIL)
        else:
            self.study.tell(number, value)
        if progress:
            candidates = self.candidates()
            progress.finished(next(c for c in candidates if c.number == number), best_of(candidates, self.setup))

    def objective_trials(self) -> pd.DataFrame:
        """Every stored trial: ``scenario`` and ``planner`` labels, ``ok`` (it succeeded) and ``value`` (the
        objective's, NaN where not stored or undefined)."""
        frame = pd.read_sql_query(
            "SELECT t.cell, t.planner, t.outcome, m.value FROM trials t LEFT JOIN metrics m "
            "ON m.trial_id = t.id AND m.name = ? ORDER BY t.id", self.store.conn, params=(self.setup.objective.name,))
        return pd.DataFrame({"scenario": frame.cell.str.split("|").str[0], "planner": frame.planner,
                             "ok": frame.outcome == Outcome.SUCCEEDED.value, "value": frame.value.astype(float)})

    def candidates(self) -> list[Candidate]:
        """Every candidate of the study, by number, with its trials' counts."""
        trials = self.objective_trials()
        ran = trials.groupby("planner")["ok"].agg(["size", "sum"])
        out = []
        for t in self.study.get_trials(deepcopy=False):
            label = self.setup.label(t.number)
            size, ok = ran.loc[label] if label in ran.index else (0, 0)
            out.append(Candidate(t.number, label, t.user_attrs.get("params", {}), t.params,
                                 t.value if t.state == TrialState.COMPLETE else None, t.state in FINISHED,
                                 t.user_attrs.get("refused", ""), int(size), int(ok)))
        return out

    def best(self) -> Candidate | None:
        return best_of(self.candidates(), self.setup)

    def summary(self) -> TuneSummary:
        candidates = self.candidates()
        base = next((c for c in candidates if c.number == 0 and c.finished), None)
        importances, note = importances_of(self.study, self.setup.space)
        return TuneSummary(self.setup, self.out, tuple(candidates), best_of(candidates, self.setup), base,
                           importances, note)


def best_of(candidates: list[Candidate], setup: TuneSetup) -> Candidate | None:
    """The scored candidate with the best score (the first of equals), refused ones aside."""
    sign = 1.0 if setup.objective.better == "lower" else -1.0
    scored = [(sign * c.value, c.number, c) for c in candidates if c.value is not None and not c.refused]
    return min(scored, key=lambda s: s[:2])[2] if scored else None


def _open_study(setup: TuneSetup, registry: Registry, out: Path) -> optuna.Study:
    """The study in ``out``, created (the base enqueued as candidate 0) or loaded when its setup is this one."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = optuna.storages.RDBStorage(f"sqlite:///{(out / STUDY_DB).resolve()}")
    others = [n for n in optuna.get_all_study_names(storage) if n != setup.study_name]
    if others:
        raise UserError(f"{out / STUDY_DB} holds the tune {others[0]!r}, not {setup.study_name!r} (campaign/planner); "
                        "choose another --out")
    claim = setup.claim(registry)
    identity = setup.identity(claim)
    study = optuna.create_study(storage=storage, study_name=setup.study_name, direction=setup.direction,
                                load_if_exists=True)
    stored = study.user_attrs.get("setup")
    if stored is not None and claim.accepts(stored.get("campaign")):
        stored = {**stored, "campaign": identity["campaign"]}  # or the fingerprint with the defaults in it
    if stored is not None and stored != identity:
        changed = [k for k in identity if stored.get(k) != identity[k]]
        raise UserError(f"{out} holds a tune of {setup.study_name!r} with another {', '.join(changed)}; rerun it as "
                        "it was to resume it, or choose another --out")
    if study.user_attrs.get("setup") != identity:
        study.set_user_attr("setup", identity)
    if not study.trials:
        study.enqueue_trial(setup.enqueued, user_attrs={"base": True})
    return study


def importances_of(study: optuna.Study, space: Space) -> tuple[dict[str, float], str]:
    """Optuna's importance of each parameter (PED-ANOVA, over the scored candidates) and ``""``, or none
    and why."""
    if len(space.dimensions) < 2:
        return {}, "one parameter is tuned: there is nothing to weigh it against"
    drawn = sum(space.names[0] in t.params for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
    if drawn < 2:
        return {}, f"{drawn} candidate{'' if drawn == 1 else 's'} scored with drawn parameters, and importances need 2"
    with warnings.catch_warnings():  # the evaluator was experimental before Optuna 5
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        found = optuna.importance.get_param_importances(
            study, evaluator=optuna.importance.PedAnovaImportanceEvaluator(), params=space.names)
    return {k: float(v) for k, v in found.items()}, ""


def controller_yaml(plugin: str, params: Mapping[str, Any], comments: list[str]) -> str:
    """``params`` of the local planner ``plugin`` as nav2's controller_server file holds a controller's (its
    ``plugin`` is lpbench's name), behind ``comments``: a file that
    :func:`lpbench_core.params.read_param_file` (``lpbench trial --params``, ``params_file:``) reads back."""
    document = {"controller_server": {"ros__parameters": {
        "controller_plugins": [CONTROLLER], CONTROLLER: {"plugin": plugin, **nested(params)}}}}
    return "".join(f"# {line}\n" for line in comments) + yaml.safe_dump(document, sort_keys=False, allow_unicode=True)


def best_params_text(summary: TuneSummary, registry: Registry) -> str:
    """``best_params.yaml``: every parameter of the best candidate, in nav2's layout (:func:`controller_yaml`)."""
    setup, best = summary.setup, summary.best
    assert best is not None
    params = registry.get("local_planner", setup.plugin).parameters(best.params, best.label)
    base = f"; the base, candidate 0: {scored_text(summary.base.value, setup.objective)}" if (
        summary.base is not None and best.number != 0) else ""
    header = [
        f"lpbench tune: the best of {len(summary.candidates)} candidates of planner {setup.planner!r} in campaign "
        f"{setup.name!r}: candidate {best.number},",
        f"{setup.objective.name} {scored_text(best.value, setup.objective)} over {best.trials} trials "
        f"({best.succeeded} succeeded){base}.",
        f"Every parameter of lpbench's {setup.plugin!r}; FollowPath's plugin is lpbench's name for it.",
        f"Run it: lpbench trial --planner {setup.plugin} --params {BEST_PARAMS} --world ...",
    ]
    return controller_yaml(setup.plugin, params, header)


def write_best_params(summary: TuneSummary, registry: Registry) -> Path:
    path = summary.folder / BEST_PARAMS
    write_text_whole(path, best_params_text(summary, registry))
    return path


def paired_trials(summary: TuneSummary, numbers: tuple[int, int]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The stored trials (``Results.metrics_wide()``) of two candidates, each under the tuned planner's
    label so that :func:`lpbench_core.compare.compare` pairs them trial by trial."""
    with results.open(summary.folder) as stored:
        wide = stored.metrics_wide()
    a, b = (wide[wide.planner == summary.setup.label(n)].assign(planner=summary.setup.planner) for n in numbers)
    return a, b
