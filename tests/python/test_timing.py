"""The timing stage (ikswitch.timing) on planned reference tasks and hand-made
paths: the trajectory is C2 with bounded jerk, within the joint limits scaled by
velocity_scaling / acceleration_scaling and within the object's speed limits,
holds the closed chain at every point (not only the knots), follows the
planner's collision-checked path, and times the gripper actions; its
parameters are checked and each does what it says.

Everything is measured by sampling the plan densely (the quintic between its
knots, as a controller plays it) and against independent computations: finite
differences of the sampled positions, forward kinematics of every arm, the
arms' limits."""

import shutil

import numpy as np
import pytest

import ikswitch
from ikswitch import tasks
from ikswitch.geometry import inverse
from ikswitch.planner import plan
from ikswitch.parameters import PARAMETERS
from ikswitch.timing import DECLARED, KNOT_PERIOD, TIMING_PARAMETERS, TimingParameters, time_plan, timing_parameters

from handmade import build_geometry

POSITION_TOLERANCE, ROTATION_TOLERANCE = 1e-4, 1e-3     # m, rad: the grasp constraint


@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


@pytest.fixture(scope="module")
def chair():
    return tasks.load("chair")


@pytest.fixture(scope="module")
def lshape_plan(lshape):
    r = plan(lshape, seed=1, timeout=20)
    assert r.success, r.status
    return r


@pytest.fixture(scope="module")
def ur5_bar():
    return tasks.load("ur5_bar")


@pytest.fixture(scope="module")
def ur5_bar_plan(ur5_bar):
    """Seed 47: beside a stop of its last transfer the follower's wrist barely moves
    (q' = -4e-7 where q'' = 1e-4), the TOPP-RA row that toppra's solver could not handle
    unscaled (tests/python/test_time_law.py); it failed as "Instance is not
    controllable"."""
    r = plan(ur5_bar, seed=47, timeout=30)
    assert r.success, r.status
    return r


@pytest.fixture(scope="module")
def chair_plan(chair):
    r = plan(chair, seed=0, timeout=30)
    assert r.success, r.status
    return r


def dense(p, step=0.002):
    t = np.arange(0.0, p.duration, step)
    return t, p.sample(t)


def worst_ratios(task, p) -> tuple:
    """The largest |qd| / vmax and |qdd| / amax of any joint of ``p`` (its quintic
    sampled every millisecond) against ``task``'s unscaled limits."""
    vmax, amax = limits(task)
    _, s = dense(p, 0.001)
    n = len(vmax)
    return (max(float(np.max(np.abs(s.velocities[i]) / vmax[i])) for i in range(n)),
            max(float(np.max(np.abs(s.accelerations[i]) / amax[i])) for i in range(n)))


def limits(task):
    arms = task.make_arms()
    return [np.asarray(a.velocity_limits) for a in arms], [np.asarray(a.acceleration_limits) for a in arms]


