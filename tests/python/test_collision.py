"""Collision queries on hand-built configurations of the two-arm workcell."""

import numpy as np
import pytest

import ikswitch
from ikswitch.workcell import translation

ZERO = np.zeros(6)
PARKED = translation(0.6, 0.0, 0.5)  # the object in free space


def kinds(hits):
    return {k for _, _, k in hits}


def test_upright_arms_are_free(cell):
    assert not cell.world.in_collision([ZERO, ZERO], object_pose=PARKED)
    d, a, b, kind = cell.world.distance([ZERO, ZERO], object_pose=PARKED)
    # forearm cylinder top (0.815 + 0.06 + 0.08) to flange disc bottom (1.020 - 0.010)
    assert d == pytest.approx(0.055, abs=1e-6) and kind == "self"


def test_arm_into_floor(cell):
    qs = [np.radians([0, 120, 0, 0, 0, 0]), ZERO]
    hits = cell.world.collisions(qs, object_pose=PARKED)
    assert kinds(hits) == {"arm-environment"}
    assert all(a.startswith("left/") for a, _, _ in hits)


def test_arms_into_each_other(cell):
    qs = [np.radians([90, 90, 0, 0, 0, 0]), np.radians([-90, 90, 0, 0, 0, 0])]
    assert "arm-arm" in kinds(cell.world.collisions(qs, object_pose=PARKED))
    assert cell.world.distance(qs, object_pose=PARKED)[0] < 0


def test_object_against_arm_and_support(cell):
    on_arm = translation(0.0, -0.536, 0.5)
    assert "arm-object" in kinds(cell.world.collisions([ZERO, ZERO], object_pose=on_arm))
    in_table = translation(0.5, 0.0, 0.0)
    assert kinds(cell.world.collisions([ZERO, ZERO], object_pose=in_table)) == {"object-environment"}
    assert not cell.world.in_collision([ZERO, ZERO], object_pose=in_table, object_environment=False)


def test_grasp_contact_is_allowed_only_while_holding(cell):
    q = np.radians([10, 40, 60, 0, 80, 0])
    obj = cell.arms[0].fk(q) @ translation(0.0, 0.03, 0.0)  # bar A between the open fingers, 30 mm off centre: touching one
    assert not cell.world.in_collision([q, ZERO], object_pose=obj, holding=[True, False])
    hits = cell.world.collisions([q, ZERO], object_pose=obj, holding=[False, False])
    assert hits and all("finger" in a for a, _, _ in hits)


def test_distance_is_consistent_with_the_boolean_check(cell, rng):
    for _ in range(200):
        qs = [rng.uniform(a.lower, a.upper) for a in cell.arms]
        hit = cell.world.in_collision(qs, object_pose=PARKED)
        d = cell.world.distance(qs, object_pose=PARKED)[0]
        assert (d <= 1e-6) if hit else (d > -1e-6)


def test_world_without_object():
    cell = ikswitch.Workcell()
    assert not cell.world.has_object
    assert not cell.world.in_collision([ZERO, ZERO])
    with pytest.raises(ValueError, match="no object"):
        cell.world.in_collision([ZERO, ZERO], object_pose=PARKED)


def test_self_clearance_keeps_the_links_of_one_arm_apart():
    """Two links of one arm collide once closer than self_clearance (the planner's
    margin; 0: in contact only): against the closest self pair's distance from a world
    that checks contact only, over random UR5 configurations."""
    from ikswitch import tasks
    arm = tasks.load("ur5_bar").make_arms()[0]
    contact = ikswitch.CollisionWorld([arm])
    s = 0.02
    kept = ikswitch.CollisionWorld([arm], self_clearance=s)
    rng = np.random.default_rng(5)
    near = 0
    for _ in range(300):
        q = rng.uniform(np.maximum(arm.lower, -np.pi), np.minimum(arm.upper, np.pi))
        d, a, b, kind = contact.distance([q])
        assert kind in ("self", "none") or d > 0
        if abs(d - s) < 1e-4:
            continue  # too near the threshold to tell
        assert kept.in_collision([q]) == (d < s), (d, a, b)
        assert contact.in_collision([q]) == (d <= 0)
        near += 0 < d < s
    assert near > 5  # configurations with two links between contact and s apart
    with pytest.raises(ValueError, match="self_clearance"):
        ikswitch.CollisionWorld([arm], self_clearance=-1.0)
