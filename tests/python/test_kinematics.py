"""FK against the reference DH table (computed here in numpy), batch versions,
the Jacobian against finite differences, differential IK and the IK score."""

import numpy as np
import pytest

import ikswitch

DEG = np.pi / 180


def dh(theta, d, a, alpha):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])


def dh_tcp(q):
    off = [0, -90 * DEG, 90 * DEG, 0, 0, 0]
    d = [0.345, 0, 0, 0.300, 0, 0.070]
    a = [0, 0.305, -0.010, 0, 0, 0]
    al = [-90 * DEG, 0, 90 * DEG, -90 * DEG, 90 * DEG, 0]
    T = np.eye(4)
    for i in range(6):
        T = T @ dh(q[i] + off[i], d[i], a[i], al[i])
    tool = dh(90 * DEG, 0.2017, 0, 0)  # +90 deg about z, then 0.2017 m along z
    return T @ tool


def test_model_facts(vs060):
    assert vs060.dof == 6
    assert vs060.joint_names == [f"joint{i}" for i in range(1, 7)]
    np.testing.assert_allclose(vs060.lower, np.radians([-170, -120, -125, -270, -95, -185]), atol=1e-9)
    np.testing.assert_allclose(vs060.upper, np.radians([170, 120, 155, 270, 95, 185]), atol=1e-9)
    np.testing.assert_allclose(vs060.acceleration_limits, [19.7336, 16.8447, 20.7089, 20.9665, 23.7229, 33.5103])
    assert vs060.has_analytic_ik, vs060.analytic_ik_reason


def test_fk_matches_dh_table(vs060, rng):
    for _ in range(300):
        q = rng.uniform(vs060.lower, vs060.upper)
        np.testing.assert_allclose(vs060.fk(q), dh_tcp(q), atol=1e-9)


def test_base_pose_and_batches(rng):
    base = ikswitch.workcell.translation(0.0, 0.536, 0.0)
    arm = ikswitch.Arm(ikswitch.urdf_path("denso_vs060"), "base_link", "tcp", base_pose=base)
    Q = rng.uniform(arm.lower, arm.upper, size=(20, 6))
    Ts = arm.fk_batch(Q)
    Js = arm.jacobian_batch(Q)
    assert Ts.shape == (20, 4, 4) and Js.shape == (20, 6, 6)
    for q, T, J in zip(Q, Ts, Js):
        np.testing.assert_allclose(T, base @ dh_tcp(q), atol=1e-9)
        np.testing.assert_allclose(J, arm.jacobian(q), atol=1e-12)


def test_jacobian_finite_differences(vs060, rng):
    q = rng.uniform(vs060.lower + 0.1, vs060.upper - 0.1)
    J = vs060.jacobian(q)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        Tp, Tm = vs060.fk(q + dq), vs060.fk(q - dq)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ vs060.fk(q)[:3, :3].T  # skew(w)
        w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        np.testing.assert_allclose(J[:3, i], v, atol=1e-6)
        np.testing.assert_allclose(J[3:, i], w, atol=1e-6)


def test_diff_ik_tracks_a_nearby_pose(vs060, rng):
    q = rng.uniform(vs060.lower + 0.3, vs060.upper - 0.3)
    target = vs060.fk(q + 0.01)
    r = vs060.diff_ik(target, q)
    assert r["status"] == "converged"
    assert np.abs(vs060.fk(r["q"]) - target).max() < 1e-3
    assert r["error_sq"] < 1e-7


def test_ik_score(vs060, rng):
    q = rng.uniform(vs060.lower, vs060.upper)
    assert vs060.ik_score(q) == pytest.approx(float((vs060.upper - q) @ (q - vs060.lower)))
