"""Property-based tests (hypothesis) of the Python API.

Random poses (rigid and corrupted), joint vectors (any size, NaN, infinite,
beyond the limits), task perturbations (start pose, goal pose, sampling box,
parameters, within and beyond their valid ranges) and planner parameters of
every kind go through Arm, CollisionWorld, ClosedChainSystem, Task and
``ikswitch.planner.plan``. For each input an oracle written from the rules
(sizes, finiteness, rigidity, ranges) says whether it is bad; a bad input must
raise a ValueError naming what is wrong, a good one must give a correct answer
(FK of every IK solution is the target, is_valid agrees with the limits and
the collision world, ...), and every plan labelled a success must pass
``ikswitch.validate``. A crash would take the test process down with it.

Bounded: every test has a fixed max_examples and plans use timeouts of
0.3-0.8 s, so the file runs in about a minute.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import ikswitch
from ikswitch import tasks
from ikswitch.geometry import pose_residual
from ikswitch.planner import plan, system_of
from ikswitch.tasks.queries import moved

# derandomize: CI runs the same examples every time (a failure found by a random run is
# reproduced from its printed example, not left to chance).
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

DOF = 6


@pytest.fixture(scope="module")
def arm():
    return ikswitch.Arm(ikswitch.urdf_path("denso_vs060"), "base_link", "tcp")


@pytest.fixture(scope="module")
def lshape():
    return tasks.load("lshape")


@pytest.fixture(scope="module")
def world(lshape):
    return lshape.make_world()


# ---------------------------------------------------------------------------
# Strategies.
# ---------------------------------------------------------------------------

unit = st.floats(-1.0, 1.0, allow_nan=False)
any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
# Mostly moderate numbers, sometimes huge, NaN or infinite.
joint_value = st.one_of(st.floats(-7.0, 7.0, allow_nan=False), any_float,
                        st.sampled_from([0.0, math.nan, math.inf, -math.inf, 1e300]))


@st.composite
def rotations(draw):
    q = np.array(draw(st.lists(unit, min_size=4, max_size=4)))
    n = float(np.linalg.norm(q))
    assume(n > 1e-3)
    w, x, y, z = q / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@st.composite
def rigid_poses(draw, reach=1.0):
    T = np.eye(4)
    T[:3, :3] = draw(rotations())
    T[:3, 3] = draw(st.lists(st.floats(-reach, reach), min_size=3, max_size=3))
    return T


CORRUPTIONS = ("scale", "shear", "reflect", "nan", "inf", "last_row", "shape")


@st.composite
def bad_poses(draw):
    """(a pose that is not a rigid 4x4 transform, what is wrong with it)."""
    T = draw(rigid_poses())
    kind = draw(st.sampled_from(CORRUPTIONS))
    i, j = draw(st.integers(0, 2)), draw(st.integers(0, 2))
    if kind == "scale":
        T[:3, :3] *= draw(st.floats(1.05, 3.0) | st.floats(0.1, 0.95))
    elif kind == "shear":
        T[i, j] += draw(st.floats(0.05, 1.0)) * draw(st.sampled_from([-1, 1]))
    elif kind == "reflect":
        T[:3, i] *= -1.0
    elif kind == "nan":
        T[draw(st.integers(0, 3)), draw(st.integers(0, 3))] = math.nan
    elif kind == "inf":
        T[draw(st.integers(0, 3)), draw(st.integers(0, 3))] = draw(st.sampled_from([math.inf, -math.inf]))
    elif kind == "last_row":
        T[3, draw(st.integers(0, 3))] += draw(st.floats(0.05, 2.0)) * draw(st.sampled_from([-1, 1]))
    else:
        T = draw(st.sampled_from([T[:3, :], T[:, :3], T.reshape(16), T[:3, :3], np.stack([T, T])]))
    return T, kind


# What each corruption's message must mention.
POSE_MESSAGE = {"scale": "rotation", "shear": "rotation", "reflect": "rotation", "nan": "NaN", "inf": "NaN",
                "last_row": "last row", "shape": "4x4"}


def joint_vectors(min_size=0, max_size=9):
    return st.lists(joint_value, min_size=min_size, max_size=max_size).map(lambda v: np.array(v, dtype=float))


def in_limits_q(arm_lower, arm_upper):
    """Joint vectors within the VS060's limits (fractions of each range)."""
    return st.lists(st.floats(0.0, 1.0), min_size=DOF, max_size=DOF).map(
        lambda f: arm_lower + np.array(f) * (arm_upper - arm_lower))


