"""Bad input raises a ValueError that says what is wrong; nothing crashes."""

import numpy as np
import pytest

import ikswitch

VS060 = ikswitch.urdf_path("denso_vs060")


def test_missing_and_malformed_urdf(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        ikswitch.Arm(str(tmp_path / "nope.urdf"), "base_link", "tcp")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(ValueError, match="malformed"):
        ikswitch.Arm(str(bad), "a", "b")
    truncated = tmp_path / "truncated.urdf"
    truncated.write_text(open(VS060).read()[:3000])
    with pytest.raises(ValueError, match="malformed"):
        ikswitch.Arm(str(truncated), "base_link", "tcp")
    with pytest.raises(ValueError, match="malformed|cannot read"):
        ikswitch.RigidBody.from_urdf(str(bad))


def test_unknown_links():
    with pytest.raises(ValueError, match="no tip link named 'gripper_tip'"):
        ikswitch.Arm(VS060, "base_link", "gripper_tip")
    with pytest.raises(ValueError, match="no base link named 'world'"):
        ikswitch.Arm(VS060, "world", "tcp")
    with pytest.raises(ValueError, match="not an ancestor"):
        ikswitch.Arm(VS060, "tcp", "base_link")


def test_non_rigid_poses(vs060):
    T = np.eye(4)
    T[0, 0] = 1.5
    with pytest.raises(ValueError, match="not a rotation matrix"):
        vs060.ik(T)
    with pytest.raises(ValueError, match="4x4"):
        vs060.ik(np.eye(3))
    T = np.eye(4)
    T[3, 2] = 0.3
    with pytest.raises(ValueError, match="last row"):
        vs060.ik(T)
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        vs060.ik(T)
    with pytest.raises(ValueError, match="expected an array of numbers"):
        vs060.ik("identity")
    with pytest.raises(ValueError, match="base_pose"):
        ikswitch.Arm(VS060, "base_link", "tcp", base_pose=np.ones((4, 4)))


def test_bad_joint_vectors(vs060, cell):
    with pytest.raises(ValueError, match="expected 6 joint values, got 5"):
        vs060.fk(np.zeros(5))
    with pytest.raises(ValueError, match="NaN"):
        vs060.fk([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="1-D"):
        vs060.jacobian(np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"\(m, 6\)"):
        vs060.fk_batch(np.zeros((3, 5)))
    with pytest.raises(ValueError, match="NaN"):
        vs060.fk_batch(np.full((2, 6), np.inf))
    with pytest.raises(ValueError, match="expected 2"):
        cell.world.in_collision([np.zeros(6)], object_pose=np.eye(4))
    with pytest.raises(ValueError, match="arm 1: expected 6"):
        cell.world.in_collision([np.zeros(6), np.zeros(7)], object_pose=np.eye(4))
    with pytest.raises(ValueError, match="give object_pose"):
        cell.world.in_collision([np.zeros(6), np.zeros(6)])
    with pytest.raises(ValueError, match="holding"):
        cell.world.in_collision([np.zeros(6), np.zeros(6)], object_pose=np.eye(4), holding=[True])


def test_errors_are_ikswitch_errors(vs060):
    with pytest.raises(ikswitch.InvalidInputError):
        vs060.fk(np.zeros(2))
