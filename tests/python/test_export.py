"""Export of a timed plan (ikswitch.export, ``ikswitch export``): each arm's
trajectory in the layout of ROS trajectory_msgs/JointTrajectory as YAML and
JSON, the gripper events, and CSV at a chosen rate; every layout read back
and compared with the plan itself (Plan.sample)."""

import json

import numpy as np
import pytest
import yaml

from ikswitch import Plan, tasks
from ikswitch.cli import main
from ikswitch.export import (TrajectoryPlayer, read_csv, read_ros, time_from_start, to_joint_trajectory, write_csv,
                             write_ros)
from ikswitch.planner import plan


@pytest.fixture(scope="module")
def lshape_plan():
    r = plan(tasks.load("lshape"), seed=1, timeout=20)
    assert r.success, r.status
    return r.plan


def seconds(d):
    return d["sec"] + d["nanosec"] * 1e-9


def test_time_from_start():
    assert time_from_start(0.0) == {"sec": 0, "nanosec": 0}
    assert time_from_start(1.25) == {"sec": 1, "nanosec": 250_000_000}
    assert time_from_start(2.9999999999) == {"sec": 3, "nanosec": 0}


def test_joint_trajectory_layout(lshape_plan):
    p = lshape_plan
    d = p.to_joint_trajectory()
    assert d == to_joint_trajectory(p)
    assert d["format"] == "ikswitch-joint-trajectories" and d["task"] == "lshape"
    assert d["duration"] == p.duration and list(d["arms"]) == ["left", "right"]
    knots = sum(len(s) for s in p.segments) - (len(p.segments) - 1)      # each join once
    for i, (name, jt) in enumerate(d["arms"].items()):
        assert set(jt) == {"header", "joint_names", "points"}
        assert jt["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}
        assert jt["joint_names"] == p.arms[i]["joint_names"]
        assert len(jt["points"]) == knots
        for pt in jt["points"][:3] + jt["points"][-3:]:
            assert set(pt) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
            assert len(pt["positions"]) == len(pt["velocities"]) == len(pt["accelerations"]) == 6
            assert pt["effort"] == []
            assert set(pt["time_from_start"]) == {"sec", "nanosec"}
            assert isinstance(pt["time_from_start"]["sec"], int) and 0 <= pt["time_from_start"]["nanosec"] < 1e9
        t = np.array([seconds(pt["time_from_start"]) for pt in jt["points"]])
        assert t[0] == 0 and np.all(np.diff(t) > 0) and t[-1] == pytest.approx(p.duration, abs=1e-9)
        np.testing.assert_array_equal(jt["points"][0]["positions"], p.start.joints[i])
        np.testing.assert_array_equal(jt["points"][-1]["positions"], p.final.joints[i])
    # one event per release (open) and grasp (close), in the plan's order, at its segment's start
    events = d["gripper_events"]
    actions = [(k, s) for k, s in enumerate(p.segments) if s.kind in ("release", "grasp")]
    assert actions, "the plan has no IK switch"
    assert [(e["arm"], e["action"]) for e in events] == [
        (p.arms[s.arm]["name"], "open" if s.kind == "release" else "close") for _, s in actions]
    starts = p.start_times()
    for e, (k, _) in zip(events, actions):
        assert seconds(e["time_from_start"]) == pytest.approx(starts[k], abs=1e-9)
        assert (e["force"], e["duration"], e["settle"]) == (100.0, 0.5, 0.2)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_ros_round_trip(lshape_plan, tmp_path, suffix):
    """Written, read back and played as a controller plays it (quintics between the
    points): the plan's own trajectory, everywhere."""
    p = lshape_plan
    f = write_ros(p, tmp_path / f"traj{suffix}")
    text = f.read_text()
    assert "&id" not in text and "*id" not in text                 # plain YAML, no anchors or aliases
    d = yaml.safe_load(text) if suffix == ".yaml" else json.loads(text)
    assert d == read_ros(f)
    player = TrajectoryPlayer(d)
    assert player.names == ["left", "right"] and player.duration == p.duration
    t = np.linspace(0, p.duration, 3001)
    mine = p.sample(t)
    for i, (q, v, a) in enumerate(player.sample(t)):
        np.testing.assert_allclose(q, mine.joints[i], atol=1e-8)
        np.testing.assert_allclose(v, mine.velocities[i], atol=1e-6)
        np.testing.assert_allclose(a, mine.accelerations[i], atol=1e-4)
    assert [e["time"] for e in player.events] == pytest.approx([e["time"] for e in p.gripper_events()], abs=1e-9)
    (tmp_path / "other.json").write_text("{}")
    with pytest.raises(ValueError, match="not an ikswitch trajectory export"):
        read_ros(tmp_path / "other.json")


def test_csv_at_a_rate(lshape_plan, tmp_path):
    p = lshape_plan
    f = write_csv(p, tmp_path / "traj.csv", rate=50)
    header, data = read_csv(f)
    assert header[0] == "time" and header[1] == "left/joint1/position" and header[7] == "left/joint1/velocity"
    assert header[13] == "left/joint1/acceleration" and header[19] == "right/joint1/position"
    assert header[-4:] == ["left/gripper", "left/grip_force", "right/gripper", "right/grip_force"]
    t = data[:, 0]
    np.testing.assert_allclose(np.diff(t)[:-1], 0.02, atol=1e-12)
    assert t[0] == 0 and t[-1] == pytest.approx(p.duration)
    s = p.sample(t)
    for i in range(2):
        c = 1 + 18 * i
        np.testing.assert_allclose(data[:, c:c + 6], s.joints[i], atol=1e-12)
        np.testing.assert_allclose(data[:, c + 6:c + 12], s.velocities[i], atol=1e-12)
        np.testing.assert_allclose(data[:, c + 12:c + 18], s.accelerations[i], atol=1e-12)
    # each arm's gripper is open from the start of each of its releases to the start of
    # its next grasp, closed otherwise
    starts = p.start_times()
    for a in range(2):
        open_ = np.zeros(len(t), dtype=bool)
        opened = None
        for k, seg in enumerate(p.segments):
            if seg.arm == a and seg.kind == "release":
                opened = starts[k]
            elif seg.arm == a and seg.kind == "grasp":
                open_ |= (t >= opened) & (t < starts[k])
        g = -4 if a == 0 else -2
        np.testing.assert_array_equal(data[:, g], np.where(open_, 0.0, 1.0))
        np.testing.assert_array_equal(data[:, g + 1], np.where(open_, 0.0, 100.0))
    assert any(s.kind == "release" for s in p.segments)
    with pytest.raises(ValueError, match="rate must be a positive number"):
        write_csv(p, tmp_path / "x.csv", rate=0)


def test_export_command(lshape_plan, tmp_path, capsys):
    path = tmp_path / "plan.json"
    lshape_plan.save(path)
    assert main(["export", str(path)]) == 0                       # ros, YAML beside the plan
    out = tmp_path / "plan_trajectory.yaml"
    assert out.is_file() and "JointTrajectory" in capsys.readouterr().out
    assert read_ros(out)["duration"] == lshape_plan.duration
    assert main(["export", str(path), "--format", "ros", "--out", str(tmp_path / "t.json")]) == 0
    assert json.loads((tmp_path / "t.json").read_text())["arms"]["left"]["joint_names"][0] == "joint1"
    assert main(["export", str(path), "--format", "csv", "--rate", "25", "--out", str(tmp_path / "t.csv")]) == 0
    _, data = read_csv(tmp_path / "t.csv")
    assert np.diff(data[:, 0])[0] == pytest.approx(0.04)
    capsys.readouterr()
    assert main(["export", str(path), "--rate", "25"]) == 2        # --rate is for csv
    assert "--rate applies to --format csv" in capsys.readouterr().err
    assert main(["export", str(tmp_path / "missing.json")]) == 2
    assert "cannot read plan file" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["export", str(path), "--format", "csv", "--rate", "-1"])
    # a saved planning result ({"plan": ...}) exports as well
    result = tmp_path / "result.json"
    result.write_text(json.dumps({"success": True, "plan": lshape_plan.to_dict()}))
    assert main(["export", str(result), "--format", "csv", "--out", str(tmp_path / "r.csv")]) == 0
    assert Plan.load(result).duration == lshape_plan.duration