VS060_LIMITS = ikswitch.Arm(ikswitch.urdf_path("denso_vs060"), "base_link", "tcp")
LOWER, UPPER = VS060_LIMITS.lower.copy(), VS060_LIMITS.upper.copy()
del VS060_LIMITS


def joint_vector_problem(q, dof=DOF):
    """What is wrong with a joint vector (the message must contain it), or None."""
    if q.size != dof:
        return f"expected {dof} joint values, got {q.size}"
    if not np.all(np.isfinite(q)):
        return "NaN"
    return None


def assert_rigid(T):
    T = np.asarray(T)
    assert T.shape == (4, 4) and np.all(np.isfinite(T))
    assert np.allclose(T[3], (0, 0, 0, 1))
    assert np.abs(T[:3, :3].T @ T[:3, :3] - np.eye(3)).max() < 1e-9
    assert abs(np.linalg.det(T[:3, :3]) - 1.0) < 1e-9


# ---------------------------------------------------------------------------
# Arm.
# ---------------------------------------------------------------------------

@settings(max_examples=150, **SETTINGS)
@given(q=joint_vectors())
def test_joint_vectors_of_any_size_and_value(arm, q):
    problem = joint_vector_problem(q)
    calls = [arm.fk, arm.jacobian, arm.ik_score, arm.within_limits, arm.frame_poses]
    if problem is not None:
        for call in calls:
            with pytest.raises(ValueError, match=problem):
                call(q)
        with pytest.raises(ikswitch.InvalidInputError):
            arm.fk(q)
        return
    assert_rigid(arm.fk(q))
    J = arm.jacobian(q)
    assert J.shape == (6, DOF) and np.all(np.isfinite(J))
    assert arm.within_limits(q) == bool(np.all((q >= arm.lower) & (q <= arm.upper)))
    assert len(arm.frame_poses(q)) == DOF + 1


@settings(max_examples=60, **SETTINGS)
@given(q=in_limits_q(LOWER, UPPER))
def test_ik_of_fk_holds_the_original(arm, q):
    T = arm.fk(q)
    sols = arm.ik(T)
    assert sols.ndim == 2 and sols.shape[1] == DOF and len(sols) >= 1
    for s in sols:
        assert arm.within_limits(s)
        dp, dr = pose_residual(arm.fk(s), T)
        assert dp < 1e-6 and dr < 1e-6
    # Away from the wrist singularity (q5 = 0, where q4 and q6 trade off) the
    # original configuration is one of the solutions.
    if abs(math.sin(q[4])) > 1e-3:
        assert np.min(np.abs(sols - q).max(axis=1)) < 1e-6


@settings(max_examples=60, **SETTINGS)
@given(q=in_limits_q(LOWER, UPPER), k=st.integers(0, DOF - 1))
def test_jacobian_is_the_derivative_of_fk(arm, q, k):
    h = 1e-6
    J = arm.jacobian(q)
    dq = np.zeros(DOF)
    dq[k] = h
    T1, T0 = arm.fk(q + dq), arm.fk(q - dq)
    v = (T1[:3, 3] - T0[:3, 3]) / (2 * h)
    dR = (T1[:3, :3] - T0[:3, :3]) / (2 * h) @ arm.fk(q)[:3, :3].T
    w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
    assert np.allclose(J[:3, k], v, atol=1e-6) and np.allclose(J[3:, k], w, atol=1e-6)


@settings(max_examples=120, **SETTINGS)
@given(T=rigid_poses(reach=1.1))
def test_every_ik_solution_reaches_the_pose(arm, T):
    sols = arm.ik(T)
    assert sols.ndim == 2 and sols.shape[1] == DOF
    for s in sols:
        assert arm.within_limits(s)
        dp, dr = pose_residual(arm.fk(s), T)
        assert dp < 1e-6 and dr < 1e-6, (dp, dr)
    # Distinct solutions.
    for a in range(len(sols)):
        for b in range(a + 1, len(sols)):
            assert np.abs(sols[a] - sols[b]).max() > 1e-9
    # Nothing out of reach of the VS060 (the wrist centre farther than every link together).
    if np.linalg.norm(T[:3, 3]) > 1.5:
        assert len(sols) == 0


@settings(max_examples=120, **SETTINGS)
@given(bad=bad_poses())
def test_non_rigid_poses_are_rejected_by_name(arm, world, lshape, bad):
    T, kind = bad
    with pytest.raises(ValueError, match=POSE_MESSAGE[kind]) as e:
        arm.ik(T)
    assert "ik target" in str(e.value)
    q2 = [np.asarray(q) for q in lshape.start_q]
    with pytest.raises(ValueError, match="object_pose"):
        world.in_collision(q2, object_pose=T)
    with pytest.raises(ValueError, match="is_valid"):
        system_of(lshape).is_valid(q2, T)
    with pytest.raises(ValueError, match="base_pose"):
        ikswitch.Arm(ikswitch.urdf_path("denso_vs060"), "base_link", "tcp", base_pose=T)


