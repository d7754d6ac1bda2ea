"""Generated worlds on the command line: ``lpbench worlds generate`` writes them, ``--worlds DIR`` offers
them to ``worlds``, ``trial`` and ``run`` (whose worker processes load the folder too)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lpbench_core import results
from lpbench_core.generate import NAMES

from .test_cli_errors import error_lines, lpbench


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("worlds")
    proc = lpbench("worlds", "generate", "barn", "--count", "5", "--seed", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [str(out / f"barn_{k:04d}.yaml") for k in range(5)]
    return out


def test_the_same_seed_writes_the_same_files(generated: Path, tmp_path: Path):
    assert lpbench("worlds", "generate", "barn", "--count", "5", "--seed", "1", "--out", str(tmp_path)).returncode == 0
    for path in generated.iterdir():
        assert (tmp_path / path.name).read_bytes() == path.read_bytes(), path.name


def test_worlds_lists_them_with_their_difficulty(generated: Path):
    proc = lpbench("worlds", "--worlds", str(generated), "--json")
    assert proc.returncode == 0, proc.stderr
    listed = {w["name"]: w for w in json.loads(proc.stdout)}
    assert {"office", "playground", "warehouse"} | {f"barn_{k:04d}" for k in range(5)} == set(listed)
    for k in range(5):
        difficulty = listed[f"barn_{k:04d}"]["difficulty"]
        assert set(difficulty) >= set(NAMES) | {"route_length"} and all(v >= 0 for v in difficulty.values())
    assert "difficulty" not in listed["office"]


def test_a_trial_runs_in_a_generated_world(generated: Path):
    proc = lpbench("trial", "--worlds", str(generated), "--world", "barn_0000", "--planner", "dwb", "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["outcome"] == "succeeded"


def test_campaign_workers_load_the_folder(generated: Path, tmp_path: Path):
    campaign = tmp_path / "barn.yaml"
    # 5 s of sim time each: the workers must load the folder's worlds, not reach their goals
    campaign.write_text("name: two-barns\ntrials: 1\nscenarios:\n  - {world: barn_0000}\n  - {world: barn_0002}\n"
                        "planners:\n  dwb: {plugin: dwb}\nsettings:\n  timeout: 5\n")
    proc = lpbench("run", str(campaign), "--worlds", str(generated), "--out", str(tmp_path / "out"), "--workers", "2",
                   "--no-report")
    assert proc.returncode == 0, proc.stderr
    with results.open(tmp_path / "out") as stored:
        assert sorted(stored.trials["world"]) == ["barn_0000", "barn_0002"]
        assert set(stored.trials["outcome"]) <= {"succeeded", "collision", "planner_failed", "stuck", "timeout"}
        kept = {row.world: json.loads(row.meta)["difficulty"] for row in stored.trials.itertuples()}
    # each trial keeps the measures its world carried, so regenerating the folder cannot change its report
    from lpbench_core.generate import read_index

    assert kept == {r["name"]: r["difficulty"] for r in read_index(generated) if r["name"] in kept}


@pytest.mark.parametrize(("args", "expected"), [
    (["worlds", "--worlds", "/nonexistent/folder"], "--worlds /nonexistent/folder: no such folder"),
    (["worlds", "generate", "maze", "--count", "1", "--out", "x"], "unknown world kind 'maze'"),
    (["trial", "--worlds", "/nonexistent/folder", "--world", "barn_0000"], "no such folder"),
])
def test_bad_input_is_one_line(args: list[str], expected: str, tmp_path: Path):
    proc = lpbench(*args, cwd=tmp_path)
    assert proc.returncode == 2
    lines = error_lines(proc)
    assert len(lines) == 1 and expected in lines[0], proc.stderr


CAMPAIGNS = Path(__file__).resolve().parents[2] / "campaigns"


def test_a_campaign_picks_worlds_of_its_folder_by_pattern_and_difficulty(tmp_path: Path):
    from lpbench_core.campaign import campaign_world_folders, load_campaign
    from lpbench_core.generate import read_index
    from lpbench_core.worker import registry_for

    rows = {r["name"]: r["difficulty"] for r in read_index(CAMPAIGNS / "barn_worlds")}
    easy = sorted(n for n, d in rows.items() if d["tortuosity"] <= 1.05)
    assert 0 < len(easy) < len(rows)
    campaign = tmp_path / "easy.yaml"
    campaign.write_text(f"name: easy\nworlds: [{CAMPAIGNS / 'barn_worlds'}]\nscenarios:\n"
                        "  - {label: easy, world: 'barn_*', difficulty: {tortuosity: [1.0, 1.05]}}\n"
                        "planners: {dwb: dwb}\n")
    folders = campaign_world_folders(campaign)
    spec = load_campaign(campaign, registry_for((), folders))
    assert sorted(t.scenario.world for t in spec.trials) == easy
    assert {t.scenario_label for t in spec.trials} == {f"easy:{n}/static" for n in easy}
    whole = load_campaign(CAMPAIGNS / "barn.yaml", registry_for((), campaign_world_folders(CAMPAIGNS / "barn.yaml")))
    assert len(whole.trials) == 50 * 2 * 2


@pytest.mark.slow
def test_the_barn_campaign_runs_end_to_end_on_two_of_its_worlds(tmp_path: Path):
    text = (CAMPAIGNS / "barn.yaml").read_text()
    text = text.replace("worlds: [barn_worlds]", f"worlds: [{CAMPAIGNS / 'barn_worlds'}]")
    text = text.replace('world: "barn_*"', 'world: "barn_000[0-1]"').replace("trials: 2", "trials: 1")
    campaign = tmp_path / "barn.yaml"
    campaign.write_text(text)
    proc = lpbench("run", str(campaign), "--out", str(tmp_path / "out"), "--workers", "2")
    assert proc.returncode == 0, proc.stderr
    with results.open(tmp_path / "out") as stored:
        wide = stored.metrics_wide()
    assert sorted(wide["world"]) == ["barn_0000", "barn_0000", "barn_0001", "barn_0001"]
    assert wide["barn_score"].notna().all() and (tmp_path / "out" / "report.html").is_file()


def test_import_barn_writes_worlds_a_trial_can_be_listed_with(tmp_path: Path):
    import numpy as np

    grid = np.zeros((30, 30), dtype=np.uint8)
    grid[0, :] = grid[-1, :] = 1  # BARN's side walls
    grid[:, 12:15] = 1
    grid[20:26, 12:15] = 0  # a gap in the barrier
    np.save(tmp_path / "grid_3.npy", grid)
    proc = lpbench("worlds", "import-barn", str(tmp_path / "grid_3.npy"), "--out", str(tmp_path / "w"))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [str(tmp_path / "w" / "barn_import_grid_3.yaml")]
    listed = json.loads(lpbench("worlds", "--worlds", str(tmp_path / "w"), "--json").stdout)
    assert "barn_import_grid_3" in {w["name"] for w in listed}
    closed = grid.copy()
    closed[20:26, 12:15] = 1
    np.save(tmp_path / "closed.npy", closed)
    refused = lpbench("worlds", "import-barn", str(tmp_path / "closed.npy"), "--out", str(tmp_path / "w2"))
    assert refused.returncode == 2 and "no route" in refused.stderr and "Traceback" not in refused.stderr
