"""ikswitch bench: files, summary against the raw runs, --jobs against serial,
the Planner Arena log, invalid plans, bad arguments, and a smoke run of the suite."""

import csv
import json
import shutil
import sqlite3
import statistics
import subprocess
import sys
from pathlib import Path

import pytest

from ikswitch import cli
from ikswitch.bench import runner
from ikswitch.validate import ValidationReport

FILES = ["table.md", "summary.json", "runs.csv", "runs.json", "times.png", "machine.json", "ompl_benchmark.log"]
ARGS = ["bench", "lshape", "--runs", "3", "--timeout", "5", "--seed-start", "2", "--quiet"]


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    assert cli.main(ARGS + ["--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def parallel(tmp_path_factory):
    out = tmp_path_factory.mktemp("parallel")
    assert cli.main(ARGS + ["--jobs", "2", "--out", str(out)]) == 0
    return out


def load_runs(out):
    return json.loads((out / "runs.json").read_text())


def test_cli_writes_every_file(serial, capsys):
    for name in FILES:
        assert (serial / name).is_file() and (serial / name).stat().st_size > 0, name
    assert (serial / "times.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = (serial / "table.md").read_text()
    assert "| IK-switch limit | success | stage-2 failures | global planning (s) | IK-switch planning (s)" in table
    assert "paper, Task 1 (L-shape)" in table and "| 2.79 |" in table
    machine = json.loads((serial / "machine.json").read_text())
    assert machine["build"]["build_type"] and machine["versions"]["numpy"] and machine["cpus"] >= 1
    s = json.loads((serial / "summary.json").read_text())
    for key in ("runs", "successes", "mean_total_s", "median_total_s", "mean_global_s", "mean_regrasp_s",
                "mean_stage2_failures", "invalid_plans", "task", "planner", "max_regrasps", "timeout_s"):
        assert key in s, key
    assert s["task"] == "lshape" and s["planner"] == "ikswitch" and s["max_regrasps"] == 1 and s["timeout_s"] == 5
    assert "ikswitch bench lshape" in s["command"] and "--runs 3" in s["command"]


def test_summary_agrees_with_raw_runs(serial):
    runs = load_runs(serial)
    s = json.loads((serial / "summary.json").read_text())
    assert [r["seed"] for r in runs] == [2, 3, 4]
    with open(serial / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["seed"]) for r in rows] == [2, 3, 4]
    for row, r in zip(rows, runs):
        assert float(row["total_time"]) == pytest.approx(r["total_time"])
        assert row["success"] == str(r["success"])
    ok = [r for r in runs if r["planner_success"] and r["valid"]]
    assert ok, "lshape should be solved within 5 s"
    assert s["runs"] == len(runs) == 3
    assert s["successes"] == len(ok)
    assert s["invalid_plans"] == sum(1 for r in runs if r["planner_success"] and not r["valid"])
    for key, name in [("total_time", "total"), ("global_time", "global"), ("regrasp_time", "regrasp")]:
        v = [r[key] for r in ok]
        assert s[f"mean_{name}_s"] == pytest.approx(sum(v) / len(v))
        assert s[f"median_{name}_s"] == pytest.approx(statistics.median(v))
    assert s["mean_stage2_failures"] == pytest.approx(sum(r["stage2_failures"] for r in ok) / len(ok))
    # Per success: the failures of every run, failed ones included.
    assert s["stage2_failures_per_success"] == pytest.approx(sum(r["stage2_failures"] for r in runs) / len(ok))
    table = (serial / "table.md").read_text()
    assert "| IK switches | stage-2 failures per success |" in table
    mean_row = next(line for line in table.splitlines() if line.startswith("| lshape, ikswitch, mean"))
    assert mean_row.rstrip(" |").split("|")[-1].strip() == f"{s['stage2_failures_per_success']:.2f}"
    for r in ok:  # every success was validated and has a timed plan
        assert r["validate_time"] is not None and r["plan_duration"] > 0 and r["plan_waypoints"] > 1
        assert r["regrasps"] <= 1


def test_jobs_match_serial(serial, parallel):
    a, b = load_runs(serial), load_runs(parallel)
    assert [r["seed"] for r in b] == [r["seed"] for r in a]
    # The seed determines the whole plan (stage 1 bit for bit, the IK switches,
    # the transits); only the times differ. Runs far from their timeouts, so no
    # timeout decides differently under load.
    for ra, rb in zip(a, b):
        for key in ("status", "success", "valid", "stage2_failures", "regrasps", "iterations", "plan_segments",
                    "plan_waypoints", "plan_duration", "global_waypoints", "global_path_digest"):
            assert ra[key] == rb[key], (ra["seed"], key)
        assert ra["global_path_digest"] is not None
    assert json.loads((parallel / "summary.json").read_text())["jobs"] == 2


def parse_ompl_log(path, conn):
    """Reads an OMPL benchmark log into sqlite following the grammar of OMPL's
    ompl_benchmark_statistics.py (readBenchmarkLog); returns the experiment id."""
    lines = Path(path).read_text().split("\n")
    it = iter(lines)
    c = conn.cursor()
    c.executescript("""CREATE TABLE IF NOT EXISTS experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name TEXT,
        totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER, version TEXT, hostname TEXT,
        cpuinfo TEXT, date TEXT, seed TEXT, setup TEXT);
        CREATE TABLE IF NOT EXISTS plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name TEXT, settings TEXT);
        CREATE TABLE IF NOT EXISTS enums (name TEXT, value INTEGER, description TEXT, PRIMARY KEY (name, value));
        CREATE TABLE IF NOT EXISTS runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER,
        plannerid INTEGER)""")

    def tokens(expect):
        t = next(it).split()
        for i, word in expect.items():
            assert t[i] == word, f"expected {word!r} at {i} in {t}"
        return t

    def block():
        assert next(it).startswith("<<<|")
        text = ""
        for line in it:
            if line.startswith("|>>>"):
                return text
            text += line + "\n"
        raise AssertionError("|>>> missing")

    version = " ".join([(t := tokens({1: "version"}))[0], t[-1]])
    name = tokens({0: "Experiment"})[-1]
    nprops = int(tokens({-2: "experiment", -1: "properties"})[0])
    expprops = {}
    for _ in range(nprops):
        entry = next(it).strip().split(" = ")
        words = entry[0].split(" ")
        expprops["".join(words[:-1]).replace("-", "_")] = (entry[1], words[-1])
    for col, (_, typ) in expprops.items():
        c.execute(f"ALTER TABLE experiments ADD {col} {typ}")
    host = tokens({0: "Running"})[-1]
    date = " ".join(tokens({0: "Starting"})[2:])
    setup, cpuinfo = block(), block()
    seed = tokens({-2: "random", -1: "seed"})[0]
    timelimit = float(tokens({-3: "seconds", -2: "per", -1: "run"})[0])
    memlimit = float(tokens({-3: "MB", -2: "per", -1: "run"})[0])
    nruns = int(tokens({-3: "runs", -2: "per", -1: "planner"})[0])
    total = float(tokens({-3: "collect", -2: "the", -1: "data"})[0])
    for _ in range(int(tokens({-2: "enum"})[0])):
        enum = next(it).split("|")
        for j, desc in enumerate(enum[1:]):
            c.execute("INSERT OR IGNORE INTO enums VALUES (?,?,?)", (enum[0], j, desc))
    cols = ["name", "totaltime", "timelimit", "memorylimit", "runcount", "version", "hostname", "cpuinfo", "date",
            "seed", "setup"] + list(expprops)
    vals = [name, total, timelimit, memlimit, nruns, version, host, cpuinfo, date, seed, setup]
    vals += [v for v, _ in expprops.values()]
    c.execute(f"INSERT INTO experiments ({','.join(cols)}) VALUES ({','.join('?' * len(vals))})", vals)
    exp_id = c.lastrowid
    for _ in range(int(tokens({-1: "planners"})[0])):
        planner = next(it)
        ncommon = int(tokens({-2: "common", -1: "properties"})[0])
        settings = "".join(next(it) + ";" for _ in range(ncommon))
        c.execute("INSERT INTO plannerConfigs VALUES (?,?,?)", (None, planner, settings))
        pid = c.lastrowid
        names = ["experimentid", "plannerid"]
        for _ in range(int(tokens({-4: "properties", -3: "for", -2: "each", -1: "run"})[0])):
            field = next(it).split()
            assert field[-1] in ("REAL", "INTEGER", "BOOLEAN", "ENUM", "TEXT"), field
            names.append("_".join(field[:-1]))
            c.execute(f"ALTER TABLE runs ADD {names[-1]} {field[-1]}")
        for _ in range(int(tokens({-1: "runs"})[0])):
            values = [None if not x or x in ("nan", "inf") else x for x in next(it).split("; ")[:-1]]
            assert len(values) == len(names) - 2, "a run line has the wrong number of values"
            c.execute(f"INSERT INTO runs ({','.join(names)}) VALUES ({','.join('?' * len(names))})",
                      [exp_id, pid] + values)
        assert next(it).strip() == ".", "a planner's data must end with '.'"
    assert all(not line.strip() for line in it), "text after the last planner"
    return exp_id


def _ompl_statistics_script():
    """OMPL's log parser when installed (Debian: ompl-demos' ompl_benchmark_statistics),
    or the file that OMPL_BENCHMARK_STATISTICS names."""
    import os

    env = os.environ.get("OMPL_BENCHMARK_STATISTICS")
    if env:
        assert Path(env).is_file(), f"OMPL_BENCHMARK_STATISTICS={env} is not a file"
        return env
    for name in ("ompl_benchmark_statistics", "ompl_benchmark_statistics.py"):
        found = shutil.which(name)
        if found:
            return found
    return None


def test_planner_arena_log_parses(serial, tmp_path):
    runs = load_runs(serial)
    conn = sqlite3.connect(":memory:")
    parse_ompl_log(serial / "ompl_benchmark.log", conn)
    c = conn.cursor()
    name, runcount, timelimit, version, task, limit = c.execute(
        "SELECT name, runcount, timelimit, version, task, regrasp_limit FROM experiments").fetchone()
    assert name == "ikswitch-lshape-ikswitch-limit1" and runcount == 3 and timelimit == 5.0
    assert version.startswith("OMPL 1.") and task == "lshape" and int(limit) == 1
    assert c.execute("SELECT name FROM plannerConfigs").fetchone()[0] == "geometric_ikswitch"
    statuses = dict(c.execute("SELECT value, description FROM enums WHERE name = 'status'").fetchall())
    assert statuses[6] == "Exact solution" and statuses[4] == "Timeout" and len(statuses) == 9
    rows = c.execute("SELECT seed, solved, correct_solution, time, global_planning_time, stage2_failures, regrasps, "
                     "status, plan_duration FROM runs ORDER BY seed").fetchall()
    assert [int(r[0]) for r in rows] == [r["seed"] for r in runs]
    for row, r in zip(rows, runs):
        assert int(row[1]) == int(r["success"])
        assert float(row[3]) == pytest.approx(r["total_time"]) and float(row[4]) == pytest.approx(r["global_time"])
        assert int(row[5]) == r["stage2_failures"] and int(row[6]) == r["regrasps"]
        if r["status"] == "solved":
            assert int(row[7]) == 6  # OMPL's "Exact solution"
        assert (row[8] is None) == (r["plan_duration"] is None)
    script = _ompl_statistics_script()
    if script:  # OMPL's own parser, when installed
        db = tmp_path / "bench.db"
        subprocess.run([sys.executable, script, str(serial / "ompl_benchmark.log"), "-d", str(db)], check=True,
                       capture_output=True)
        n = sqlite3.connect(db).execute("SELECT count(*) FROM runs").fetchone()[0]
        assert n == 3


def test_invalid_plan_counts_as_failure(monkeypatch, tmp_path, capsys):
    def reject(task, result):
        return ValidationReport(ok=False, failures=["transfer 0 waypoint 3: collision left_link4 - board"])

    monkeypatch.setattr(runner, "validate_plan", reject)
    out = tmp_path / "bad"
    code = cli.main(["bench", "lshape", "--runs", "2", "--timeout", "5", "--quiet", "--out", str(out)])
    assert code == 1
    assert "failed validation" in capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    runs = load_runs(out)
    solved = sum(r["planner_success"] for r in runs)
    assert solved >= 1 and s["invalid_plans"] == solved and s["successes"] == 0
    assert s["mean_total_s"] is None
    assert {i["seed"] for i in s["invalid"]} == {r["seed"] for r in runs if r["planner_success"]}
    assert "collision left_link4" in s["invalid"][0]["problems"][0]
    assert "INVALID plan, seed" in (out / "table.md").read_text()


def test_a_planner_error_is_a_failed_run(monkeypatch, tmp_path):
    import ikswitch.planner

    real = ikswitch.planner.plan

    def flaky(task, seed, **kw):
        if seed == 1:
            raise RuntimeError("boom")
        return real(task, seed=seed, **kw)

    monkeypatch.setattr(ikswitch.planner, "plan", flaky)
    result = runner.run_benchmark(runner.BenchConfig("lshape", runs=2, timeout=5), progress=False)
    bad = result.records[1]
    assert bad["seed"] == 1 and bad["status"] == "error: RuntimeError: boom" and not bad["success"]
    assert result.records[0]["success"]
    from ikswitch.bench import write_outputs

    s = write_outputs(result, tmp_path / "o")
    assert s["statuses"] == {"solved": 1, "error": 1} and s["successes"] == 1
    conn = sqlite3.connect(":memory:")
    parse_ompl_log(tmp_path / "o" / "ompl_benchmark.log", conn)
    assert conn.execute("SELECT status FROM runs WHERE seed = 1").fetchone()[0] in (7, "7")  # OMPL's "Crash"


@pytest.mark.parametrize("extra, message", [
    (["lshape", "--runs", "-1"], "--runs: must be a positive integer"),
    (["lshape", "--runs", "0"], "--runs: must be a positive integer"),
    (["lshape", "--timeout", "0"], "--timeout: must be a positive number"),
    (["lshape", "--timeout", "nan"], "--timeout: must be a positive number"),
    (["lshape", "--jobs", "0"], "--jobs: must be a positive integer"),
    (["lshape", "--seed-start", "-3"], "--seed-start: must be a non-negative integer"),
    (["lshape", "--planner", "rrt"], "invalid choice: 'rrt'"),
])
def test_bad_arguments_exit_2(extra, message, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["bench"] + extra)
    assert e.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("extra, message", [
    (["no-such-task"], "no built-in task or task file 'no-such-task'"),
    (["query:nope"], "no same-component query 'nope'"),
    (["lshape", "--planner", "ompl-projected", "--max-regrasps", "1"], "plans without regrasps"),
    (["lshape", "--param", "no_such_param=1"], "unknown planner parameter 'no_such_param'"),
    (["lshape", "--runs-limit0", "2"], "--runs-limit0: only for 'ikswitch bench suite'"),
    (["suite", "--planner", "ikswitch"], "--planner: not for 'ikswitch bench suite'"),
])
def test_bad_input_is_a_clear_error(extra, message, tmp_path, capsys):
    code = cli.main(["bench"] + extra + ["--runs", "1", "--timeout", "1", "--quiet", "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err
    assert "ikswitch bench: error:" in err and message in err


def test_config_checks():
    with pytest.raises(ValueError, match="runs must be a positive integer"):
        runner.BenchConfig("lshape", runs=0).check()
    with pytest.raises(ValueError, match="timeout must be a positive number"):
        runner.BenchConfig("lshape", timeout=float("inf")).check()
    with pytest.raises(ValueError, match="unknown planner"):
        runner.BenchConfig("lshape", planner="prm").check()
    assert runner.BenchConfig("lshape", planner="ompl-projected").planner_params() == {}
    assert runner.BenchConfig("lshape", planner="ompl-projected", params={"range": 0.5}).planner_params() == {
        "range": 0.5}
    for planner in ("ompl", "ompl-projected"):
        assert runner.BenchConfig("lshape", planner=planner).switch_limit(None) == 0
        with pytest.raises(ValueError, match="plans without regrasps"):
            runner.BenchConfig("lshape", planner=planner, max_regrasps=2).check()


def test_suite_smoke(tmp_path, capsys):
    out = tmp_path / "suite"
    code = cli.main(["bench", "suite", "--runs", "1", "--timeout", "5", "--runs-limit0", "1", "--timeout-limit0",
                     "0.3", "--query-runs", "1", "--query-timeout", "5", "--queries", "lshape-a", "three-arm-1",
                     "--quiet", "--out", str(out)])
    assert code == 0
    page = (out / "RESULTS.md").read_text()
    assert "--timeout-limit0 0.3" in page and "## Same-component queries" in page and "paper, Task 2 (chair)" in page
    assert "--queries lshape-a three-arm-1" in page
    suite = json.loads((out / "suite.json").read_text())
    parts = suite["parts"]
    assert len(parts) == 2 + 4 + 2 * 4
    for folder, s in parts.items():
        for name in FILES:
            assert (out / folder / name).is_file(), (folder, name)
    for t in ("lshape", "chair"):
        for planner in ("ikswitch", "ompl-tuned"):
            s = parts[f"limit0/{t}-{planner}"]
            assert s["runs"] == 1 and s["max_regrasps"] == 0 and s["timeout_s"] == 0.3
        # (The tuned OMPL peer can connect the L-shape's start to an IK combination of its
        # goal pose without an IK switch in a tenth of a second: RESULTS.md.)
        assert parts[f"limit0/{t}-ikswitch"]["successes"] == 0
    # Raw against raw, post-processed against post-processed, the configuration that ran named.
    assert parts["queries/lshape-a-ikswitch-raw"]["params"] == {"shortcut_attempts": 0}
    assert parts["queries/lshape-a-ompl-tuned-simplified"]["params"] == {"simplify": True}
    for q in ("lshape-a", "three-arm-1"):
        for v in ("ikswitch-raw", "ompl-tuned", "ikswitch", "ompl-tuned-simplified"):
            assert parts[f"queries/{q}-{v}"]["successes"] == 1, (q, v)
    [c] = parts["queries/lshape-a-ompl-tuned"]["configurations"]
    assert c.startswith("ompl-tuned (tracked): space=") and "simplify=0" in c
    [c] = parts["queries/three-arm-1-ompl-tuned-simplified"]["configurations"]
    assert c.startswith("ompl-tuned (three-arm): space=") and "simplify=1" in c
    assert "| lshape-a | tracked | raw | ikswitch | 1/1 |" in page
    assert "| three-arm | post-processed | 1/1 | 1/1 |" in page
    assert parts["reference/chair"]["max_regrasps"] == 3
