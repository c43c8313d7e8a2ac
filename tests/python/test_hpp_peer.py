"""The HPP peer (ikswitch.peers.hpp): the conversion of HPP's path into an
ikswitch plan, its timing, the model's geometry helpers, the error when the
extra is missing, and (when pyhpp is installed) a short HPP run on the L-shape."""

import json

import numpy as np
import pytest

from ikswitch import Plan, cli, tasks, validate
from ikswitch.bench.metrics import plan_path_lengths
from ikswitch.peers import hpp
from ikswitch.peers.hpp import convert, hpp_model
from ikswitch.peers.hpp import report as report_module
from ikswitch.planner import plan

STATES = {"both": "left grasps h_left : right grasps h_right", "left": "left grasps h_left",
          "right": "right grasps h_right"}
SLICES = ([0, 6], [6, 12])
OBJECT = [12, 19]


@pytest.fixture(scope="module")
def lshape():
    # The L-shape at its goal pose, without its designated goal configuration: HPP then gets the
    # IK-switch planner's first goal combinations (several), and at its designated goal_q neither
    # HPP nor any other peer connects start and goal without a regrasp (tasks/screening/lshape.json).
    return tasks.load("lshape").replace(goal_q=None)


@pytest.fixture(scope="module")
def ikswitch_plan(lshape):
    r = plan(lshape, seed=3, timeout=30)
    assert r.success and r.plan is not None
    assert [s.kind for s in r.plan.segments].count("transit") >= 1
    return r.plan


def hpp_pieces(p: Plan, noise: float, rng) -> list:
    """The pieces the HPP worker would hand back for the path of plan ``p``: the
    configurations of its transfers and transits in HPP's layout (left joints,
    right joints, object x y z qx qy qz qw), labelled with the graph state that
    holds them; in a transit the held arm and the object carry ``noise`` (HPP's
    projection error) except at the ends shared with the neighbouring pieces."""
    pieces = []
    for seg in p.segments:
        if seg.kind in ("release", "grasp"):
            continue
        Q = np.hstack([np.asarray(q) for q in seg.joints]
                      + [np.array([hpp_model.pose_to_xyzquat(T) for T in seg.object_poses])])
        if seg.kind == "transfer":
            state = STATES["both"]
        else:
            holder = 1 - seg.arm
            state = STATES[["left", "right"][holder]]
            held = slice(*SLICES[holder])
            Q[1:-1, held] += rng.uniform(-noise, noise, Q[1:-1, held].shape)
            Q[1:-1, 12:15] += rng.uniform(-noise, noise, Q[1:-1, 12:15].shape)
        pieces.append({"state": state, "configs": Q.tolist()})
    return pieces


def test_quaternion_conversion_round_trips(rng):
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        T = hpp_model.xyzquat_to_pose(np.concatenate([rng.normal(size=3), q]))
        assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)
        back = hpp_model.xyzquat_to_pose(hpp_model.pose_to_xyzquat(T))
        assert np.allclose(back, T, atol=1e-12)
        assert np.allclose(convert.xyzquat_to_pose(hpp_model.pose_to_xyzquat(T)), T, atol=1e-12)


def test_hull_faces_of_a_box_are_its_six_sides_counter_clockwise_from_outside():
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-2, 2) for z in (-3, 3)], dtype=float)
    faces = hpp_model.hull_faces(corners)
    assert len(faces) == 6
    normals = []
    for f in faces:
        assert f.shape == (4, 3)
        n = np.cross(f[1] - f[0], f[2] - f[1])
        n /= np.linalg.norm(n)
        assert n @ (f.mean(axis=0)) > 0          # outward: away from the box centre
        assert np.allclose((f - f[0]) @ n, 0)    # planar
        normals.append(np.round(n, 9))
    assert {tuple(n) for n in normals} == {(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)}


