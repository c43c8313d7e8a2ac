"""What the validator reads from a URDF file itself, beside what PyBullet makes of it.

* :func:`for_pybullet`: the file PyBullet is given. PyBullet resolves a mesh's
  ``package://NAME/rest`` by dropping the prefix and looking beside the URDF
  and its ancestors, which finds a ROS package only when its folder is named
  NAME and holds the URDF; the task's own resolution (its ``packages`` map, the
  package search path, :func:`ikswitch.resolve_resource`) finds more. A URDF
  with meshes is therefore handed to PyBullet as a copy whose mesh file names
  are the absolute paths that resolution gives
  (:func:`ikswitch.models.urdf_with_resolved_meshes`); one without meshes as
  it is.
* :func:`read`: per link, whether its collision geometry is meshes (PyBullet
  checks each mesh as its convex hull, inflated by a collision margin the
  validator subtracts, see :data:`MESH_MARGIN`), and the joints' ``<mimic>``
  entries (PyBullet's parser drops them) for placing the links off an arm's
  chain.
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["MESH_MARGIN", "UrdfInfo", "for_pybullet", "read"]

#: m: PyBullet's URDF importer gives the convex hull of every collision mesh
#: this collision margin, so that its closest points between a mesh and
#: anything else are that much closer than the hull (measured: a box as an OBJ
#: mesh against a sphere, tests/python/test_validate_models.py).
MESH_MARGIN = 0.001


@dataclass
class UrdfInfo:
    """``mesh_links``: links whose every collision element is a (hull-checked)
    mesh; ``mimic``: joint name -> (master joint name, multiplier, offset)."""

    mesh_links: set = field(default_factory=set)
    mimic: dict = field(default_factory=dict)


def read(path) -> UrdfInfo:
    """The URDF's mesh links and mimic joints (see :class:`UrdfInfo`)."""
    try:
        root = ET.parse(str(path)).getroot()
    except (OSError, ET.ParseError) as e:
        raise ValueError(f"validate: cannot read URDF {str(path)!r}: {e}") from None
    info = UrdfInfo()
    for link in root.iter("link"):
        collisions = link.findall("collision")
        if collisions and all(c.find("geometry/mesh") is not None and c.get("concave") is None
                              for c in collisions):
            info.mesh_links.add(link.get("name"))
    for joint in root.iter("joint"):
        m = joint.find("mimic")
        if m is not None and m.get("joint"):
            info.mimic[joint.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)),
                                             float(m.get("offset", 0.0)))
    return info


def for_pybullet(urdf, packages, out_dir) -> str:
    """The path to give PyBullet for ``urdf`` (see the module docstring): the file
    itself, or its copy with resolved mesh paths in a folder under ``out_dir``."""
    urdf = str(urdf)
    text = Path(urdf).read_text()
    if "<mesh" not in text:
        return urdf
    from ..models import urdf_with_resolved_meshes

    packages = dict(packages or {})
    key = hashlib.sha1(repr((str(Path(urdf).resolve()), sorted(packages.items()))).encode()).hexdigest()[:16]
    return urdf_with_resolved_meshes(urdf, out_dir=Path(out_dir) / key, packages=packages)