# ---------------------------------------------------------------------------
# CollisionWorld and ClosedChainSystem.
# ---------------------------------------------------------------------------

@settings(max_examples=100, **SETTINGS)
@given(qa=joint_vectors(4, 8), qb=joint_vectors(4, 8), T=rigid_poses(reach=0.8),
       holding=st.lists(st.booleans(), min_size=2, max_size=2))
def test_collision_queries(world, qa, qb, T, holding):
    problems = [joint_vector_problem(q) for q in (qa, qb)]
    if any(problems):
        i = 0 if problems[0] else 1
        for query in (world.in_collision, world.collisions, world.distance):
            with pytest.raises(ValueError, match=f"arm {i}: .*{problems[i]}"):
                query([qa, qb], object_pose=T, holding=holding)
        return
    hit = world.in_collision([qa, qb], object_pose=T, holding=holding)
    pairs = world.collisions([qa, qb], object_pose=T, holding=holding)
    assert isinstance(hit, bool) and hit == bool(pairs)
    checked = {frozenset(p[:2]) for p in world.checked_pairs(holding=holding)}
    for a, b, kind in pairs:
        assert frozenset((a, b)) in checked and isinstance(kind, str)
    d, a, b, _ = world.distance([qa, qb], object_pose=T, holding=holding)
    assert math.isfinite(d)
    if not hit:
        assert d > 0


@settings(max_examples=100, **SETTINGS)
@given(data=st.data())
def test_is_valid_is_limits_and_collisions(lshape, world, data):
    system = system_of(lshape)
    near = data.draw(st.booleans())
    if near:   # configurations near the start: valid ones occur
        qs = [np.asarray(q) + np.array(data.draw(st.lists(st.floats(-0.3, 0.3), min_size=DOF, max_size=DOF)))
              for q in lshape.start_q]
        T = moved(lshape.start_pose, data.draw(st.lists(st.floats(-0.05, 0.05), min_size=3, max_size=3)),
                  data.draw(st.lists(unit, min_size=3, max_size=3).filter(lambda a: np.linalg.norm(a) > 0.1)),
                  data.draw(st.floats(-0.3, 0.3)))
    else:
        qs = [data.draw(joint_vectors(DOF, DOF)), data.draw(joint_vectors(DOF, DOF))]
        T = data.draw(rigid_poses())
    problems = [joint_vector_problem(q) for q in qs]
    if any(problems):
        with pytest.raises(ValueError, match=next(p for p in problems if p)):
            system.is_valid(qs, T)
        return
    in_limits = all(np.all((q >= LOWER) & (q <= UPPER)) for q in qs)
    free = not world.in_collision(qs, object_pose=T, holding=[True, True])
    assert system.is_valid(qs, T) == (in_limits and free)


@settings(max_examples=40, **SETTINGS)
@given(d=st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3),
       axis=st.lists(unit, min_size=3, max_size=3).filter(lambda a: np.linalg.norm(a) > 0.1),
       angle=st.floats(-math.pi, math.pi), collision_free=st.booleans())
def test_ik_combinations_hold_the_object(lshape, world, d, axis, angle, collision_free):
    T = moved(lshape.start_pose, d, axis, angle)
    arms = lshape.make_arms()
    combos = lshape.ik_combinations(object_pose=T, collision_free=collision_free)
    scores = [s for _, s in combos]
    assert scores == sorted(scores, reverse=True)
    counts = [len(arm.ik(T @ G)) for arm, G in zip(arms, lshape.grasps)]
    if not collision_free:
        assert len(combos) == counts[0] * counts[1]
    for qs, score in combos:
        assert len(qs) == 2
        for arm, q, G in zip(arms, qs, lshape.grasps):
            dp, dr = pose_residual(arm.fk(q), T @ G)
            assert dp < 1e-6 and dr < 1e-6
        assert score == pytest.approx(sum(arm.ik_score(q) for arm, q in zip(arms, qs)))
        if collision_free:
            assert not world.in_collision(qs, object_pose=T, holding=[True, True])


# ---------------------------------------------------------------------------
# Task perturbations and planning.
# ---------------------------------------------------------------------------

def assert_result(task, r):
    """A result is either a validated success or a failure with a reason."""
    assert isinstance(r.success, bool) and isinstance(r.status, str) and r.status
    if r.success:
        report = ikswitch.validate(task, r)
        assert report.ok, str(report)
        assert r.global_path is not None and r.global_path.num_switches <= task.max_regrasps
    else:
        assert r.global_path is None and r.plan is None