def test_lshape_hull_has_a_pentagon_outline(lshape):
    corners = hpp_model.object_box_corners(lshape.object.urdf)
    assert corners.shape == (16, 3)
    faces = hpp_model.hull_faces(corners)
    # top and bottom (5 vertices each: the outline of the L's hull) and 5 sides
    assert sorted(len(f) for f in faces) == [4, 4, 4, 4, 4, 5, 5]


def test_arm_srdf_disables_exactly_the_pairs_fewer_than_two_joints_apart(lshape):
    text = hpp_model.arm_srdf(lshape.arms[0].urdf)
    pairs = {tuple(sorted(line.split('"')[1::2][:2])) for line in text.splitlines() if "disable_collisions" in line}
    wrist = {"link6", "ft_sensor", "gripper_base", "left_finger", "right_finger"}   # the frame of joint 6
    expected = {("base_link", "link1"), ("link1", "link2"), ("link2", "link3"), ("link3", "link4"),
                ("link4", "link5")}
    expected |= {tuple(sorted(("link5", w))) for w in wrist}
    expected |= {tuple(sorted((a, b))) for a in wrist for b in wrist if a < b}
    assert pairs == expected
    assert ("link1", "link3") not in pairs and ("link4", "link6") not in pairs


def test_conversion_rebuilds_the_segments_of_a_plan_from_its_hpp_pieces(lshape, ikswitch_plan, rng):
    noise = 2e-7
    pieces = hpp_pieces(ikswitch_plan, noise, rng)
    converted = convert.plan_from_pieces(lshape, pieces, STATES, SLICES, OBJECT)
    assert [(s.kind, s.arm) for s in converted.segments] == [(s.kind, s.arm) for s in ikswitch_plan.segments]
    for a, b in zip(converted.segments, ikswitch_plan.segments):
        # timed again by the timing stage: the same ends (the noise gone: held still at the release)
        for qa, qb in zip(a.joints, b.joints):
            assert np.abs(qa[[0, -1]] - qb[[0, -1]]).max() < 1e-9
        if a.kind == "transit":                          # the arm follows the same path
            other = 1 - a.arm
            assert np.abs(a.joints[other] - b.joints[other][0]).max() < 1e-12
        assert np.abs(a.object_poses[[0, -1]] - b.object_poses[[0, -1]]).max() < 1e-9
    assert noise / 10 < converted.stats["hpp_snap"] <= noise
    assert converted.stats["timing"]["velocity_scaling"] == lshape.params.get("velocity_scaling", 0.5)
    report = validate(lshape, converted)
    assert report.ok, str(report)
    la, lb = plan_path_lengths(converted), plan_path_lengths(ikswitch_plan)
    assert la["path_length_joint"] == pytest.approx(lb["path_length_joint"], rel=1e-3)


def test_conversion_refuses_a_real_motion_of_the_holding_arm(lshape, ikswitch_plan, rng):
    """More than HPP's projection error: the holding arm moves during a transit, which
    the timing stage, moving the transit's arm only, cannot time as a transit."""
    pieces = hpp_pieces(ikswitch_plan, 0.0, rng)
    k = next(i for i, p in enumerate(pieces) if p["state"] != STATES["both"])
    Q = np.array(pieces[k]["configs"])
    holder = 0 if pieces[k]["state"] == STATES["left"] else 1
    bump = 0.05 * np.sin(np.linspace(0, np.pi, len(Q)))       # the holding arm's J6 turns and comes back
    Q[:, SLICES[holder][0] + 5] += bump
    pieces[k]["configs"] = Q.tolist()
    with pytest.raises(ValueError, match=rf"transit of arm {1 - holder}\): arm {holder} moves by 0.05"):
        convert.plan_from_pieces(lshape, pieces, STATES, SLICES, OBJECT)


def test_conversion_names_a_state_outside_the_graph(lshape, ikswitch_plan, rng):
    pieces = hpp_pieces(ikswitch_plan, 0.0, rng)
    pieces[0]["state"] = "free"
    with pytest.raises(ValueError, match="'free'"):
        convert.plan_from_pieces(lshape, pieces, STATES, SLICES, OBJECT)