def rotation_angles(R):
    return np.arccos(np.clip((np.trace(R, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0))


@pytest.mark.parametrize("name", ["lshape", "chair"])
def test_trajectories_are_c2_with_bounded_jerk(name, request):
    """C2: velocities and accelerations are the derivatives of the positions (finite
    differences of dense samples), each segment starts and ends at rest (so the joins
    are C2 too), and at every knot (the only places a quintic trajectory can break)
    the positions, velocities and accelerations on either side agree: their
    differences over +-h shrink in proportion to h, as the jerk's bound times 2h, where
    a jump would stay. The jerk converges to a finite maximum as h shrinks."""
    task = request.getfixturevalue(name)
    p = request.getfixturevalue(f"{name}_plan").plan
    for seg in p.segments:
        for i in range(p.num_arms):
            for x in (seg.velocities[i], seg.accelerations[i]):
                assert np.abs(x[0]).max() < 1e-9 and np.abs(x[-1]).max() < 1e-9
    for k in range(len(p.segments) - 1):
        a, b = p.segments[k], p.segments[k + 1]
        for i in range(p.num_arms):
            np.testing.assert_array_equal(a.joints[i][-1], b.joints[i][0])
        np.testing.assert_array_equal(a.object_poses[-1], b.object_poses[0])
    h = 1e-5
    t = np.linspace(1e-3, p.duration - 1e-3, 4001)
    s, sm, sp = p.sample(t), p.sample(t - h), p.sample(t + h)
    for i in range(p.num_arms):
        np.testing.assert_allclose((sp.joints[i] - sm.joints[i]) / (2 * h), s.velocities[i], atol=1e-6)
        np.testing.assert_allclose((sp.velocities[i] - sm.velocities[i]) / (2 * h), s.accelerations[i], atol=5e-4)
    knots = np.concatenate([start + seg.times for start, seg in zip(p.start_times(), p.segments)])
    knots = knots[(knots > 1e-3) & (knots < p.duration - 1e-3)]
    rates = []
    for h in (1e-4, 1e-5, 1e-6):
        a, b = p.sample(knots - h), p.sample(knots + h)
        rates.append([max(float(np.abs(getattr(b, f)[i] - getattr(a, f)[i]).max()) for i in range(p.num_arms)) / (2 * h)
                      for f in ("joints", "velocities", "accelerations")])
    rates = np.array(rates)
    print(f"{name}: across the knots, |dq|, |dqd|, |dqdd| / 2h at h = 1e-4, 1e-5, 1e-6:\n{rates}")
    # continuous: the rates converge (to the largest velocity, acceleration and jerk there)
    np.testing.assert_allclose(rates[2], rates[1], rtol=0.05)
    np.testing.assert_allclose(rates[1], rates[0], rtol=0.5)
    vmax, amax = limits(task)
    assert rates[2, 0] < max(v.max() for v in vmax) and rates[2, 1] < max(a.max() for a in amax)
    assert np.isfinite(rates).all()


@pytest.mark.parametrize("scaling", [(0.5, 0.3), (0.25, 0.1)])
def test_joint_limits_under_scaling(lshape, lshape_plan, scaling):
    """Every joint of every arm within velocity_scaling x its velocity limit and
    acceleration_scaling x its acceleration limit at every sample; slower scalings make
    longer plans."""
    sv, sa = scaling
    if scaling == (0.5, 0.3):                        # the defaults
        p = lshape_plan.plan
        assert (p.stats["timing"]["velocity_scaling"], p.stats["timing"]["acceleration_scaling"]) == scaling
    else:
        r = plan(lshape, seed=1, timeout=20, velocity_scaling=sv, acceleration_scaling=sa)
        assert r.success, r.status
        p = r.plan
        assert p.duration > 1.5 * lshape_plan.plan.duration
        assert r.params["velocity_scaling"] == sv
    worst_v, worst_a = worst_ratios(lshape, p)
    print(f"scaling {scaling}: largest |qd| / vmax {worst_v:.4f}, |qdd| / amax {worst_a:.4f}, {p.duration:.2f} s")
    assert worst_v <= sv * (1 + 1e-9) and worst_a <= sa * (1 + 1e-9)
    assert worst_v > 0.8 * sv and worst_a > 0.8 * sa          # and close to them somewhere: time-optimal-ish


def test_a_follower_that_barely_moves_beside_a_stop_is_timed_inside_its_limits(ur5_bar, ur5_bar_plan):
    """ur5_bar seed 47 (see its fixture) is timed, and at every millisecond of the
    quintic between its knots every joint is within the default scalings of its
    limits, and every segment starts and ends at rest."""
    p = ur5_bar_plan.plan
    sv, sa = p.stats["timing"]["velocity_scaling"], p.stats["timing"]["acceleration_scaling"]
    worst_v, worst_a = worst_ratios(ur5_bar, p)
    print(f"ur5_bar seed 47: largest |qd| / vmax {worst_v:.4f}, |qdd| / amax {worst_a:.4f}, {p.duration:.2f} s")
    assert worst_v <= sv * (1 + 1e-9) and worst_a <= sa * (1 + 1e-9)
    for seg in p.segments:
        for i in range(2):
            assert np.abs(seg.velocities[i][[0, -1]]).max() < 1e-9


def test_the_quintic_extrema_are_exact():
    """The timing's limit check between knots (C++ quinticIntervalExtrema): the largest
    |acceleration| of every interval equals the largest of a dense sampling of the
    quintic a controller plays (1e-6 of the interval apart; ikswitch._quintic, what
    Plan.sample evaluates) and the velocity bound is never below the sampled largest
    |velocity| nor far above it, on random knots (steep accelerations included)."""
    from ikswitch import _core, _quintic

    rng = np.random.default_rng(4)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.005, 0.02, 40))])
    p = np.cumsum(rng.normal(0, 0.01, (41, 3)), axis=0)
    v = rng.normal(0, 0.5, (41, 3))
    a = rng.normal(0, 5.0, (41, 3)) * rng.choice([1.0, 20.0], (41, 3))
    vb, ab = _core.quintic_interval_extrema(times, p, v, a)
    fine = np.linspace(0.0, 1.0, 100001)
    for k in range(40):
        tq = times[k] + fine * (times[k + 1] - times[k])
        _, vel, acc, _ = _quintic.evaluate(times, p, v, a, tq[:-1])
        vel, acc = np.vstack([vel, v[k + 1]]), np.vstack([acc, a[k + 1]])     # the interval's end too
        np.testing.assert_allclose(ab[k], np.abs(acc).max(axis=0), rtol=1e-6)
        assert np.all(vb[k] >= np.abs(vel).max(axis=0) * (1 - 1e-9))
        assert np.all(vb[k] <= np.abs(vel).max(axis=0) + 0.5 * 0.25 * (times[k + 1] - times[k]) * ab[k] + 1e-12)


