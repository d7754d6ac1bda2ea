"""Every input is checked before anything runs: types are not coerced, unknown keys are refused with
"did you mean", values are in range, files are UTF-8 YAML of sane size, labels cannot merge rows, and
world files hold finite numbers and tasks with room for the robot. Each mistake is one line."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from lpbench_core.campaign import parse_campaign, schema_table
from lpbench_core.errors import UserError
from lpbench_core.geometry import Footprint
from lpbench_core.registry import Registry
from lpbench_core.worlds import check_task_room, parse_world

from .fakes import FAKE

ROOT = Path(__file__).resolve().parents[2]
BASE = {"scenarios": [{"world": "line"}], "planners": {"g": {"plugin": "gotogoal"}}, "simulator": "kinematic",
        "global_planner": "straight"}


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.load([FAKE], autoload=False)


def refused(registry: Registry, change: dict, **options) -> str:
    with pytest.raises(UserError) as caught:
        parse_campaign({**BASE, **change}, registry, **options)
    message = str(caught.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(("change", "words"), [
    ({"trials": 1.5}, "campaign: trials: must be a whole number >= 1, got 1.5"),
    ({"trials": True}, "campaign: trials: must be a whole number >= 1, got True"),
    ({"base_seed": 1.5}, "campaign: base_seed: must be a whole number >= 0, got 1.5"),
    ({"trials": "3"}, "campaign: trials: must be a whole number >= 1, got '3'"),
    ({"settings": {"timeout": "60"}}, "campaign: settings.timeout: must be a number > 0, got '60'"),
    ({"settings": {"max_replans": 2.0}}, "campaign: settings.max_replans: must be a whole number >= 0, got 2.0"),
    ({"planners": {"g": {"plugin": "gotogoal", "params": {"speed": True}}}}, "'speed' must be float, got True"),
])
def test_types_are_checked_not_coerced(registry, change, words):
    assert words in refused(registry, change)


@pytest.mark.parametrize(("change", "words"), [
    ({"settings": 5}, "campaign: settings: must be a mapping of run settings, got 5"),
    ({"planners": {"g": {"plugin": "gotogoal", "params": [1, 2]}}}, "campaign: planners.g.params: must be a mapping"),
    ({"scenarios": [{"world": "line", "variant": ["static"]}]}, "campaign: scenarios[0].variant: must be text, got ['static']"),
    ({"scenarios": {"world": "line"}}, "campaign: scenarios: must be a list of 1+"),
    ({"planners": ["gotogoal"]}, "campaign: planners: must be a mapping of labels to local planners"),
    ({"metrics": "travelled_x"}, "campaign: metrics: must be a list of (text), got 'travelled_x'"),
    ({"grid": {"g": [1, 2]}}, "campaign: grid.g: must be a mapping"),
])
def test_a_scalar_where_a_mapping_or_list_belongs_is_one_line(registry, change, words):
    assert words in refused(registry, change)


@pytest.mark.parametrize(("change", "words"), [
    ({"scenarios": [{"world": "line", "varient": "static"}]},
     "campaign: scenarios[0]: unknown key 'varient'; did you mean 'variant'?"),
    ({"grid": {"gg": {"speed": [0.5, 1.0]}}}, "campaign: grid: unknown planner label 'gg'; did you mean 'g'?"),
    ({"planners": {"g": {"plugin": "gotogoal", "param": {}}}}, "campaign: planners.g: unknown key 'param'; did you mean 'params' or 'params_file'?"),
    ({"setting": {}}, "campaign: unknown key 'setting'; did you mean 'settings'?"),
    ({"settings": {"time_out": 3}}, "campaign: settings: unknown key 'time_out'; did you mean 'timeout'?"),
])
def test_unknown_keys_are_refused_everywhere_with_did_you_mean(registry, change, words):
    assert words in refused(registry, change)


@pytest.mark.parametrize(("change", "words"), [
    ({"settings": {"xy_goal_tolerance": -1}}, "campaign: settings.xy_goal_tolerance: must be a number > 0, got -1"),
    ({"settings": {"max_replans": -5}}, "campaign: settings.max_replans: must be a whole number >= 0, got -5"),
    ({"settings": {"timeout": math.inf}}, "campaign: settings.timeout: must be a finite number, got inf"),
    ({"settings": {"recoveries": ["spin", "dance"]}}, "campaign: settings.recoveries[1]: unknown value 'dance'"),
    ({"planners": {"g": {"plugin": "gotogoal", "params": {"speed": math.nan}}}}, "'speed' must be a finite number"),
    ({"payload_mass": -2}, "campaign: payload_mass: must be a number >= 0, got -2"),
])
def test_values_are_checked_where_the_campaign_is_read(registry, change, words):
    assert words in refused(registry, change)


@pytest.mark.parametrize(("change", "words"), [
    ({"scenarios": [{"world": "line", "label": "A|B"}]}, "campaign: scenarios[0].label: 'A|B' must be non-empty text without '|'"),
    ({"planners": {"g#2": "gotogoal"}}, "campaign: planners key: 'g#2' must be non-empty text without '#'"),
    ({"scenarios": [{"world": "line", "label": " "}]}, "must be non-empty text"),
])
def test_labels_cannot_hold_the_stores_separators(registry, change, words):
    assert words in refused(registry, change)


def test_a_campaign_of_more_trials_than_the_cap_is_refused_before_it_is_built(registry):
    huge = {"trials": 10**9, "grid": {"g": {"speed": [0.5, 1.0]}}}
    assert refused(registry, huge) == ("campaign: expands to 2000000000 trials, more than the 100000 allowed "
                                       "(lpbench run --max-trials N allows more)")
    assert "more than the 3 allowed" in refused(registry, {"trials": 2, "grid": {"g": {"speed": [0.5, 1.0]}}},
                                                max_trials=3)
    assert len(parse_campaign({**BASE, "trials": 3}, registry, max_trials=3).trials) == 3


WORLD = {"name": "w", "bounds": [0, 0, 10, 6], "obstacles": [{"id": "wall", "center": [5, 3], "size": [0.2, 2]}],
         "tasks": [{"name": "main", "start": [1, 1, 0], "goal": [9, 5, 0]}]}


@pytest.mark.parametrize(("change", "words"), [
    ({"obstacles": [{"id": "wall", "center": [math.nan, 3], "size": [0.2, 2]}]},
     "w: obstacles[0].center[0]: must be a finite number, got nan"),
    ({"obstacles": [{"id": "wall", "center": [5, 3], "size": [0.2, math.inf]}]}, "w: obstacles[0].size[1]: must be a finite"),
    ({"bounds": [0, 0, 10]}, "w: bounds: must be a list of 4 (a number), got 3 items"),
    ({"bounds": [10, 0, 0, 6]}, "w: bounds: must be [x_min, y_min, x_max, y_max] with min < max"),
    ({"tasks": [{"name": "main", "start": [1, 1, 0], "goal": [12, 5, 0]}]},
     "w: tasks[0].goal: (12, 5) lies outside the bounds"),
    ({"obstacles": [{"id": "wall", "centre": [5, 3], "size": [0.2, 2]}]},
     "w: obstacles[0]: unknown key 'centre'; did you mean 'center'?"),
    ({"obstacles": [{"id": "post", "shape": "cylinder", "center": [5, 3]}]}, "w: obstacles[0]: a cylinder needs 'radius'"),
    ({"variants": {"v": {"add": [{"id": "x", "center": [2, 2], "size": [1, 1]}], "remov": []}}},
     "w: variants.v: unknown key 'remov'; did you mean 'remove'?"),
])
def test_world_files_hold_finite_numbers_in_their_bounds(change, words):
    with pytest.raises(UserError, match=None) as caught:
        parse_world({**WORLD, **change})
    assert words in str(caught.value)


def test_a_task_without_room_for_the_footprint_is_refused_before_it_runs():
    footprint = Footprint.rectangle(0.9, 0.586)
    crowded = parse_world({**WORLD, "variants": {"v": {"add": [{"id": "crate", "center": [1.3, 1.2], "size": [0.3, 0.3]}]}}})
    check_task_room(crowded, "static", None, footprint, "x")  # the crate is only in the variant
    with pytest.raises(UserError, match=r"x: task 'main' of world 'w' \(v\): the robot has no room at its start "
                                        r"\(1, 1\): 'crate' overlaps its footprint"):
        check_task_room(crowded, "v", None, footprint, "x")
    inside = parse_world({**WORLD, "obstacles": [{"id": "pin", "center": [9.0, 5.0], "size": [0.05, 0.05]}]})
    with pytest.raises(UserError, match="at its goal"):  # wholly under the footprint, touching no edge
        check_task_room(inside, "static", None, footprint, "x")


def lpbench(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "lpbench_core", *args], capture_output=True, text=True, cwd=cwd)


def assert_one_line_exit_2(proc: subprocess.CompletedProcess[str], words: str) -> None:
    lines = [line for line in proc.stderr.splitlines() if not line.startswith("lpbench: warning:")]
    assert proc.returncode == 2, proc.stderr
    assert len(lines) <= 2 and "Traceback" not in proc.stderr, proc.stderr
    assert words in proc.stderr, proc.stderr


@pytest.mark.parametrize(("text", "words"), [
    ("name: caf\xe9\n".encode("latin-1"), "not UTF-8 text (byte 9 is 0xe9)"),
    (b"a: &a [x, x, x, x, x, x, x, x, x, x]\n" + b"".join(
        f"{c}: &{c} [{', '.join(['*' + p] * 10)}]\n".encode() for p, c in zip("abcdef", "bcdefg")),
     "expands to more than 1000000 values"),
    (b"a: &a [*a]\n", "the document refers to itself"),
    (yaml.safe_dump({**BASE, "scenarios": [{"world": "playground", "label": "x|y"}], "planners": {"d": "dwb"}}).encode(),
     "must be non-empty text without '|'"),
])
def test_bad_campaign_files_end_in_one_line_and_store_nothing(tmp_path, text, words):
    (tmp_path / "c.yaml").write_bytes(text)
    proc = lpbench("run", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "out"))
    assert_one_line_exit_2(proc, words)
    assert not (tmp_path / "out").exists()


def test_bad_values_on_the_command_line_end_in_one_line(tmp_path):
    for value in (".nan", ".inf", "-.inf"):
        proc = lpbench("trial", "--world", "warehouse", "--set", f"max_vel_x={value}")
        assert_one_line_exit_2(proc, "parameter 'max_vel_x' must be a finite number")
    (tmp_path / "p.yaml").write_bytes("FollowPath:\n  max_vel_x: 0.5 # \xb5\n".encode("latin-1"))
    assert_one_line_exit_2(lpbench("trial", "--world", "warehouse", "--params", str(tmp_path / "p.yaml")), "not UTF-8")


def test_the_docs_state_the_campaign_schema_as_the_code_checks_it():
    assert schema_table() in (ROOT / "docs" / "campaigns.md").read_text()


@pytest.mark.parametrize(("planners", "words"), [
    ({"d": {"plugin": "dwb", "params": {"acc_lim_x": -1.0}}},
     "planner 'd': dwb: acc_lim_x must be >= 0 and decel_lim_x <= 0"),
    ({"t": {"plugin": "teb", "params": {"dt_ref": -0.3}}}, "planner 't': teb: dt_ref must be positive"),
    ({"d": {"plugin": "dwb", "params": {"critics": ["PathAlign", "PathAlgin"]}}}, "unknown dwb critic 'PathAlgin'"),
])
def test_each_components_own_rules_are_checked_where_the_campaign_is_read(planners, words):
    spec = {"scenarios": [{"world": "warehouse"}], "planners": planners}
    with pytest.raises(UserError, match=None) as caught:
        parse_campaign(spec, Registry.load())
    assert words in str(caught.value)
