"""People as the recorder keeps them: one state per ground-truth sample, frozen into tracks, stored in the
real SQLite store and read back."""

from __future__ import annotations

import numpy as np

from lpbench_core import results
from lpbench_core.geometry import Pose2D, Twist
from lpbench_core.observation import GroundTruth
from lpbench_core.outcome import Outcome, TrialOutcome
from lpbench_core.people import CONTACT_RELEASE, PeopleState, touching
from lpbench_core.results import ResultsStore, TrialRecord
from lpbench_core.scenario import ComponentConfig, Scenario
from lpbench_core.trace import Trace, TraceRecorder

NAMES = ("walker_0", "walker_1")
RADIUS = np.array([0.25, 0.3])


def state(t: float) -> PeopleState:
    """Two people walking along x at 1.0 and -0.5 m/s; the first touches the robot from t = 0.5 s."""
    xy = np.array([[1.0 + t, 2.0], [5.0 - 0.5 * t, -1.0]])
    return PeopleState(NAMES, RADIUS, xy, np.array([[1.0, 0.0], [-0.5, 0.0]]),
                       np.array([max(0.0, 1.0 - 2 * t), 3.0 + t]), np.array([t >= 0.5, False]))


def recorded(times: list[float], with_people: bool = True) -> Trace:
    recorder = TraceRecorder()
    for t in times:
        recorder.sample(GroundTruth(t, Pose2D(0.1 * t, 0.0), Twist(0.1), np.zeros(3), np.zeros(3), 1.0, "",
                                    state(t) if with_people else None))
    return recorder.freeze(start=Pose2D(0, 0), goal=Pose2D(1, 0), outcome=TrialOutcome(Outcome.SUCCEEDED, ""),
                           t_goal_received=0.0, t_end=times[-1], wall_time_s=0.1)


TIMES = [k * 0.0125 for k in range(81)]  # 1 s at 80 Hz


def test_the_recorder_keeps_one_state_per_sample():
    people = recorded(TIMES).people
    assert people.names == NAMES and len(people) == 2
    np.testing.assert_array_equal(people.t, TIMES)
    assert people.xy.shape == (81, 2, 2) and people.velocity.shape == (81, 2, 2)
    assert people.distance.shape == (81, 2) and people.contact.shape == (81, 2)
    np.testing.assert_array_equal(people.xy[40], state(TIMES[40]).xy)
    assert people.contact[:, 0].sum() == 41 and not people.contact[:, 1].any()


def test_a_world_without_people_records_none():
    people = recorded(TIMES, with_people=False).people
    assert len(people) == 0 and people.xy.shape == (0, 0, 2)


def test_the_store_keeps_people_in_float32_and_contacts_exactly(tmp_path):
    trace = recorded(TIMES)
    scenario = Scenario(world="w", variant="static", local_planner=ComponentConfig("p"))
    with ResultsStore(tmp_path) as store:
        store.add(TrialRecord("k", "c", "cell", 0, scenario, trace, {}))
        store.add(TrialRecord("bare", "c", "cell", 1, scenario, recorded(TIMES, with_people=False), {}))
    with results.open(tmp_path) as stored:
        ids = stored.trials.index
        back, bare = stored.trace(int(ids[0]), views=False), stored.trace(int(ids[1]))
    assert back.people.names == NAMES
    for name in ("radius", "t", "contact"):
        np.testing.assert_array_equal(getattr(back.people, name), getattr(trace.people, name))
    for name in ("xy", "velocity", "distance"):
        np.testing.assert_allclose(getattr(back.people, name), getattr(trace.people, name), atol=1e-6)
    assert back.people.contact.dtype == bool
    assert len(bare.people) == 0 and "people" not in bare.meta


def test_a_contact_lasts_until_the_gap_opens_to_the_release_distance():
    gaps = [0.02, 0.0, 0.01, 0.03, CONTACT_RELEASE, 0.0, 0.2]
    flags, before = [], None
    for gap in gaps:
        before = touching(np.array([gap]), before)
        flags.append(bool(before[0]))
    # not yet touching, touching, still touching within the release distance, released, touching again
    assert flags == [False, True, True, True, False, True, False]