def test_limits_hold_between_knots_where_the_acceleration_rises_steeply(chair):
    """The chair without a designated goal configuration, seed 0: in its first transfer
    a joint's acceleration rises from -0.07 to 0.98 of its limit within one knot
    interval (the spline bends there), and the quintic through those knots overshoots
    in between (17 % over the limit when the limits were checked at two points per
    interval). On a 0.2 ms grid every joint is within its scaled limits."""
    r = plan(chair.replace(goal_q=None), seed=0, timeout=30)
    assert r.success, r.status
    vmax, amax = limits(chair)
    _, s = dense(r.plan, 0.0002)
    worst_v = max(float(np.max(np.abs(s.velocities[i]) / vmax[i])) for i in range(2))
    worst_a = max(float(np.max(np.abs(s.accelerations[i]) / amax[i])) for i in range(2))
    print(f"largest |qd| / vmax {worst_v:.4f}, |qdd| / amax {worst_a:.4f}")
    assert worst_v <= 0.5 * (1 + 1e-9) and worst_a <= 0.3 * (1 + 1e-9)


def object_speeds(task, p, step=0.002):
    """The object's speed (of its frame's origin) and angular speed in the transfers, from
    the leader's forward kinematics at dense samples (central differences)."""
    arm = task.make_arms()[0]
    Ginv = inverse(np.asarray(task.grasps[0]))
    out_v, out_w = [], []
    starts = p.start_times()
    for k, seg in enumerate(p.segments):
        if seg.kind != "transfer":
            continue
        t = starts[k] + np.arange(step, seg.duration - step, step)
        h = 1e-4
        Ta = arm.fk_batch(p.sample(t - h).joints[0]) @ Ginv
        Tb = arm.fk_batch(p.sample(t + h).joints[0]) @ Ginv
        out_v.append(np.linalg.norm(Tb[:, :3, 3] - Ta[:, :3, 3], axis=1) / (2 * h))
        out_w.append(rotation_angles(np.swapaxes(Ta[:, :3, :3], 1, 2) @ Tb[:, :3, :3]) / (2 * h))
    return np.concatenate(out_v), np.concatenate(out_w)


def test_object_speed_limits(lshape, chair, lshape_plan, chair_plan):
    """In every transfer the object moves at most object_speed_limit (0.25 m/s) and
    object_angular_speed_limit (0.5 rad/s); lower limits make it slower still."""
    for task, r in ((lshape, lshape_plan), (chair, chair_plan)):
        v, w = object_speeds(task, r.plan)
        print(f"{task.name}: object up to {v.max():.4f} m/s, {w.max():.4f} rad/s")
        assert v.max() <= 0.25 * 1.001 and w.max() <= 0.5 * 1.001
        assert v.max() > 0.2 or w.max() > 0.4                      # one of them binds
    r = plan(lshape, seed=1, timeout=20, object_speed_limit=0.1, object_angular_speed_limit=0.2)
    assert r.success, r.status
    v, w = object_speeds(lshape, r.plan)
    assert v.max() <= 0.1 * 1.001 and w.max() <= 0.2 * 1.001


