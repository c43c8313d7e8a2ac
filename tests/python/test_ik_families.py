"""Kinematics of arms from other robot descriptions: FK against PyBullet's own
FK of the original files, all-solutions IK re-checked by FK, the 7-DOF
redundancy parameter (Python and task files) and its bad input.

The arms are read from their own URDF files, meshes and all, as PyBullet
loads them.
"""

from __future__ import annotations

import os
import sysconfig

import numpy as np
import pytest

import ikswitch
from ikswitch.tasks import ArmSpec
from ikswitch.tasks.task import FieldError

pybullet = pytest.importorskip("pybullet")
pybullet_data = pytest.importorskip("pybullet_data")

ERD = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share", "example-robot-data", "robots")
PYBULLET = pybullet_data.getDataPath()

# name: (original file, base link, tip link)
MODELS = {
    "ur5": (os.path.join(ERD, "ur_description", "urdf", "ur5_robot.urdf"), "base_link", "tool0"),
    "ur10": (os.path.join(ERD, "ur_description", "urdf", "ur10_robot.urdf"), "base_link", "tool0"),
    "panda": (os.path.join(PYBULLET, "franka_panda", "panda.urdf"), "panda_link0", "panda_grasptarget"),
    "iiwa": (os.path.join(PYBULLET, "kuka_iiwa", "model.urdf"), "lbr_iiwa_link_0", "lbr_iiwa_link_7"),
}


@pytest.fixture(scope="module")
def models():
    for name, (path, _, _) in MODELS.items():
        if not os.path.isfile(path):
            pytest.skip(f"{name}: its description package is not installed ({path})")
    return MODELS


def make_arm(models, name, **kw):
    path, base, tip = models[name]
    return ikswitch.Arm(path, base, tip, **kw)


def random_q(arm, rng, margin=0.0):
    lo = np.where(np.isfinite(arm.lower), arm.lower, -np.pi) + margin
    hi = np.where(np.isfinite(arm.upper), arm.upper, np.pi) - margin
    return rng.uniform(lo, hi)


def rotation_angle(A, B):
    return float(2 * np.arcsin(min(1.0, np.linalg.norm(A - B) / (2 * np.sqrt(2)))))


def check_solutions(arm, T, sols):
    assert sols.ndim == 2 and sols.shape[1] == arm.dof
    for s in sols:
        F = arm.fk(s)
        assert np.linalg.norm(F[:3, 3] - T[:3, 3]) < 1e-9
        assert rotation_angle(F[:3, :3], T[:3, :3]) < 1e-9
        assert np.all(s >= arm.lower) and np.all(s <= arm.upper)


# ---------------------------------------------------------------------------
# FK against PyBullet
# ---------------------------------------------------------------------------

def _pose(pos, orn):
    T = np.eye(4)
    T[:3, :3] = np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
    T[:3, 3] = pos
    return T


@pytest.mark.parametrize("name", ["ur5", "panda", "iiwa"])
def test_fk_matches_pybullet(models, name, rng):
    path, base, tip = MODELS[name]
    arm = make_arm(models, name)
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(path, useFixedBase=True, physicsClientId=client)
        index = {}
        for j in range(pybullet.getNumJoints(body, physicsClientId=client)):
            info = pybullet.getJointInfo(body, j, physicsClientId=client)
            index[info[1].decode()] = j          # joint name -> index
            index["link:" + info[12].decode()] = j  # child link name -> index

        def link_pose(link):
            if "link:" + link not in index:      # the root: loaded at the origin
                return np.eye(4)
            s = pybullet.getLinkState(body, index["link:" + link], computeForwardKinematics=True,
                                      physicsClientId=client)
            return _pose(s[4], s[5])              # the URDF link frame

        worst_p = worst_r = 0.0
        for _ in range(100):
            q = random_q(arm, rng)
            for name_j, v in zip(arm.joint_names, q):
                pybullet.resetJointState(body, index[name_j], float(v), physicsClientId=client)
            expected = np.linalg.inv(link_pose(base)) @ link_pose(tip)
            T = arm.fk(q)
            worst_p = max(worst_p, float(np.linalg.norm(T[:3, 3] - expected[:3, 3])))
            worst_r = max(worst_r, rotation_angle(T[:3, :3], expected[:3, :3]))
        assert worst_p < 1e-6, f"{name}: FK differs from PyBullet's by {worst_p:.2e} m"
        assert worst_r < 1e-6, f"{name}: FK differs from PyBullet's by {worst_r:.2e} rad"
    finally:
        pybullet.disconnect(client)


# ---------------------------------------------------------------------------
# IK
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ur5", "ur10"])
def test_ur_ik_is_analytic_and_complete(models, name, rng):
    arm = make_arm(models, name)
    assert arm.has_analytic_ik, arm.analytic_ik_reason
    assert "three parallel axes" in arm.ik_method
    for _ in range(200):
        q = random_q(arm, rng)
        T = arm.fk(q)
        sols = arm.ik(T)
        check_solutions(arm, T, sols)
        assert np.abs(sols - q).max(axis=1).min() < 1e-7


