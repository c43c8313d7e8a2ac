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