def test_unknown_or_bad_hpp_parameters_are_errors():
    with pytest.raises(ValueError, match="unknown HPP parameter 'error'"):
        hpp_model.check_params({"error": 1e-5})
    with pytest.raises(ValueError, match="'algorithm' must be one of auto, manipulation, states"):
        hpp_model.check_params({"algorithm": "rrt"})
    with pytest.raises(ValueError, match="'projector_step' must be a positive number"):
        hpp_model.check_params({"projector_step": 0})
    assert hpp_model.check_params({"max_iterations": 10})["max_iterations"] == 10


def test_hpp_parameters_that_would_do_nothing_are_errors(lshape, monkeypatch):
    monkeypatch.setattr(hpp, "hpp_library_dir", lambda: None)    # the checks come before HPP is needed
    with pytest.raises(ValueError, match="'validation_tolerance' acts only with path_validation='progressive'"):
        plan(lshape, planner="hpp", seed=0, timeout=5, validation_tolerance=0.002)
    with pytest.raises(ValueError, match="'spf_inner_timeout' acts only with the StatesPathFinder"):
        plan(lshape, planner="hpp", seed=0, timeout=5, spf_inner_timeout=5.0)    # auto runs M-RRT here
    with pytest.raises(ValueError, match="'extend_step' acts only with the ManipulationPlanner"):
        plan(tasks.load("chair"), planner="hpp", seed=0, timeout=5, extend_step=0.3)   # auto: the StatesPathFinder
    with pytest.raises(ValueError, match="'optimizer_iterations' acts only with optimizer='random_shortcut'"):
        plan(lshape, planner="hpp", seed=0, timeout=5, optimizer_iterations=10)
    text = report_module.configuration_text(hpp.DEFAULT_PARAMS, 4)
    assert "extend_step" in text and "spf_inner_timeout" not in text and "validation_tolerance" not in text
    text = report_module.configuration_text({**hpp.DEFAULT_PARAMS, "path_validation": "progressive"}, 1)
    assert "StatesPathFinder" in text and "spf_inner_timeout" in text and "extend_step" not in text


