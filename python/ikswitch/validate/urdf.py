"""What the validator reads from a URDF file itself, beside what PyBullet makes of it.

* :func:`for_pybullet`: the file PyBullet is given, a copy of the URDF:

  - its mesh file names the absolute paths the task's own resolution gives
    (its ``packages`` map, the package search path,
    :func:`ikswitch.resolve_resource`, through
    :func:`ikswitch.models.urdf_with_resolved_meshes`). PyBullet resolves
    ``package://NAME/rest`` by dropping the prefix and looking beside the URDF
    and its ancestors, which finds a ROS package only when its folder is named
    NAME and holds the URDF.
  - its collision boxes and cylinders as convex meshes (a box its 8 corners, a
    cylinder the :data:`CYLINDER_SIDES`-sided prism around it). PyBullet gives
    every primitive a collision margin of 1 mm inside its surface and rounds
    its edges and corners by it: its distances from a box corner are up to
    (sqrt(3) - 1) mm too large (measured 0.73 mm; a finger edge 0.26 mm above the
    board read as 1.68 mm for 1.42 mm). A convex mesh keeps its corners and
    has its margin outside, where :data:`MESH_MARGIN` takes it back exactly. A
    sphere (its margin is its radius) stays as it is.
* :func:`read`: per link, whether its collision geometry is meshes (PyBullet
  checks each mesh as its convex hull, inflated by a collision margin the
  validator subtracts, see :data:`MESH_MARGIN`), its boxes as the URDF gives
  them (for the statics: pads and support contacts), and the joints'
  ``<mimic>`` entries (PyBullet's parser drops them) for placing the links off
  an arm's chain.
"""

from __future__ import annotations

import hashlib
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["CYLINDER_SIDES", "MESH_MARGIN", "UrdfInfo", "for_pybullet", "is_primitive", "read"]

#: m: PyBullet's URDF importer gives the convex hull of every collision mesh
#: this collision margin, so that its closest points between a mesh and
#: anything else are that much closer than the hull (measured: a box as an OBJ
#: mesh against a sphere, tests/python/test_validate_models.py).
MESH_MARGIN = 0.001
#: sides of the prism a cylinder is checked as: it holds the cylinder and stands
#: at most r (1 / cos(pi / 128) - 1) = 0.03 % of its radius off it (15 um at 5 cm).
CYLINDER_SIDES = 128
_PRIMITIVES = "primitives"          # the folder of the meshes written for boxes and cylinders


@dataclass
class UrdfInfo:
    """``mesh_links``: links whose every collision element is a (hull-checked)
    mesh; ``boxes``: link name -> [(pose in the link frame, full sizes)] of its
    collision boxes; ``mimic``: joint name -> (master joint name, multiplier,
    offset)."""

    mesh_links: set = field(default_factory=set)
    boxes: dict = field(default_factory=dict)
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
        for c in collisions:
            mesh = c.find("geometry/mesh")
            if mesh is not None and mesh.get("box"):            # a box of the original, written as a mesh
                size = np.array([float(v) for v in mesh.get("box").split()])
                info.boxes.setdefault(link.get("name"), []).append((_origin(c), size))
    for joint in root.iter("joint"):
        m = joint.find("mimic")
        if m is not None and m.get("joint"):
            info.mimic[joint.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)),
                                             float(m.get("offset", 0.0)))
    return info


def _origin(element) -> np.ndarray:
    """The pose of an element's ``<origin xyz rpy>`` (URDF: R = Rz(yaw) Ry(pitch) Rx(roll))."""
    from ..geometry import rpy_to_matrix

    o = element.find("origin")
    T = np.eye(4)
    if o is not None:
        T[:3, 3] = [float(v) for v in (o.get("xyz") or "0 0 0").split()]
        T[:3, :3] = rpy_to_matrix([float(v) for v in (o.get("rpy") or "0 0 0").split()])[:3, :3]
    return T


def _write_obj(path, vertices, faces) -> None:
    text = "".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in vertices)
    path.write_text(text + "".join("f " + " ".join(str(i + 1) for i in f) + "\n" for f in faces))


def _box_mesh(folder, size) -> str:
    """An OBJ of the box of full sizes ``size`` centred at the origin (one file per size)."""
    path = folder / ("box-" + "-".join(repr(float(v)) for v in size) + ".obj")
    if not path.is_file():
        h = 0.5 * np.asarray(size, dtype=float)
        v = [(sx * h[0], sy * h[1], sz * h[2]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        _write_obj(path, v, [f for a, b, c, d in quads for f in ((a, b, c), (a, c, d))])
    return str(path)


def _cylinder_mesh(folder, radius, length) -> str:
    """An OBJ of the prism of CYLINDER_SIDES sides around a cylinder along z (its
    sides' midpoints on the cylinder)."""
    path = folder / f"cylinder-{float(radius)!r}-{float(length)!r}.obj"
    if not path.is_file():
        n, r = CYLINDER_SIDES, radius / math.cos(math.pi / CYLINDER_SIDES)
        a = 2 * math.pi * (np.arange(n) + 0.5) / n
        v = [(r * math.cos(t), r * math.sin(t), z) for z in (-0.5 * length, 0.5 * length) for t in a]
        faces = [(i, (i + 1) % n, n + (i + 1) % n) for i in range(n)] + [(i, n + (i + 1) % n, n + i) for i in range(n)]
        faces += [(0, i + 1, i) for i in range(1, n - 1)] + [(n, n + i, n + i + 1) for i in range(1, n - 1)]
        _write_obj(path, v, faces)
    return str(path)


def _primitives_as_meshes(root, folder) -> None:
    """Each collision box and cylinder of the parsed URDF ``root`` replaced by its
    mesh (the box's sizes kept on the mesh element, for :func:`read`)."""
    folder.mkdir(parents=True, exist_ok=True)
    for c in root.iter("collision"):
        g = c.find("geometry")
        box, cyl = (g.find("box"), g.find("cylinder")) if g is not None else (None, None)
        if box is not None:
            size = [float(v) for v in box.get("size").split()]
            g.remove(box)
            ET.SubElement(g, "mesh", filename=_box_mesh(folder, size), box=" ".join(repr(v) for v in size))
        elif cyl is not None:
            radius, length = float(cyl.get("radius")), float(cyl.get("length"))
            g.remove(cyl)
            ET.SubElement(g, "mesh", filename=_cylinder_mesh(folder, radius, length))


def is_primitive(mesh_file) -> bool:
    """Whether a mesh file is one :func:`for_pybullet` wrote for a box or a cylinder."""
    return Path(mesh_file).parent.name == _PRIMITIVES


def for_pybullet(urdf, packages, out_dir) -> str:
    """The file to give PyBullet for ``urdf`` (see the module docstring): its copy
    in a folder under ``out_dir`` (one per URDF and package map)."""
    urdf = str(urdf)
    packages = dict(packages or {})
    key = hashlib.sha1(repr((str(Path(urdf).resolve()), sorted(packages.items()))).encode()).hexdigest()[:16]
    folder = Path(out_dir) / key
    path = folder / Path(urdf).name
    if path.is_file():
        return str(path)
    source = urdf
    if "<mesh" in Path(urdf).read_text():
        from ..models import urdf_with_resolved_meshes

        source = urdf_with_resolved_meshes(urdf, out_dir=folder / "resolved", packages=packages)
    tree = ET.parse(source)
    _primitives_as_meshes(tree.getroot(), Path(out_dir) / _PRIMITIVES)
    folder.mkdir(parents=True, exist_ok=True)
    tree.write(path)
    return str(path)