def test_ur_analytic_agrees_with_numeric(models, rng):
    arm = make_arm(models, "ur5")
    for k in range(4):
        q = random_q(arm, rng, 0.05)
        T = arm.fk(q)
        analytic = arm.ik_analytic(T)
        numeric = arm.ik_numeric(T, restarts=64, seed=k + 1)
        check_solutions(arm, T, numeric)
        assert len(numeric) > 0
        for s in numeric:
            assert np.abs(analytic - s).max(axis=1).min() < 1e-6


@pytest.mark.parametrize("name, joint", [("panda", "panda_joint7"), ("iiwa", "lbr_iiwa_joint_3")])
def test_seven_dof_default_redundancy(models, name, joint, rng):
    arm = make_arm(models, name)
    assert arm.dof == 7 and arm.has_analytic_ik, arm.analytic_ik_reason
    r = arm.redundancy
    assert r["joint"] == joint and r["samples"] == 8 and len(r["values"]) == 8
    j = arm.redundancy_joint
    assert arm.joint_names[j] == joint
    lo, hi = arm.lower[j], arm.upper[j]
    np.testing.assert_allclose(r["values"], lo + (np.arange(8) + 0.5) * (hi - lo) / 8, atol=1e-12)
    for _ in range(50):
        q = random_q(arm, rng)
        q[j] = r["values"][rng.integers(8)]
        T = arm.fk(q)
        sols = arm.ik(T)
        check_solutions(arm, T, sols)
        assert np.isin(sols[:, j], r["values"]).all()
        # distinct solutions, the original among them (or within the conditioning near a singularity)
        d = np.abs(sols[:, None, :] - sols[None, :, :]).max(axis=2) + np.eye(len(sols))
        assert d.min() > 1e-6
        assert np.abs(sols - q).max(axis=1).min() < 1e-4
        at = arm.ik_at(T, q[j])
        check_solutions(arm, T, at)
        assert (at[:, j] == q[j]).all()


def test_redundancy_is_a_keyword_option(models):
    path, base, tip = models["panda"]
    arm = ikswitch.Arm(path, base, tip, redundancy={"joint": "panda_joint7", "samples": 3})
    assert arm.redundancy["samples"] == 3 and len(arm.redundancy["values"]) == 3
    arm2 = ikswitch.Arm(path, base, tip, redundancy={"values": [-1.0, 0.5]})
    assert arm2.redundancy == {"joint": "panda_joint7", "samples": None, "values": [-1.0, 0.5]}
    assert arm.with_redundancy(None).redundancy["samples"] == 8
    with pytest.raises(TypeError):
        ikswitch.Arm(path, base, tip, None, None, None, {"samples": 3})  # keyword only
    # 6-joint arms have no redundancy
    assert make_arm(models, "ur5").redundancy is None


@pytest.mark.parametrize("redundancy, message", [
    ({"samples": 0}, "samples"),
    ({"samples": 2, "values": [0.0]}, "not both"),
    ({"values": [0.1, float("nan")]}, "not finite"),
    ({"values": [9.0]}, "outside the limits"),
    ({"values": []}, "non-empty"),
    ({"joint": "elbow"}, "'elbow' is not a joint"),
    ({"samples": 2.5}, "integer"),
    ({"grid": 4}, "unknown key 'grid'"),
    ("panda_joint7", "must be a dict"),
])
def test_bad_redundancy(models, redundancy, message):
    with pytest.raises(ikswitch.InvalidInputError, match=message):
        make_arm(models, "panda", redundancy=redundancy)


def test_redundancy_of_a_six_joint_arm_is_an_error(models):
    with pytest.raises(ikswitch.InvalidInputError, match="7 joints"):
        make_arm(models, "ur5", redundancy={"samples": 4})


def test_bad_ik_input(models):
    panda = make_arm(models, "panda")
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(ikswitch.InvalidInputError):
        panda.ik(T)
    with pytest.raises(ikswitch.InvalidInputError, match="outside the limits"):
        panda.ik_at(np.eye(4), 7.0)
    with pytest.raises(ikswitch.InvalidInputError, match="7"):
        make_arm(models, "ur5").ik_at(np.eye(4), 0.0)


def test_task_file_arm_entry_sets_the_redundancy(models):
    path, base, tip = models["iiwa"]
    spec = ArmSpec.from_dict({"name": "a", "urdf": path, "base_link": base, "tip_link": tip,
                              "redundancy": {"joint": "lbr_iiwa_joint_3", "samples": 5}})
    arm = spec.make_arm()
    assert arm.redundancy["joint"] == "lbr_iiwa_joint_3" and len(arm.redundancy["values"]) == 5
    d = spec.to_dict()
    assert d["redundancy"] == {"joint": "lbr_iiwa_joint_3", "samples": 5}
    assert ArmSpec.from_dict(d) == spec
    assert ArmSpec.from_dict({**d, "redundancy": {"samples": 6}}) != spec
    with pytest.raises(FieldError) as e:
        ArmSpec.from_dict({**d, "redundancy": {"samples": 0}})
    assert e.value.field == "redundancy.samples"
    with pytest.raises(FieldError) as e:
        ArmSpec.from_dict({**d, "redundancy": {"step": 0.1}})
    assert e.value.field == "redundancy.step"
    with pytest.raises(FieldError) as e:  # a joint the chain does not have: found when the arm is built
        ArmSpec.from_dict({**d, "redundancy": {"joint": "lbr_iiwa_joint_9"}}).make_arm()
    assert e.value.field == "redundancy" and "lbr_iiwa_joint_9" in str(e.value)
