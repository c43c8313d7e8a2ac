"""Static equilibrium of a placed object: its support contacts, the grasps that
still hold it, and a linear program solved by HiGHS (``scipy.optimize.linprog``;
the planner's own check is a different LP, solved by Clp).

Friction model
--------------
Coulomb friction at point contacts, each cone ``|f_t| <= mu f_n`` replaced by
the pyramid of :data:`CONE_EDGES` edges *inscribed* in it (tangential forces up
to ``mu cos(pi / CONE_EDGES)``, 99.8 % of ``mu``, in every direction). An LP
cannot hold the exact (quadratic) cone; an inscribed pyramid keeps the check
conservative, so a release it accepts is in equilibrium under the exact cones
too, and with 48 edges it rejects only loads within 0.2 % of the friction
limit. When it rejects one, the circumscribed pyramid (tangential forces up to
``mu / cos(pi / CONE_EDGES)``) is tried as well, to tell such a marginal case
("within the approximation") from a certain one. The planner linearises its
cones with 8 edges (92 % of ``mu``).

Contacts
--------
* Supports: the corners of the object's boxes and the vertices of its meshes'
  hulls (as PyBullet reads the object's URDF) within :data:`SUPPORT_TOLERANCE`
  of a support plane of the task and inside its extents; normal the
  support's, friction the support's.
* A holding arm: a parallel grip at ``object_pose @ grasp``. Each finger pad
  is a line contact: two points at ``+-l`` along TCP x (``l`` the finger's half
  extent along TCP x, from the arm's finger links: their boxes, or their
  meshes' inner faces; 0, a single point, for other shapes), on the object's surface along TCP ``+y`` and ``-y`` (ray-box
  intersection with the box holding the TCP; for a TCP in none of the boxes,
  where a ray from outside the object along TCP -y, resp. +y, through the TCP
  first meets it, in PyBullet). The two fingers squeeze with the
  same force ``s``, split freely between the two points of a pad (a pad can
  press harder at one end), ``0 <= s <=`` the grip bound; each point's friction
  force lies in its pyramid (finger friction ``task.params["finger_friction"]``,
  default the registry's, :mod:`ikswitch.validate.params`).

The LP: the contact forces cancel gravity (``-m g``, at the task object's
centre of mass) and its moment; minimise the total grip force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

__all__ = ["CONE_EDGES", "ObjectShape", "SUPPORT_TOLERANCE",
           "grasp_half_widths", "static_equilibrium", "support_contacts"]

CONE_EDGES = 48                 # edges of each friction pyramid
SUPPORT_TOLERANCE = 1e-4        # m: a corner this close to a support plane touches it
GRAVITY = np.array([0.0, 0.0, -9.81])
_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


@dataclass
class ObjectShape:
    """The object as the statics see it: ``boxes`` (name, pose in the object frame,
    full sizes), ``vertices`` (k, 3) of its meshes' hulls in the object frame, and
    ``ray(origin, direction)``: the distance from ``origin`` (object frame) back
    along ``-direction`` to where a ray coming from outside the object along
    ``-direction`` first meets it (None: it misses), or None without meshes."""

    boxes: list
    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    ray: Optional[Callable] = None


def object_corners(shape: ObjectShape) -> tuple:
    """(names, points (k, 3) in the object frame): the corners of the object's boxes
    (8 each) and its mesh vertices."""
    names, pts = [], []
    for name, L, size in shape.boxes:
        pts.append((0.5 * _SIGNS * size) @ L[:3, :3].T + L[:3, 3])
        names += [name] * 8
    pts.append(np.asarray(shape.vertices, dtype=float).reshape(-1, 3))
    names += ["mesh"] * len(pts[-1])
    return names, np.concatenate(pts)


def support_contacts(task, object_pose, shape: ObjectShape, tolerance: float = SUPPORT_TOLERANCE) -> list:
    """The support contacts of the object at ``object_pose``: the corners of its
    boxes and its mesh vertices within ``tolerance`` (m) of a support plane of the task and inside
    the support's extents, as dicts ``point`` (world), ``normal`` (the support's,
    into the object), ``friction`` (the support's) and ``support`` (its name).
    Coincident corners are listed once."""
    T = np.asarray(object_pose, dtype=float)
    _, P = object_corners(shape)
    P = P @ T[:3, :3].T + T[:3, 3]
    out = []
    for s in task.supports:
        S = np.asarray(s.pose, dtype=float)
        local = (P - S[:3, 3]) @ S[:3, :3]
        inside = np.all(np.abs(local[:, :2]) <= np.asarray(s.half_extents) + 1e-9, axis=1)
        for p in P[inside & (np.abs(local[:, 2]) <= tolerance)]:
            if any(np.abs(c["point"] - p).max() < 1e-9 for c in out):
                continue
            out.append({"point": p.copy(), "normal": S[:3, 2].copy(), "friction": float(s.friction),
                        "support": s.name})
    return out


def _exit_distance(p, d, size) -> float:
    """Distance along the unit ray p + t d (t > 0) to the surface of an origin-centred
    box of full sizes ``size`` that contains p."""
    t = math.inf
    for k in range(3):
        if abs(d[k]) > 1e-12:
            t = min(t, ((0.5 if d[k] > 0 else -0.5) * size[k] - p[k]) / d[k])
    return t


def grasp_half_widths(task, shape: ObjectShape) -> list:
    """Per arm, ``(w_plus, w_minus)``: the distances (m) from the TCP to the object
    surface along TCP +y and -y (where the pads close), in the box that holds the
    TCP, else where rays from outside the object meet it (``shape.ray``); None
    when neither finds the surface."""
    out = []
    for G in task.grasps:
        G = np.asarray(G, dtype=float)
        found = None
        for _, L, size in shape.boxes:
            R = L[:3, :3].T
            p = R @ (G[:3, 3] - L[:3, 3])
            if np.all(np.abs(p) <= 0.5 * size + 1e-9):
                d = R @ G[:3, 1]
                found = (_exit_distance(p, d, size), _exit_distance(p, -d, size))
                break
        if found is None and shape.ray is not None:
            w = (shape.ray(G[:3, 3], G[:3, 1]), shape.ray(G[:3, 3], -G[:3, 1]))
            found = None if None in w else w
        out.append(found)
    return out


def _tangents(n):
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def _pyramid(n, t1, t2, mu):
    """(3, CONE_EDGES) generators n + mu (cos a t1 + sin a t2): unit normal part."""
    a = 2.0 * np.pi * np.arange(CONE_EDGES) / CONE_EDGES
    return n[:, None] + mu * (np.outer(t1, np.cos(a)) + np.outer(t2, np.sin(a)))


class _Lp:
    """Columns of generator weights (>= 0) and grip forces; 6 wrench rows plus the pad rows."""

    def __init__(self, com):
        self.com = com
        self.cols = []           # (3, k) force generators per block
        self.points = []         # application point per block
        self.grips = []          # (column index, bound)
        self.pads = []           # (grip column, [block indices])

    def n_cols(self) -> int:
        return sum(g.shape[1] for g in self.cols)

    def block(self, gens, point) -> int:
        self.cols.append(gens)
        self.points.append(np.asarray(point, dtype=float))
        return len(self.cols) - 1

    def matrices(self):
        offsets = np.cumsum([0] + [g.shape[1] for g in self.cols])
        n = int(offsets[-1]) + len(self.grips)
        W = np.zeros((6, n))
        for b, (gens, p) in enumerate(zip(self.cols, self.points)):
            W[:3, offsets[b]:offsets[b + 1]] = gens
            W[3:, offsets[b]:offsets[b + 1]] = np.cross(p - self.com, gens.T).T
        pads = np.zeros((len(self.pads), n))
        for r, (g, blocks) in enumerate(self.pads):
            for b in blocks:
                pads[r, offsets[b]:offsets[b + 1]] = 1.0
            pads[r, int(offsets[-1]) + g] = -1.0
        return W, pads, offsets


def _solve(mass, com, contacts, grasps, mu_scale=1.0, grip_bounded=True):
    """The LP; grasps: (tcp pose, w_plus, w_minus, pad half length, friction, grip bound)."""
    from scipy.optimize import linprog

    lp = _Lp(com)
    for c in contacts:
        n = np.asarray(c["normal"], dtype=float)
        lp.block(_pyramid(n, *_tangents(n), c["friction"] * mu_scale), c["point"])
    for g, (tcp, wp, wm, half, mu, bound) in enumerate(grasps):
        x, y, z, o = tcp[:3, 0], tcp[:3, 1], tcp[:3, 2], tcp[:3, 3]
        lp.grips.append((g, bound))
        for w, inward in ((wp, -y), (-wm, y)):
            ends = (o + w * y + half * x, o + w * y - half * x) if half > 0 else (o + w * y,)
            lp.pads.append((g, [lp.block(_pyramid(inward, x, z, mu * mu_scale), p) for p in ends]))
    W, pads, offsets = lp.matrices()
    weight = mass * -GRAVITY
    b_eq = np.concatenate([weight, np.zeros(3), np.zeros(len(pads))])
    cost = np.zeros(W.shape[1])
    cost[int(offsets[-1]):] = 1.0
    bounds = [(0.0, None)] * int(offsets[-1]) + [(0.0, b if grip_bounded else None) for _, b in lp.grips]
    res = linprog(cost, A_eq=np.vstack([W, pads]), b_eq=b_eq, bounds=bounds, method="highs")
    if res.status != 0 or res.x is None:
        return None, res
    residual = float(np.abs(W @ res.x - b_eq[:6]).max())
    if residual > 1e-6 * (1.0 + mass * 9.81):
        return None, res
    x = res.x
    forces = [lp.cols[b] @ x[offsets[b]:offsets[b + 1]] for b in range(len(lp.cols))]
    return {"support_forces": forces[:len(contacts)], "finger_forces": forces[len(contacts):],
            "grip_forces": x[int(offsets[-1]):].tolist(), "residual": residual}, res


def static_equilibrium(task, object_pose, holding, contacts, shape: ObjectShape, pad_half_lengths,
                       grip_bounds=None) -> dict:
    """Is the object at ``object_pose`` in static equilibrium on ``contacts`` (see
    :func:`support_contacts`), held by the arms ``holding`` (indices)? Mass and
    centre of mass from ``task.object``; ``grip_bounds[i]`` the most arm i can
    squeeze (default ``task.params["max_grip_force"]``). Returns ``feasible``,
    ``support_forces`` (one per contact), ``finger_forces`` (per holding arm, the
    points of its +y pad then of its -y pad), ``grip_forces`` (the least total
    grip), ``residual`` and ``reason`` (why not, when infeasible)."""
    T = np.asarray(object_pose, dtype=float)
    mass = float(task.object.mass)
    com = T[:3, :3] @ np.asarray(task.object.com, dtype=float) + T[:3, 3]
    from .params import value

    fmax, mu = value(task, "max_grip_force"), value(task, "finger_friction")
    widths = grasp_half_widths(task, shape)
    holding = [int(i) for i in holding]
    missing = [i for i in holding if widths[i] is None]
    if missing:
        return {"feasible": False, "support_forces": [], "finger_forces": [], "grip_forces": [], "residual": None,
                "reason": f"the fingers of arm {task.arms[missing[0]].name!r} closing along its TCP's y axis "
                          "find no surface of the object, so where they touch is not known"}
    if not contacts and not holding:
        return {"feasible": mass == 0.0, "support_forces": [], "finger_forces": [], "grip_forces": [],
                "residual": None, "reason": "" if mass == 0.0 else _why_not(mass, com, [], [], [])}
    bounds = {i: fmax for i in holding} if grip_bounds is None else {i: float(grip_bounds[i]) for i in holding}
    grasps = [(T @ np.asarray(task.grasps[i], dtype=float), widths[i][0], widths[i][1], pad_half_lengths[i], mu,
               bounds[i]) for i in holding]
    out, _ = _solve(mass, com, contacts, grasps)
    if out is not None:
        return {"feasible": True, "reason": "", **out}
    return {"feasible": False, "support_forces": [], "finger_forces": [], "grip_forces": [], "residual": None,
            "reason": _why_not(mass, com, contacts, grasps, [task.arms[i].name for i in holding])}


def _why_not(mass, com, contacts, grasps, names) -> str:
    """Why the inscribed-pyramid LP is infeasible, from three more LPs."""
    if not contacts and not grasps:
        return "no support contact and no holding arm: nothing balances gravity"
    outer, _ = _solve(mass, com, contacts, grasps, mu_scale=1.0 / math.cos(math.pi / CONE_EDGES))
    if outer is not None:
        return (f"feasible only within the {100 * (1 - math.cos(math.pi / CONE_EDGES)):.1f} % approximation of "
                "the friction cones: at the friction limit")
    free, _ = _solve(mass, com, contacts, grasps, grip_bounded=False)
    if free is not None:
        need = ", ".join(f"{f:.3g} N (arm {n!r}, bound {g[5]:.3g} N)" for f, n, g in zip(free["grip_forces"], names,
                                                                                       grasps) if f > g[5] + 1e-9)
        return f"the grip forces it needs exceed the grip bounds: {need}"
    return ("no contact forces within the friction cones balance gravity, whatever the grip force "
            f"({len(contacts)} support contact(s), {len(grasps)} holding arm(s))")