def test_the_object_speed_peak_between_the_samples_is_within_the_limit(lshape):
    """The timing samples the object's speed at the knots and at two points inside each
    interval; on one plan (lshape seed 60, as planned then) the peak between them was
    0.14% above the angular limit (0.5007 rad/s, its samples within it). Measured here
    every 2 ms on 30 plans, it is within the limits without slack, and the angular
    limit binds on some of them."""
    peak = 0.0
    for seed in range(30):
        r = plan(lshape, seed=seed, timeout=20)
        assert r.success, r.status
        v, w = object_speeds(lshape, r.plan)
        assert v.max() <= 0.25 and w.max() <= 0.5, f"seed {seed}: {v.max():.5f} m/s, {w.max():.5f} rad/s"
        peak = max(peak, w.max())
    print(f"lshape seeds 0-29: object up to {peak:.5f} rad/s")
    assert peak > 0.49                          # the angular limit binds


@pytest.mark.parametrize("name", ["lshape", "chair", "ur5_bar"])
def test_the_grasp_constraint_holds_between_the_knots(name, request):
    """At 20 samples per knot interval of every transfer (the quintic between the knots),
    each arm's hand is within 1e-4 m and 1e-3 rad of object pose @ its grasp, and the
    hands within that of each other's grasp relation; in the releases, transits and
    grasps the holding arms hold it too."""
    task = request.getfixturevalue(name)
    p = request.getfixturevalue(f"{name}_plan").plan
    arms = task.make_arms()
    G = [np.asarray(g) for g in task.grasps]
    X = inverse(G[0]) @ G[1]
    worst = [0.0, 0.0]
    for seg in p.segments:
        t = np.linspace(0, seg.duration, 20 * (len(seg) - 1) + 1)
        s = seg.sample(t)
        T = [a.fk_batch(q) for a, q in zip(arms, s.joints)]
        holding = [True, True] if seg.kind == "transfer" else [i != seg.arm for i in range(2)]
        for i in range(2):
            if not holding[i]:
                continue
            D = s.object_pose @ G[i]
            dp = np.linalg.norm(T[i][:, :3, 3] - D[:, :3, 3], axis=1)
            dr = rotation_angles(np.swapaxes(T[i][:, :3, :3], 1, 2) @ D[:, :3, :3])
            worst = [max(worst[0], dp.max()), max(worst[1], dr.max())]
        if seg.kind == "transfer":
            rel = inverse_batch(T[0]) @ T[1]
            dp = np.linalg.norm(rel[:, :3, 3] - X[:3, 3], axis=1)
            dr = rotation_angles(np.swapaxes(rel[:, :3, :3], 1, 2) @ X[:3, :3])
            worst = [max(worst[0], dp.max()), max(worst[1], dr.max())]
    print(f"{name}: largest grasp residual {worst[0]:.2e} m, {worst[1]:.2e} rad")
    assert worst[0] < POSITION_TOLERANCE and worst[1] < ROTATION_TOLERANCE


def inverse_batch(T):
    out = np.zeros_like(T)
    R = np.swapaxes(T[:, :3, :3], 1, 2)
    out[:, :3, :3] = R
    out[:, :3, 3] = -np.einsum("kij,kj->ki", R, T[:, :3, 3])
    out[:, 3, 3] = 1
    return out


def test_knots_are_dense_and_the_path_is_the_planners(lshape):
    """Knots at most KNOT_PERIOD apart; the timed trajectory passes through every
    waypoint the planner checked (the geometric path is kept: the time law only says
    how fast it is travelled), and through nothing far from them: every sample is
    within a few milliradians of the piecewise-linear path through the waypoints."""
    arms = lshape.make_arms()
    task, geo = build_geometry(lshape, arms)
    p = time_plan(task, geo)
    for seg in p.segments:
        if seg.kind in ("transfer", "transit"):
            assert np.diff(seg.times).max() <= KNOT_PERIOD + 1e-12
    for k, (raw, seg) in enumerate(zip(geo["segments"], p.segments)):
        if raw["kind"] != "transit":
            continue
        a = raw["arm"]
        W = raw["joints"][a]
        s = seg.sample(np.linspace(0, seg.duration, 4000)).joints[a]
        # every waypoint is on the trajectory
        d = np.min(np.abs(s[:, None, :] - W[None, :, :]).max(axis=2), axis=0)
        assert d.max() < 2e-3, d.max()
        # every sample is near the polyline through the waypoints
        A, B = W[:-1], W[1:]
        AB = B - A
        u = np.clip(np.einsum("kij,ij->ki", s[:, None, :] - A[None], AB) / np.maximum((AB * AB).sum(1), 1e-300),
                    0, 1)
        near = np.min(np.linalg.norm(s[:, None, :] - (A[None] + u[..., None] * AB[None]), axis=2), axis=1)
        assert near.max() < 2e-3, near.max()