small_move = st.tuples(st.lists(st.floats(-0.08, 0.08), min_size=3, max_size=3),
                       st.lists(unit, min_size=3, max_size=3).filter(lambda a: np.linalg.norm(a) > 0.1),
                       st.floats(-0.3, 0.3))


@settings(max_examples=25, **SETTINGS)
@given(move=small_move | st.tuples(st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3),
                                   st.lists(unit, min_size=3, max_size=3).filter(lambda a: np.linalg.norm(a) > 0.1),
                                   st.floats(-math.pi, math.pi)),
       seed=st.integers(0, 2 ** 31), max_regrasps=st.integers(0, 2), timeout=st.floats(0.3, 0.8))
def test_goal_perturbations_plan_or_fail_cleanly(lshape, move, seed, max_regrasps, timeout):
    G = moved(lshape.start_pose, *move)
    try:
        task = lshape.replace(goal_pose=G, max_regrasps=max_regrasps)
    except ValueError as e:
        assert "field 'goal_pose'" in str(e)
        # The oracle of the rejection: no collision-free IK combination there.
        assert not lshape.ik_combinations(object_pose=G, collision_free=True)
        return
    assert lshape.ik_combinations(object_pose=G, collision_free=True)
    r = plan(task, seed=seed, timeout=timeout)
    assert_result(task, r)


@settings(max_examples=20, **SETTINGS)
@given(move=small_move, seed=st.integers(0, 2 ** 31), timeout=st.floats(0.3, 0.8))
def test_start_perturbations(lshape, world, move, seed, timeout):
    S = moved(lshape.start_pose, *move)
    arms = lshape.make_arms()
    off = max(max(pose_residual(arm.fk(q), S @ G)) / tol
              for arm, q, G, tol in zip(arms, lshape.start_q, lshape.grasps, (1e-4, 1e-3)))
    # The start pose alone: the old start_q no longer holds the object.
    if off > 1.0:
        with pytest.raises(ValueError, match="field 'start_q' does not match the grasps"):
            lshape.replace(start_pose=S)
    # With the start_q of the best collision-free IK combination there.
    combos = lshape.ik_combinations(object_pose=S, collision_free=True)
    if not combos:
        with pytest.raises(ValueError, match="field 'start_q'"):
            lshape.replace(start_pose=S, start_q=[np.zeros(DOF), np.zeros(DOF)])
        return
    task = lshape.replace(start_pose=S, start_q=combos[0][0])
    assert not world.in_collision(list(task.start_q), object_pose=S, holding=[True, True])
    assert_result(task, plan(task, seed=seed, timeout=timeout))


box_bound = st.one_of(st.floats(-2.0, 2.0), st.sampled_from([math.nan, math.inf, -math.inf]))


@settings(max_examples=40, **SETTINGS)
@given(lower=st.lists(box_bound, min_size=3, max_size=3), upper=st.lists(box_bound, min_size=3, max_size=3),
       seed=st.integers(0, 1000))
def test_sampling_box_perturbations(lshape, lower, upper, seed):
    lo, hi = np.array(lower), np.array(upper)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        with pytest.raises(ValueError, match=r"field 'sampling_box\.(lower|upper)' holds NaN or infinite"):
            lshape.replace(sampling_box=(lo, hi))
        return
    if not np.all(lo < hi):
        with pytest.raises(ValueError, match=r"field 'sampling_box\.lower' is empty or inverted"):
            lshape.replace(sampling_box={"lower": lo.tolist(), "upper": hi.tolist()})
        return
    task = lshape.replace(sampling_box=(lo, hi))
    assert np.array_equal(task.sampling_box.lower, lo)
    assert_result(task, plan(task, seed=seed, timeout=0.3))


# Task-file parameters and their valid values.
TASK_PARAMS = {"range": "positive", "rotation_weight": "nonnegative", "blacklist_radius": "nonnegative",
               "velocity_scale": "positive", "nearest_k": "count", "placement_tries": "count",
               "regrasp_backoff": "nonnegative", "regrasp_penalty": "nonnegative",
               "keep_partial": "bool", "plan_regrasps": "bool",
               "max_grip_force": "positive", "finger_friction": "positive"}
param_value = st.one_of(st.floats(-1.0, 3.0), st.integers(-3, 6), st.booleans(),
                        st.sampled_from([math.nan, math.inf, "yes", "0.3", None, [0.3]]))


