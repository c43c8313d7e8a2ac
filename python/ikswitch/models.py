"""Where the bundled URDF models live.

The installed package carries them in ``ikswitch/urdf``; a source checkout
(editable install) finds them in the repository's ``urdf/`` folder.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path

__all__ = ["urdf_dir", "urdf_path", "acceleration_limits", "urdf_with_resolved_meshes", "installed_packages"]


def urdf_dir() -> Path:
    """The folder with the bundled models (denso_vs060.urdf, workcell.urdf, lshape.urdf, chair.urdf)."""
    env = os.environ.get("IKSWITCH_URDF_DIR")
    candidates = [Path(env)] if env else []
    here = Path(__file__).resolve().parent
    candidates += [here / "urdf", here.parent.parent / "urdf"]
    for c in candidates:
        if (c / "denso_vs060.urdf").is_file():
            return c
    raise FileNotFoundError("ikswitch: the bundled URDF models were not found (looked in: "
                            + ", ".join(str(c) for c in candidates) + ")")


def urdf_path(name: str) -> str:
    """Path of a bundled model by file name (``"chair.urdf"``) or stem (``"chair"``)."""
    if not name.endswith(".urdf"):
        name += ".urdf"
    p = urdf_dir() / name
    if not p.is_file():
        known = sorted(f.name for f in urdf_dir().glob("*.urdf"))
        raise ValueError(f"no bundled model {name!r}; known models: {', '.join(known)}")
    return str(p)


@functools.lru_cache(maxsize=None)
def _installed_packages() -> tuple:
    return tuple(_find_installed_packages().items())


def installed_packages() -> dict:
    """``{package name: folder}`` of the robot descriptions that install from PyPI, for
    ``package://NAME/...`` URIs in task files (an explicit ``packages:`` entry wins):

    * ``example-robot-data`` (the ``example-robot-data`` wheel, data under
      ``<site-packages>/cmeel.prefix/share/example-robot-data``): UR3/5/10, Panda, ...;
    * ``pybullet_data`` (inside the ``pybullet`` wheel): ``franka_panda/panda.urdf``,
      ``kuka_iiwa/model.urdf``, ...

    Only those that are installed are listed.
    """
    return dict(_installed_packages())


def _find_installed_packages() -> dict:
    import site
    import sys

    out = {}
    roots = list(dict.fromkeys([*site.getsitepackages(), site.getusersitepackages(), *sys.path]))
    for root in roots:
        d = Path(root) / "cmeel.prefix" / "share" / "example-robot-data"
        if (d / "robots").is_dir():
            out["example-robot-data"] = str(d.resolve())
            break
    try:
        import pybullet_data

        out["pybullet_data"] = str(Path(pybullet_data.getDataPath()).resolve())
    except ImportError:
        pass
    return out


def acceleration_limits(urdf: str):
    """Joint acceleration limits ``{joint: value}`` from ``<urdf stem>_limits.json`` beside a URDF, or None.

    URDF has no field for acceleration limits; the JSON file holds
    ``{"acceleration": {joint_name: value}}``.
    """
    p = Path(urdf).with_name(Path(urdf).stem + "_limits.json")
    if not p.is_file():
        return None
    try:
        acc = json.loads(p.read_text())["acceleration"]
        return {str(k): float(v) for k, v in acc.items()}
    except (ValueError, KeyError, TypeError, AttributeError) as e:
        raise ValueError(f"{p.name}: bad acceleration limits file ({e})") from None


def urdf_with_resolved_meshes(urdf: str, out_dir=None, packages=None, package_path=None) -> str:
    """A copy of a URDF whose mesh file names are absolute paths, for tools that do
    not resolve ``package://`` URIs as ikswitch does (PyBullet strips the prefix and
    looks beside the URDF). Written into ``out_dir`` (default: a new temporary
    folder); returns its path. Raises InvalidInputError naming a mesh that does not
    resolve (:func:`ikswitch.resolve_resource`)."""
    import re
    import tempfile

    from . import _core

    text = Path(urdf).read_text()
    base = str(Path(urdf).resolve().parent)

    def resolve(m):
        uri = m.group(2)
        path = _core.resolve_resource(uri, base_dir=base, packages=dict(packages or {}), package_path=package_path)
        return f"{m.group(1)}{path}{m.group(3)}"

    text = re.sub(r'(<mesh\b[^>]*\bfilename\s*=\s*")([^"]+)(")', resolve, text)
    out = Path(out_dir) if out_dir is not None else Path(tempfile.mkdtemp(prefix="ikswitch-urdf-"))
    out.mkdir(parents=True, exist_ok=True)
    p = out / Path(urdf).name
    p.write_text(text)
    return str(p)