def test_gripper_segments(lshape, lshape_plan):
    """Releases and grasps are gripper actions at rest: every arm still, the object
    still, the task's grip force, gripper_time then gripper_settle_time; other values of
    those parameters give other durations (and the transfers do not change), another grip
    force another force."""
    p = lshape_plan.plan
    kinds = [s.kind for s in p.segments]
    # transfers between IK switches, each switch an arm's release, transit and grasp (the L-shape's
    # designated goal turns both arms' IK branches, so one placement may hold a switch of each arm)
    assert kinds[0] == kinds[-1] == "transfer" and "release" in kinds
    for k, kind in enumerate(kinds):
        if kind == "release":
            assert kinds[k + 1:k + 3] == ["transit", "grasp"]
            assert p.segments[k].arm == p.segments[k + 1].arm == p.segments[k + 2].arm
        elif kind in ("transit", "grasp"):
            assert kinds[k - 1] == {"transit": "release", "grasp": "transit"}[kind]
    for seg in p.segments:
        if seg.kind in ("release", "grasp"):
            assert seg.gripper == {"action": "open" if seg.kind == "release" else "close",
                                   "force": lshape.params["max_grip_force"], "duration": 0.5, "settle": 0.2}
            assert seg.duration == pytest.approx(0.7)
            for i in range(2):
                assert np.ptp(seg.joints[i], axis=0).max() == 0 and np.abs(seg.velocities[i]).max() == 0
            assert np.ptp(seg.object_poses, axis=0).max() == 0
    slow = lshape.replace(params=dict(lshape.params, gripper_time=1.0, gripper_settle_time=0.5))
    r = plan(slow, seed=1, timeout=20)
    assert r.success, r.status
    for seg, ref in zip(r.plan.segments, p.segments):
        if seg.gripper is not None:
            assert (seg.gripper["force"], seg.gripper["duration"], seg.gripper["settle"]) == (
                lshape.params["max_grip_force"], 1.0, 0.5)
            assert seg.duration == pytest.approx(1.5)
        else:
            assert seg.duration == pytest.approx(ref.duration)
    # the grip force is the statics' bound too, so it may change the placements: only the force is compared
    weaker = plan(lshape.replace(params=dict(lshape.params, max_grip_force=60.0)), seed=1, timeout=20)
    assert weaker.success, weaker.status
    grippers = [seg.gripper for seg in weaker.plan.segments if seg.gripper is not None]
    assert grippers and all(g["force"] == 60.0 for g in grippers)


def test_stats(lshape_plan):
    r = lshape_plan
    s = r.stats
    assert s["duration"] == pytest.approx(r.plan.duration) == pytest.approx(r.plan.stats["duration"])
    assert 0 < s["timing_time"] < s["total_time"]
    assert s["total_time"] == pytest.approx(s["global_time"] + s["regrasp_time"] + s["postprocess_time"]
                                            + s["timing_time"])
    t = r.plan.stats["timing"]
    assert t["knot_period"] == KNOT_PERIOD and t["pieces"] >= 3 and t["grasp_residual"] < 1e-9
    assert t["velocity_ratio"] <= 1 and t["acceleration_ratio"] <= 1