def task_param_ok(kind, v):
    number = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    if kind == "positive":
        return number and v > 0
    if kind == "nonnegative":
        return number and v >= 0
    if kind == "count":
        return number and float(v).is_integer() and v >= 1
    return isinstance(v, bool)


@settings(max_examples=60, **SETTINGS)
@given(name=st.sampled_from(sorted(TASK_PARAMS)), value=param_value)
def test_task_parameter_perturbations(lshape, name, value):
    params = {**lshape.params, name: value}
    if not task_param_ok(TASK_PARAMS[name], value):
        with pytest.raises(ValueError, match=rf"field 'params\.{name}'"):
            lshape.replace(params=params)
        return
    task = lshape.replace(params=params)
    assert task.params[name] == value


@settings(max_examples=24, **SETTINGS)
@given(name=st.sampled_from(["max_grip_force", "finger_friction"]), value=st.floats(0.05, 3.0),
       seed=st.integers(0, 1000))
def test_physical_parameters_are_the_tasks(lshape, name, value, seed):
    """The grip-force bound and the finger friction describe the hardware: a
    plan made for a task with other values is validated under those values,
    and plan() refuses them as planner keywords (the plan would be checked
    under other physics than it was made for)."""
    value = value * (100.0 if name == "max_grip_force" else 1.0)
    with pytest.raises(ikswitch.InvalidInputError, match=f"'{name}' describes the hardware"):
        plan(lshape, seed=seed, timeout=0.3, **{name: value})
    task = lshape.replace(params={**lshape.params, name: value})
    assert_result(task, plan(task, seed=seed, timeout=0.3))


# Planner keyword parameters, what each accepts, and a valid range to draw from.
PLAN_PARAMS = {
    "range": "positive", "velocity_scale": "positive", "transit_timeout": "positive",
    "retreat_distance": "positive",
    "rotation_weight": "nonnegative", "regrasp_backoff": "nonnegative", "regrasp_penalty": "nonnegative",
    "blacklist_radius": "nonnegative",
    "nearest_k": "count", "goal_configs": "count", "placement_tries": "count", "shortcut_attempts": "natural",
    "keep_partial": "bool", "plan_regrasps": "bool",
    "stage1_share": "nonnegative", "switch_family_tolerance": "nonnegative", "switch_family_failures": "natural",
}
plan_value = st.one_of(st.floats(-1.0, 2.0), st.integers(-2, 6), st.booleans(), st.sampled_from(
    [0.0, -0.0, math.nan, math.inf, -math.inf, "yes", "true", "1", None, [1], 1.5, np.float64(0.2), np.bool_(True)]))


def plan_param_ok(kind, v):
    if kind == "bool":
        return isinstance(v, (bool, np.bool_))
    if isinstance(v, (bool, np.bool_)):
        return False
    if kind in ("count", "natural"):
        return isinstance(v, int) and v >= (1 if kind == "count" else 0)
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        return False
    return v > 0 if kind == "positive" else v >= 0


@settings(max_examples=80, **SETTINGS)
@given(name=st.sampled_from(sorted(PLAN_PARAMS)), value=plan_value, seed=st.integers(0, 1000))
def test_planner_parameters(lshape, name, value, seed):
    if not plan_param_ok(PLAN_PARAMS[name], value):
        with pytest.raises(ikswitch.InvalidInputError, match=f"'{name}'"):
            plan(lshape, seed=seed, timeout=0.3, **{name: value})
        return
    r = plan(lshape, seed=seed, timeout=0.3, **{name: value})
    assert_result(lshape, r)
    if name == "plan_regrasps" and r.success:
        assert (r.plan is not None) == bool(value)


@settings(max_examples=30, **SETTINGS)
@given(name=st.sampled_from(["range", "delta", "lambda", "validity_resolution", "partial_extension"]),
       value=plan_value)
def test_projected_planner_parameters(lshape, name, value):
    ok = plan_param_ok("bool" if name == "partial_extension" else "positive", value)
    if name == "lambda":   # OMPL's manifold-walk lambda: the walk's length bound factor, > 1
        ok = ok and value > 1
    if name == "delta":    # OMPL's manifold step, also its validity resolution: a fraction below 1
        ok = ok and value < 1
    if name != "partial_extension" and isinstance(value, float) and value > 0 and math.isfinite(value):
        assume(value >= 0.01)   # a tiny step or tolerance is valid but only makes the run longer
    if not ok:
        with pytest.raises(ikswitch.InvalidInputError, match=f"'{name}'"):
            plan(lshape, timeout=0.3, planner="ompl-projected", **{name: value})
        return
    assert_result(lshape, plan(lshape, timeout=0.3, planner="ompl-projected", **{name: value}))
