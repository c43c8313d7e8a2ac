"""All-solutions IK checked by FK, limits, the generating configuration and the
numeric solver."""

import numpy as np

import ikswitch


def rotation_angle(A, B):
    # |A - B|_F = 2 sqrt(2) sin(theta / 2): precise for small angles, unlike arccos of the trace
    return float(2 * np.arcsin(min(1.0, np.linalg.norm(A - B) / (2 * np.sqrt(2)))))


def check_solutions(arm, T, sols):
    assert sols.ndim == 2 and sols.shape[1] == arm.dof
    for s in sols:
        F = arm.fk(s)
        assert np.linalg.norm(F[:3, 3] - T[:3, 3]) < 1e-9
        assert rotation_angle(F[:3, :3], T[:3, :3]) < 1e-9
        assert np.all(s >= arm.lower) and np.all(s <= arm.upper)


def test_every_solution_is_valid_and_contains_q(cell, rng):
    for arm in cell.arms:
        counts = []
        for _ in range(500):
            q = rng.uniform(arm.lower, arm.upper)
            T = arm.fk(q)
            sols = arm.ik(T)
            check_solutions(arm, T, sols)
            assert np.abs(sols - q).max(axis=1).min() < 1e-7
            counts.append(len(sols))
        assert max(counts) > 8  # 2*pi-shifted copies of J4/J6 beyond the 8 branches


def test_analytic_agrees_with_numeric(vs060, rng):
    for k in range(8):
        q = rng.uniform(vs060.lower + 0.05, vs060.upper - 0.05)
        T = vs060.fk(q)
        analytic = vs060.ik_analytic(T)
        numeric = vs060.ik_numeric(T, restarts=150, seed=k + 1)
        check_solutions(vs060, T, numeric)
        assert len(numeric) >= 1
        for s in numeric:
            assert np.abs(analytic - s).max(axis=1).min() < 1e-6


def test_ik_batch(vs060, rng):
    Q = rng.uniform(vs060.lower, vs060.upper, size=(10, 6))
    Ts = vs060.fk_batch(Q)
    for q, T, sols in zip(Q, Ts, vs060.ik_batch(Ts)):
        np.testing.assert_array_equal(sols, vs060.ik(T))
        assert np.abs(sols - q).max(axis=1).min() < 1e-7


def test_out_of_reach_is_empty(vs060):
    far = ikswitch.workcell.translation(2.0, 0.0, 0.5)
    sols = vs060.ik(far)
    assert sols.shape == (0, 6)