def test_parameters_are_checked_and_declared_once(lshape):
    """The timing stage's parameters, the clearance and its margin are in the one registry,
    with the stage that reads them; task files and plan() check them there."""
    collision = {"clearance", "clearance_margin"}
    assert set(TIMING_PARAMETERS) | collision == {d["name"] for d in DECLARED}
    for d in DECLARED:
        name = d["name"]
        p = PARAMETERS[name]
        assert p.stage == ("collision" if name in collision else "timing")
        assert p.lower <= p.default <= p.upper and p.unit is not None and p.doc and p.type is float
        with pytest.raises(ValueError, match=f"params.{name}' must be"):
            lshape.replace(params=dict(lshape.params, **{name: p.upper + 1}))
        with pytest.raises(ValueError, match=f"params.{name}' must be a number"):
            lshape.replace(params=dict(lshape.params, **{name: "fast"}))
    with pytest.raises(ValueError, match=r"params.velocity_scaling' must be in \(0, 1\]"):
        lshape.replace(params=dict(lshape.params, velocity_scaling=0.0))
    with pytest.raises(ValueError, match=r"parameter 'acceleration_scaling' must be in \(0, 1\]"):
        plan(lshape, seed=1, timeout=1, acceleration_scaling=1.5)
    with pytest.raises(ValueError, match="'clearance' describes the hardware"):
        plan(lshape, seed=1, timeout=1, clearance=0.01)
    with pytest.raises(ValueError, match="'clearance_margin' configures the task's collision world"):
        plan(lshape, seed=1, timeout=1, clearance_margin=0.001)
    # A timing keyword where nothing is timed would do nothing: an untimed OMPL path and stage 1
    # alone return global paths.
    with pytest.raises(ValueError, match="'velocity_scaling' times a complete plan, and with time_parameterize=False"):
        plan(lshape, seed=1, timeout=1, planner="ompl-projected", velocity_scaling=0.4, time_parameterize=False)
    with pytest.raises(ValueError, match="'gripper_time' times a complete plan, and with plan_regrasps=False"):
        plan(lshape, seed=1, timeout=1, plan_regrasps=False, gripper_time=1.0)
    assert timing_parameters({"velocity_scaling": 0.4}, {"velocity_scaling": 0.2}).velocity_scaling == 0.2
    assert TimingParameters().to_dict()["grip_force"] == 100.0
    with pytest.raises(ValueError, match="grip force"):
        TimingParameters(grip_force=0.0)


def test_the_validator_judges_with_the_declared_defaults(lshape):
    """The validator judges a task without these parameters by the registry's declared
    defaults, and a task that sets one by the task's value (not by the plan's)."""
    from ikswitch.validate import params as vparams

    names = ["velocity_scaling", "acceleration_scaling", "object_speed_limit", "object_angular_speed_limit",
             "clearance", "max_grip_force", "finger_friction"]
    bare = lshape.replace(params={k: v for k, v in lshape.params.items() if k not in names})
    for name in names:
        assert vparams.value(bare, name) == PARAMETERS[name].default, name
        other = PARAMETERS[name].default * 0.5
        assert vparams.value(bare.replace(params=dict(bare.params, **{name: other})), name) == other, name


def test_a_descent_where_two_links_reach_the_clearance_in_one_sample_validates(chair):
    """The chair, seed 48: in the descent of its second transfer two of its links come
    within the clearance of the board at the same sample of the validator's grid, the one
    measured first still clear. The validator once took that sample for the object's last
    clear one, and the descent that starts there for an approach away from a placement."""
    r = plan(chair, seed=48, timeout=30)
    assert r.success, r.status
    report = ikswitch.validate(chair, r)
    assert report.ok, str(report)


def test_clearance_is_kept(chair):
    """The chair's start is 4.1 mm above the board: with a clearance of 5 mm the planner
    refuses it; the default 3 mm plan keeps 3 mm from everything but the board."""
    r = plan(chair.replace(params=dict(chair.params, clearance=0.005)), seed=0, timeout=5)
    assert not r.success and "invalid start" in r.status


def test_the_planner_checks_its_states_with_the_clearance_and_the_margin(chair):
    """The planner's collision world keeps clearance + clearance_margin: the chair's start,
    whose distance to the board is measured here with a world without clearance, is
    refused once clearance + margin exceeds that distance, and not before; the margin
    alone does it, and the validator's clearance stays the task's."""
    from ikswitch import _core
    from ikswitch.validate import params as vparams

    probe = _core.CollisionWorld(chair.make_arms(), object_urdf=chair.object.urdf,
                                 environment=[(e.urdf, np.array(e.pose)) for e in chair.environment],
                                 arm_names=chair.arm_names,
                                 allowed_pairs=[(a, b) for a in chair.arm_names for b in chair.arm_names + ["object"]])
    d = probe.distance(list(chair.start_q), object_pose=np.asarray(chair.start_pose),
                       holding=[True] * chair.num_arms)[0]
    assert 0.0035 < d < 0.0045                    # the start is 4.1 mm above the board
    for margin, refused in ((d - 0.003 - 2e-4, False), (d - 0.003 + 2e-4, True)):
        task = chair.replace(params=dict(chair.params, clearance_margin=margin))
        assert task.make_world().clearance == pytest.approx(0.003 + margin)
        assert vparams.value(task, "clearance") == 0.003
        r = plan(task, seed=0, timeout=5, plan_regrasps=False)
        assert ("invalid start" in r.status) == refused, (margin, r.status)


