"""TOPP-RA's solve (ikswitch.timing.time_law.solve) on a problem in the canonical
linear form the C++ timing builds, checked against an independent computation: the
same discretised problem as one linear program (HiGHS, scipy), whose largest
profile is the time-optimal one (the discretised TOPP-RA's feasible profiles are
closed under the componentwise maximum)."""

import numpy as np
from scipy.optimize import linprog

from ikswitch.timing.time_law import solve

# F (a s'' + b s'^2) <= h, F = diag(I, -I, I, -I): rows +-(a u + b x), one joint, four rows.
SIGNS = np.array([1.0, -1.0, 1.0, -1.0])


def stall_beside_a_stop():
    """The last rest-to-rest piece of ur5_bar seed 47's last transfer, the follower's
    wrist 3 alone (its coefficients to 4 digits): it starts nearly still (q' of 1e-7 to
    1e-6 where q'' is 1e-4) and turns near the end (q'' = 3.2). With these rows unscaled
    toppra's seidel solver found the piece not controllable."""
    grid = np.array([0.0, 0.2903, 0.5805, 0.8708, 1.0107])
    a = np.array([[1.061e-06, 1.061e-06, -5.625e-08, -4.894e-05],
                  [-1.049e-07, -1.049e-07, -3.096e-07, -2.607e-05],
                  [-3.588e-07, -3.588e-07, -1.303e-03, -7.917e-02],
                  [-1.359e-03, -1.359e-03, 9.345e-01, -3.928e-03],
                  [3.356e-02, 3.356e-02, 3.356e-02, 3.356e-02]])
    b = np.array([[8.385e-08, -8.411e-05, 8.385e-08, -8.411e-05],
                  [8.479e-08, -4.429e-05, 8.479e-08, -4.429e-05],
                  [9.622e-05, -1.340e-01, 9.622e-05, -1.340e-01],
                  [3.221e+00, -1.340e-01, 3.221e+00, -1.340e-01],
                  [3.221e+00, 3.221e+00, 3.221e+00, 3.221e+00]])
    x_upper = np.array([1e-12, 2.074, 2.001, 1.966, 1e-12])
    return dict(grid=grid, a=a, b=b, h=np.full(4, 3.7632), x_upper=x_upper, dof=1)


def largest_profile(P):
    """The discretised problem as an LP in x = s'^2 at the grid points (u_i =
    (x_{i+1} - x_i) / 2 d_i on interval i): the largest feasible x (max sum x)."""
    g, a, b, h = P["grid"], P["a"], P["b"], P["h"]
    N = len(g) - 1
    rows, rhs = [], []
    for i in range(N):
        d = g[i + 1] - g[i]
        for r in range(a.shape[1]):
            row = np.zeros(N + 1)
            row[i] = SIGNS[r] * (b[i, r] - a[i, r] / (2 * d))
            row[i + 1] = SIGNS[r] * a[i, r] / (2 * d)
            rows.append(row)
            rhs.append(h[r])
    res = linprog(-np.ones(N + 1), A_ub=np.array(rows), b_ub=np.array(rhs),
                  bounds=list(zip(np.zeros(N + 1), P["x_upper"])), method="highs")
    assert res.status == 0
    return res.x


def test_a_joint_that_barely_moves_beside_a_stop():
    """The piece is timed; its profile keeps every row (u from consecutive x, as
    TOPP-RA's discretisation) and every velocity bound, and it is the LP's largest
    profile: TOPP-RA is time-optimal on its grid."""
    P = stall_beside_a_stop()
    x = solve(P) ** 2
    g = P["grid"]
    u = np.diff(x) / (2 * np.diff(g))
    worst = max(float(np.max(SIGNS * (P["a"][i] * u[i] + P["b"][i] * x[i]) / P["h"])) for i in range(len(u)))
    assert worst <= 1 + 1e-6
    assert np.all(x <= P["x_upper"] * (1 + 1e-6))
    lp = largest_profile(P)
    print(f"s'^2 by TOPP-RA {x}, by the LP {lp}")
    assert lp[1:-1].min() > 0.5                       # the piece is not a crawl
    np.testing.assert_allclose(x, lp, rtol=1e-4, atol=1e-9)
