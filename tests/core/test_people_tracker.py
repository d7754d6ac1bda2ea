"""The people tracker: it reports whom the scan returns fall on, with seeded errors, and coasts a person
it has lost for a second at their last tracked velocity."""

from __future__ import annotations

import numpy as np
import pytest

from lpbench_core.people import TRACK_GATE, TRACK_MEMORY, PeopleState, PeopleTracker, TrackedPeople

RADIUS = 0.25


def people(xy, velocity=None) -> PeopleState:
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    velocity = np.zeros_like(xy) if velocity is None else np.asarray(velocity, dtype=float).reshape(-1, 2)
    p = len(xy)
    return PeopleState(tuple(f"p_{i}" for i in range(p)), np.full(p, RADIUS), xy, velocity, np.full(p, 5.0),
                       np.zeros(p, dtype=bool))


def outline(centre, count: int, offset: float = 0.0) -> np.ndarray:
    """``count`` returns on the side of a person's disc facing the origin, ``offset`` m outside its edge."""
    centre = np.asarray(centre, dtype=float)
    facing = np.arctan2(-centre[1], -centre[0])
    angles = facing + np.linspace(-0.5, 0.5, count)
    return centre + (RADIUS + offset) * np.column_stack([np.cos(angles), np.sin(angles)])


def exact(seed: int = 0) -> PeopleTracker:
    return PeopleTracker(seed, noise_xy=0.0, noise_v=0.0)


def test_a_person_is_tracked_from_three_returns_on_their_disc():
    state = people([[3.0, 0.0], [0.0, 4.0]])
    tracker = exact()
    seen = tracker.track(state, 0.0, np.vstack([outline([3.0, 0.0], 3), outline([0.0, 4.0], 2)]))
    assert seen.names == ("p_0",)
    np.testing.assert_array_equal(seen.xy, [[3.0, 0.0]])
    np.testing.assert_array_equal(seen.radius, [RADIUS])


@pytest.mark.parametrize(("offset", "tracked"), [(0.0, True), (TRACK_GATE - 0.01, True), (TRACK_GATE + 0.01, False)])
def test_returns_count_within_the_gate_beyond_the_radius(offset: float, tracked: bool):
    seen = exact().track(people([[3.0, 1.0]]), 0.0, outline([3.0, 1.0], 5, offset))
    assert (seen.names == ("p_0",)) is tracked


def test_nobody_is_tracked_without_returns_on_them():
    seen = exact().track(people([[3.0, 0.0], [5.0, 5.0]]), 0.0, np.empty((0, 2)))
    assert seen.names == () and seen.xy.shape == (0, 2) and seen.velocity.shape == (0, 2) and seen.radius.shape == (0,)


def test_a_lost_person_coasts_at_their_last_velocity_for_the_memory_then_is_dropped():
    tracker = exact()
    start, velocity = np.array([3.0, 0.0]), np.array([0.5, 1.0])
    tracker.track(people([start], [velocity]), 0.0, outline(start, 6))
    walked_on = people([[9.0, 9.0]], [[0.0, 0.0]])  # where and how they truly walk no longer matters
    for t in (0.5, TRACK_MEMORY):
        held = tracker.track(walked_on, t, np.empty((0, 2)))
        assert held.names == ("p_0",)
        np.testing.assert_allclose(held.xy, [start + t * velocity])
        np.testing.assert_array_equal(held.velocity, [velocity])
    assert tracker.track(walked_on, TRACK_MEMORY + 0.05, np.empty((0, 2))).names == ()


def test_a_person_seen_again_is_reported_where_they_are():
    tracker = exact()
    tracker.track(people([[3.0, 0.0]], [[1.0, 0.0]]), 0.0, outline([3.0, 0.0], 4))
    tracker.track(people([[3.5, 0.0]]), 0.5, np.empty((0, 2)))
    again = tracker.track(people([[2.0, 2.0]], [[0.0, -1.0]]), 0.6, outline([2.0, 2.0], 4))
    np.testing.assert_array_equal(again.xy, [[2.0, 2.0]])
    np.testing.assert_array_equal(again.velocity, [[0.0, -1.0]])


def test_the_errors_of_a_seen_person_do_not_depend_on_whom_else_the_scans_see():
    """The tracker draws every person's errors at every call, so a trial's stream does not hinge on who
    is hidden; the errors have the set standard deviations."""
    state = people([[3.0, 0.0], [0.0, 4.0]], [[0.3, 0.0], [0.0, -0.3]])
    both = np.vstack([outline([3.0, 0.0], 4), outline([0.0, 4.0], 4)])
    one = outline([3.0, 0.0], 4)
    a, b = PeopleTracker(7, 0.05, 0.1), PeopleTracker(7, 0.05, 0.1)
    errors = []
    for k in range(400):
        seen_both: TrackedPeople = a.track(state, 0.05 * k, both)
        seen_one = b.track(state, 0.05 * k, one if k % 2 else both)
        np.testing.assert_array_equal(seen_one.xy[0], seen_both.xy[0])
        np.testing.assert_array_equal(seen_one.velocity[0], seen_both.velocity[0])
        errors.append(np.concatenate([seen_both.xy[0] - state.xy[0], seen_both.velocity[0] - state.velocity[0]]))
    std = np.std(errors, axis=0)
    np.testing.assert_allclose(std, [0.05, 0.05, 0.1, 0.1], rtol=0.15)
