"""A non-editable install: the wheel that ``pip install .`` builds carries the
compiled module, every bundled model and every built-in task, and the installed
package plans, validates and runs its demo from a folder with no source tree or
build tree in sight."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    # The build has a folder of its own (kept between runs, so a second run is
    # incremental) apart from the editable install's; no build isolation: the
    # build requirements are already in this environment.
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                    "-C", "build-dir=build/wheel-test", "-w", str(out), str(ROOT)],
                   cwd=ROOT, check=True, capture_output=True, text=True, timeout=1800)
    wheels = list(out.glob("ikswitch-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def test_wheel_contains_module_models_and_tasks(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert any(n.startswith("ikswitch/_core") and n.endswith(".so") for n in names)
    # Every model and limits file of urdf/ and every task file of the source tree.
    models = {p.name for p in (ROOT / "urdf").iterdir() if p.suffix in (".urdf", ".json")}
    tasks = {p.name for p in (ROOT / "python" / "ikswitch" / "tasks").glob("*.yaml")}
    assert models and tasks
    for m in sorted(models):
        assert f"ikswitch/urdf/{m}" in names, m
    for t in sorted(tasks):
        assert f"ikswitch/tasks/{t}" in names, t
    assert "ikswitch/cli.py" in names
    # The type information: the stubs of the compiled module and the PEP 561 marker.
    assert "ikswitch/_core.pyi" in names and "ikswitch/py.typed" in names
    # No generated or development files.
    assert not any("__pycache__" in n or n.endswith(".pyc") for n in names)


def _installed(wheel: Path, where: Path) -> Path:
    """A new virtual environment with the wheel installed; the dependencies come
    from this environment's site-packages (named in a .pth file, which does not
    run the editable install's own .pth hook)."""
    env = where / "venv"
    venv.EnvBuilder(with_pip=False).create(env)
    py = env / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    Path(site, "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "-q", str(wheel)],
                   check=True, capture_output=True, text=True, timeout=600)
    return env


def test_installed_wheel_works_from_any_folder(wheel, tmp_path):
    env = _installed(wheel, tmp_path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run_env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "IKSWITCH_URDF_DIR")}
    run_env["MPLBACKEND"] = "Agg"

    def run(*args, timeout=300):
        return subprocess.run(list(args), cwd=elsewhere, env=run_env, capture_output=True, text=True,
                              timeout=timeout)

    probe = run(str(env / "bin" / "python"), "-c",
                "import ikswitch, pathlib; print(ikswitch.__file__); print(ikswitch.urdf_dir()); "
                "print(len(ikswitch.tasks.names()))")
    assert probe.returncode == 0, probe.stderr
    module, urdf, n_tasks = probe.stdout.split()
    # The installed copy, with its own models, not the source tree's.
    assert Path(module).resolve().is_relative_to(env.resolve()), module
    assert Path(urdf).resolve().is_relative_to(env.resolve()), urdf
    assert int(n_tasks) >= 2

    planned = run(str(env / "bin" / "ikswitch"), "plan", "chair", "--seed", "1", "--timeout", "30",
                  "--out", "plan.json")
    assert planned.returncode == 0, planned.stdout + planned.stderr
    assert "SUCCESS" in planned.stdout and "validated" in planned.stdout, planned.stdout
    assert (elsewhere / "plan.json").is_file()

    demo = run(str(env / "bin" / "ikswitch"), "demo", "--out", "demo", timeout=900)
    assert demo.returncode == 0, demo.stdout[-2000:] + demo.stderr[-2000:]
    for f in ("chair_flip.gif", "internal_force.png", "report.json"):
        assert (elsewhere / "demo" / f).is_file(), f