def test_default_acceleration_limits(tmp_path, vs060):
    """A URDF without a <stem>_limits.json gets its velocity limits / 0.25 s."""
    path = tmp_path / "copy.urdf"
    shutil.copy(ikswitch.urdf_path("denso_vs060"), path)
    a = ikswitch.Arm(path, "base_link", "tcp")
    np.testing.assert_allclose(a.acceleration_limits, np.asarray(a.velocity_limits) / 0.25)
    assert ikswitch.kinematics.DEFAULT_ACCELERATION_TIME == 0.25
    assert not np.allclose(vs060.acceleration_limits, a.acceleration_limits)      # the VS060's own file


def test_time_plan_bad_input(lshape):
    with pytest.raises(ValueError, match="geometric plan"):
        time_plan(lshape, {"nothing": []})
    with pytest.raises(ValueError, match="no segments"):
        time_plan(lshape, {"segments": []})
    with pytest.raises(ValueError, match="unknown kind 'fly'"):
        time_plan(lshape, {"segments": [{"kind": "fly", "arm": None, "object_poses": np.eye(4)[None],
                                         "joints": [q[None] for q in lshape.start_q]}]})
    with pytest.raises(ValueError, match="one .m, n. joint array per arm"):
        time_plan(lshape, {"segments": [{"kind": "transfer", "arm": None, "object_poses": np.eye(4)[None],
                                         "joints": [lshape.start_q[0][None]]}]})
    with pytest.raises(ValueError, match="either params or keyword overrides"):
        time_plan(lshape, {"segments": []}, TimingParameters(), velocity_scaling=0.1)


@pytest.mark.parametrize("name", ["lshape", "chair"])
def test_the_clearance_is_kept_along_the_timed_plan(name, request):
    """At 4 samples per knot interval of every segment, every pair of bodies of
    different groups (arms, object, environment) is at least the clearance (3 mm) apart
    (FCL distances, in a world of its own without the planner's culling), but the
    object and the bodies of the support it is placed on. The object touches that
    support somewhere (a placement), and the start and goal are clear of it."""
    from ikswitch import _core
    from ikswitch.planner import clearance_of, system_of

    task = request.getfixturevalue(name)
    p = request.getfixturevalue(f"{name}_plan").plan
    clearance = clearance_of(task)
    assert clearance == 0.003
    world = _core.CollisionWorld(task.make_arms(), object_urdf=task.object.urdf,
                                 environment=[(e.urdf, np.array(e.pose)) for e in task.environment],
                                 arm_names=task.arm_names, allowed_pairs=[(a, a) for a in task.arm_names])
    board = system_of(task).support_bodies[0]
    assert "env/support_surface" in board
    least, touching = np.inf, 0
    for seg in p.segments:
        holding = [True, True] if seg.arm is None else [i != seg.arm for i in range(2)]
        s = seg.sample(np.linspace(0, seg.duration, 4 * (len(seg) - 1) + 1))
        for j in range(len(s.object_pose)):
            qs = [q[j] for q in s.joints]
            least = min(least, world.distance(qs, object_pose=s.object_pose[j], holding=holding,
                                              resting_on=board)[0])
            touching += world.in_collision(qs, object_pose=s.object_pose[j], holding=holding, clearance=clearance)
    print(f"{name}: least distance {least * 1000:.2f} mm (the support exempt); {touching} samples near the support")
    assert least >= clearance
    assert touching > 0
    for qs, T in ((p.start.joints, p.start.object_pose), (p.final.joints, p.final.object_pose)):
        assert not world.in_collision(qs, object_pose=T, holding=[True, True], clearance=clearance)
