"""Writes the type stubs of the compiled module ``ikswitch._core`` (``_core.pyi``,
shipped in the package beside ``py.typed``) with pybind11-stubgen, a kept tool for
the purpose, rather than by hand: they are derived from the bindings' signatures
and docstrings and cannot drift from them.

The stubs are committed (a type checker or an editor reads them from a source
checkout too); ``tests/python/test_docs.py`` keeps the committed file equal to
what this module writes for the built module and checks that it declares every
public name of ``_core``. After changing the bindings run ``scripts/dev docs``
(or ``python -m ikswitch._stubs [OUT.pyi]``).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

__all__ = ["HEADER", "stubs", "write"]

HEADER = ("# Type stubs of ikswitch._core, written by pybind11-stubgen (python -m ikswitch._stubs);\n"
          "# do not edit: scripts/dev docs writes them again from the bindings.\n")


def stubs() -> str:
    """The stubs pybind11-stubgen writes for the current ``ikswitch._core``; raises
    RuntimeError with its messages when it fails or reports an error (a signature it
    cannot express, a type the bindings do not register)."""
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([sys.executable, "-m", "pybind11_stubgen", "ikswitch._core", "-o", d, "--exit-code",
                            "--numpy-array-remove-parameters"], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"pybind11-stubgen failed on ikswitch._core:\n{r.stdout}\n{r.stderr}")
        return HEADER + (Path(d) / "ikswitch" / "_core.pyi").read_text()


def write(path: str | Path | None = None) -> Path:
    """Writes :func:`stubs` to ``path`` (default: ``_core.pyi`` beside this module)."""
    out = Path(path) if path is not None else Path(__file__).with_name("_core.pyi")
    out.write_text(stubs())
    return out


if __name__ == "__main__":
    print(write(sys.argv[1] if len(sys.argv) > 1 else None))