def test_missing_extra_is_an_error_naming_it(lshape, monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(hpp, "_find_pyhpp", lambda: None)
    assert not hpp.available()
    with pytest.raises(hpp.MissingExtraError, match=r"pip install 'ikswitch\[peers\]'"):
        plan(lshape, planner="hpp", seed=0, timeout=5)
    assert cli.main(["bench", "lshape", "--planner", "hpp", "--runs", "1", "--quiet", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "ikswitch[peers]" in err and "pyhpp" in err
    assert not (tmp_path / "summary.json").exists()


def test_missing_manipulation_bindings_are_named(monkeypatch, tmp_path):
    (tmp_path / "pyhpp").mkdir()
    monkeypatch.setattr(hpp, "_find_pyhpp", lambda: tmp_path / "pyhpp")
    with pytest.raises(hpp.MissingExtraError, match=r"pyhpp\.manipulation \(hpp-manipulation"):
        hpp.hpp_library_dir()


def test_auto_runs_the_states_path_finder_on_one_goal_configuration_only():
    assert hpp_model.resolve_algorithm("auto", 1) == "states"
    assert hpp_model.resolve_algorithm("auto", 4) == "manipulation"
    assert hpp_model.resolve_algorithm("manipulation", 1) == "manipulation"


def test_states_path_finder_with_several_goal_configurations_is_an_error(lshape, monkeypatch):
    monkeypatch.setattr(hpp, "hpp_library_dir", lambda: None)    # the check comes before HPP is needed
    with pytest.raises(ValueError, match="goal_configs=1"):
        plan(lshape, planner="hpp", seed=0, timeout=5, algorithm="states")


def test_goal_configurations_match_the_ikswitch_planner(lshape):
    r = plan(lshape, seed=0, timeout=10)
    assert r.stats["goal_configs"] == hpp.IKSWITCH_GOAL_CONFIGS
    spec = hpp.problem_spec(lshape, {})
    assert len(spec["goals"]) == hpp.IKSWITCH_GOAL_CONFIGS
    chair = tasks.load("chair")
    spec = hpp.problem_spec(chair, {})
    assert len(spec["goals"]) == 1
    assert np.allclose(np.concatenate(spec["goals"][0]["q"]), np.concatenate(chair.goal_q))
    json.dumps(spec)   # plain data for the worker


needs_hpp = pytest.mark.skipif(not hpp.available(), reason="HPP is not installed (pip install 'ikswitch[peers]')")


@needs_hpp
def test_hpp_solves_the_lshape_with_a_valid_plan(lshape):
    r = plan(lshape, planner="hpp", seed=1000, timeout=60)
    assert r.success, r.status
    assert r.planner == "hpp" and r.plan is not None
    report = validate(lshape, r)
    assert report.ok, str(report)
    assert r.stats["regrasps"] <= lshape.max_regrasps
    start = r.plan.segments[0]
    assert all(np.allclose(q[0], q0) for q, q0 in zip(start.joints, lshape.start_q))
    assert 0 < r.stats["planning_time"] <= r.stats["total_time"]
    assert r.stats["nodes"] >= 2


@needs_hpp
def test_hpp_with_no_regrasp_allowed_stays_in_the_two_arm_state(lshape):
    r = plan(lshape, planner="hpp", seed=1000, timeout=60, max_regrasps=0)
    assert set(r.stats["nodes_per_state"]) == {r.stats["state_names"]["both"]}
    if r.success:
        assert [s.kind for s in r.plan.segments] == ["transfer"]


@needs_hpp
def test_bench_hpp_writes_the_common_outputs_with_its_configuration(lshape, tmp_path, capsys):
    out = tmp_path / "bench"
    lshape.save(tmp_path / "lshape.yaml")
    args = ["bench", str(tmp_path / "lshape.yaml"), "--planner", "hpp", "--runs", "1", "--seed-start", "1000", "--timeout", "60",
            "--param", "projector_step=0.05", "--quiet", "--out", str(out)]
    assert cli.main(args) == 0
    for name in ("table.md", "summary.json", "runs.csv", "runs.json", "times.png", "machine.json",
                 "ompl_benchmark.log"):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    assert s["planner"] == "hpp" and s["successes"] == 1
    assert s["params"] == {**hpp.DEFAULT_PARAMS, "projector_step": 0.05}
    rec = json.loads((out / "runs.json").read_text())[0]
    assert rec["valid"] and rec["path_length_joint"] > 0 and rec["grasp_changes"] >= rec["regrasps"]
    table = (out / "table.md").read_text()
    assert "HPP configuration: auto: ManipulationPlanner (M-RRT) (4 goal configurations)" in table
    assert "rest-to-rest" in table
    log = (out / "ompl_benchmark.log").read_text()
    assert "geometric_hpp" in log and "solution length REAL" in log


def test_plan_command_names_the_missing_extra(monkeypatch, capsys):
    monkeypatch.setattr(hpp, "_find_pyhpp", lambda: None)
    assert cli.main(["plan", "lshape", "--planner", "hpp"]) == 2
    assert "ikswitch[peers]" in capsys.readouterr().err


@needs_hpp
def test_hpp_connects_the_chair_to_its_best_scoring_goal_combination_without_a_regrasp():
    # With regrasps allowed HPP may also place the chair where it does not rest in static
    # equilibrium (HPP does not check it; the validator does): IK-switch limit 0 here. The goal:
    # the chair's best-scoring goal combination, which the screening found HPP connects to the
    # start (tasks/screening/chair.json; the task designates another, which it does not).
    chair = tasks.load("chair")
    chair = chair.replace(goal_q=[q.tolist() for q in chair.ik_combinations()[0][0]])
    r = plan(chair, planner="hpp", seed=1000, timeout=60, max_regrasps=0)
    assert r.stats["hpp_algorithm"] == "states"
    assert r.success, r.status
    report = validate(chair, r)
    assert report.ok, str(report)
    assert [s.kind for s in r.plan.segments] == ["transfer"]
    final = r.plan.segments[-1]
    assert all(np.allclose(q[-1], g, atol=1e-9) for q, g in zip(final.joints, chair.goal_q))


MODEL_PROBE = r"""
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import hpp_model
spec = json.load(open(sys.argv[2]))
m = hpp_model.build(spec, sys.argv[3])
names = list(m.robot.model().names)
ix = {n: k for k, n in enumerate(names)}
out = {"margins": {}, "lower": list(m.robot.model().lowerPositionLimit), "upper": list(m.robot.model().upperPositionLimit),
       "states": m.state_names}
for e in m.graph.getTransitionNames():
    t = m.graph.getTransition(e)
    M = np.array(m.graph.getSecurityMarginMatrixForTransition(t))
    out["margins"][e] = {"state": m.graph.getContainingNode(t),
                         "arm-arm": M[ix["left/joint3"], ix["right/joint3"]],
                         "left hand-object": M[ix["left/joint6"], ix["object/root_joint"]],
                         "left arm-object": M[ix["left/joint3"], ix["object/root_joint"]],
                         "object-environment": M[ix["object/root_joint"], ix["universe"]],
                         "arm-environment": M[ix["right/joint4"], ix["universe"]],
                         "self": M[ix["left/joint2"], ix["left/joint4"]]}
json.dump(out, open(sys.argv[4], "w"))
"""


@needs_hpp
@pytest.mark.parametrize("clearance", [0.003, 0.0])
def test_hpp_model_keeps_the_tasks_clearance_and_joint_margin(lshape, tmp_path, clearance):
    import subprocess
    import sys

    assert hpp.clearance_of(lshape) == 0.0     # the task sets none: contact-free, as the validator holds v1 plans
    spec = hpp.problem_spec(lshape, {})
    spec.update(max_regrasps=1, clearance=clearance)
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    (tmp_path / "probe.py").write_text(MODEL_PROBE)
    proc = subprocess.run([sys.executable, str(tmp_path / "probe.py"), str(hpp.WORKER.parent), str(tmp_path / "spec.json"),
                           str(tmp_path / "model"), str(tmp_path / "out.json")], env=hpp.worker_environment(),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads((tmp_path / "out.json").read_text())
    both, left_holds, right_holds = (out["states"][k] for k in ("both", "left", "right"))
    loops = {m["state"]: m for e, m in out["margins"].items() if e.startswith("Loop | ")}
    c = clearance
    # both arms hold the object in the air: the clearance everywhere but the hands on the object and self pairs
    assert loops[both] == {"state": both, "arm-arm": c, "left hand-object": 0.0, "left arm-object": c,
                           "object-environment": c, "arm-environment": c, "self": 0.0}
    # one arm holds the placed object: object and support may touch, the free left hand keeps its distance
    assert loops[right_holds]["object-environment"] == 0.0 and loops[right_holds]["left hand-object"] == c
    assert loops[left_holds]["object-environment"] == 0.0 and loops[left_holds]["left hand-object"] == 0.0
    assert all(m["arm-arm"] == c and m["arm-environment"] == c for m in out["margins"].values())
    # joint bounds 1e-3 rad inside the URDF's (the IK-switch planner's limit margin)
    arm = lshape.make_arms()[0]
    margin = hpp.DEFAULT_PARAMS["joint_bound_margin"]
    assert np.allclose(out["lower"][:6], np.asarray(arm.lower) + margin, atol=1e-12)
    assert np.allclose(out["upper"][:6], np.asarray(arm.upper) - margin, atol=1e-12)
