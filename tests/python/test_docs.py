"""The documentation that is generated or checked: the API reference (pdoc, from
the docstrings; ``scripts/dev docs`` writes it to out/docs), the type stubs of the
compiled module (pybind11-stubgen, committed as ``python/ikswitch/_core.pyi``) and
the paths docs/architecture.md names."""

import ast
import importlib
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

import ikswitch
from ikswitch import _core

ROOT = Path(__file__).resolve().parents[2]
PKG = Path(ikswitch.__file__).parent

#: The package's public modules, each with its page in the reference.
MODULES = ["ikswitch", "ikswitch.planner", "ikswitch.parameters", "ikswitch.plan_format", "ikswitch.paths",
           "ikswitch.validate", "ikswitch.tasks", "ikswitch.tasks.task", "ikswitch.tasks.task_file",
           "ikswitch.timing", "ikswitch.kinematics", "ikswitch.sim", "ikswitch.bench", "ikswitch.export"]


def test_pdoc_builds_the_api_reference(tmp_path):
    """The reference builds (every public module imports; pdoc warns of nothing),
    every module has its page and the top-level API is on the package's page."""
    from ikswitch._docs import reference_modules

    out = tmp_path / "docs"
    r = subprocess.run([sys.executable, "-m", "ikswitch._docs", str(out)], capture_output=True, text=True,
                       timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    modules = reference_modules()
    assert set(MODULES) <= set(modules)
    for name in modules:
        page = out / (name.replace(".", "/") + ".html")
        assert page.is_file(), f"no page for {name}"
    index = (out / "ikswitch.html").read_text()
    for name in ikswitch.__all__:
        assert f'id="{name}"' in index or f'href="ikswitch/{name}.html"' in index, \
            f"ikswitch.{name} is not in the reference"
    planner = (out / "ikswitch" / "planner.html").read_text()
    assert "velocity_scaling" in planner and "peer_options" in planner


ROLE = re.compile(r":(?:py:)?(func|class|mod|data|meth|attr|exc|obj):`~?([^`<>]+?)`")


def _resolves(name: str, scopes: list) -> bool:
    """Whether ``name`` (a Sphinx-style target: absolute, or relative to one of
    ``scopes``, a leading dot as in Sphinx) names a module, or an attribute or a
    dataclass field of one, importing nothing that fails."""
    from ikswitch._docs import EXCLUDED

    name = name.strip().lstrip(".").rstrip("()")
    for scope in scopes:
        parts = (f"{scope}.{name}" if scope else name).split(".")
        if ".".join(parts) in EXCLUDED:
            return True
        for i in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:i]))
            except ImportError:
                continue
            for j, p in enumerate(parts[i:], i):
                fields = getattr(obj, "__dataclass_fields__", {})
                if j == len(parts) - 1 and p in fields:
                    return True
                if not hasattr(obj, p):
                    break
                obj = getattr(obj, p)
            else:
                return True
            break
    return False


def _docstrings(mod):
    """``(where, docstring, scopes)`` of a module, its classes, their methods and its functions."""
    yield mod.__name__, mod.__doc__ or "", [mod.__name__]
    for n, obj in vars(mod).items():
        if getattr(obj, "__module__", None) != mod.__name__:
            continue
        if inspect.isclass(obj):
            scopes = [f"{mod.__name__}.{n}", mod.__name__]
            yield f"{mod.__name__}.{n}", obj.__doc__ or "", scopes
            for m, f in vars(obj).items():
                f = getattr(f, "__func__", getattr(f, "fget", f))
                if callable(f) and getattr(f, "__doc__", None):
                    yield f"{mod.__name__}.{n}.{m}", f.__doc__, scopes
        elif inspect.isfunction(obj):
            yield f"{mod.__name__}.{n}", obj.__doc__ or "", [mod.__name__]


def test_every_docstring_reference_names_something():
    """Every :func:/:class:/:mod:/... reference in a docstring of a public module
    names an existing module, class, function or attribute (pdoc renders one that
    names nothing as plain text, silently)."""
    from ikswitch._docs import reference_modules

    broken = []
    for name in reference_modules():
        mod = importlib.import_module(name)
        parents = [name.rsplit(".", k)[0] for k in range(1, name.count(".") + 1)]
        for where, doc, scopes in _docstrings(mod):
            for role, target in ROLE.findall(doc):
                if not _resolves(target, scopes + parents + [""]):
                    broken.append(f"{where}: :{role}:`{target}`")
    assert not broken, "\n".join(broken)


def _stub_names(text: str) -> set:
    names = set()
    for node in ast.parse(text).body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def test_the_committed_stubs_are_complete_and_current():
    """python/ikswitch/_core.pyi declares every public name of the built module and
    is what pybind11-stubgen writes for it (regenerate: scripts/dev docs)."""
    from ikswitch._stubs import stubs

    assert (PKG / "py.typed").is_file()
    committed = (PKG / "_core.pyi").read_text()
    public = {n for n in dir(_core) if not n.startswith("_")} | {"__version__"}
    missing = public - _stub_names(committed)
    assert not missing, f"_core.pyi lacks {sorted(missing)}: regenerate with scripts/dev docs"
    assert committed == stubs(), "_core.pyi is not what pybind11-stubgen writes: regenerate with scripts/dev docs"


def test_every_path_architecture_names_exists():
    text = (ROOT / "docs" / "architecture.md").read_text()
    paths = set(re.findall(r"(?<![\w/.])((?:cpp|python|tests|benchmarks|docs|scripts)/[\w./*-]+)", text))
    assert len(paths) > 20
    for path in sorted(paths):
        path = path.rstrip(".")
        # cpp/* is both trees (headers and sources); x.* is a header and its source.
        variants = ([path.replace("cpp/*/", "cpp/include/ikswitch/"), path.replace("cpp/*/", "cpp/src/")]
                    if path.startswith("cpp/*/") else [path])
        for v in variants:
            if v in ("cpp/*",):
                continue
            assert list(ROOT.glob(v)), f"docs/architecture.md names {v}, which does not exist"


@pytest.mark.parametrize("path", ["README.md", "docs/architecture.md"])
def test_docs_name_no_removed_module(path):
    text = (ROOT / path).read_text()
    assert "ikswitch/plan.py" not in text and "ikswitch.plan import" not in text
    assert "from ikswitch.planner import plan" not in text     # the function is ikswitch.plan
