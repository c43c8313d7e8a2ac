"""The OMPL peer: closed-chain planning with OMPL's constrained planning framework
(C++ ``planConstrained``, ``cpp/include/ikswitch/baseline/constrained_planner.hpp``),
under three planner names of :func:`ikswitch.planner.plan`:

``ompl``
    Any configuration: ``space`` (``projected``, ``atlas``, ``tangent-bundle``),
    ``algorithm`` (the OMPL planner: ``RRTConnect``, ``KPIECE1``, ``BiTRRT``, ``PRM``,
    ``LazyPRM``) and
    their parameters (:data:`PARAMETERS`). Without parameters it is OMPL as shipped
    (:data:`STOCK`): ProjectedStateSpace, RRTConnect and OMPL's defaults.
``ompl-projected``
    The project's baseline (:data:`BASELINE`): ProjectedStateSpace and RRTConnect with
    a 0.3 rad range and partial extension. OMPL's default range (20% of the joint box,
    about 4.2 rad for two arms) rarely extends; without partial extension RRTConnect
    does not extend at all on three arms (18 joints): OMPL's manifold walk towards a
    random sample never arrives there, and RRTConnect keeps nothing of a walk that
    does not arrive (measured on a 5 mm lift of three arms: 7 extensions in 1 s,
    about 3,500 projections each, none arrived; the status says so).
"""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["PARAMETERS", "STOCK", "BASELINE", "OMPL_PLANNERS", "TUNED_FILE", "configuration_for", "tuned_table",
           "tuned_configuration", "query_class_of", "geometric_plan"]

#: The planner names served by this module.
OMPL_PLANNERS = ("ompl", "ompl-projected", "ompl-tuned")

#: Every parameter of the OMPL peer (ConstrainedPlanOptions), with what it is.
PARAMETERS = {
    "space": "constrained state space: projected, atlas or tangent-bundle (OMPL's demos: PJ, AT, TB)",
    "algorithm": "the OMPL planner: RRTConnect, KPIECE1, BiTRRT, PRM or LazyPRM",
    "range": "extension range in the joint space (rad); unset: OMPL's default, rho_s on the atlas spaces",
    "delta": "manifold traversal step (rad)",
    "lambda": "largest ratio of travelled to direct distance of a manifold walk",
    "partial_extension": "keep the part walked of an extension that does not arrive (RRTConnect, BiTRRT)",
    "epsilon": "atlas: largest distance of a chart from the manifold",
    "rho": "atlas: largest chart radius",
    "alpha": "atlas: largest angle between a chart and the manifold (rad)",
    "exploration": "atlas: exploration vs refinement of chart sampling, in [0, 1)",
    "max_charts_per_extension": "atlas: charts one walk may create",
    "separate": "atlas space: separate the charts by halfspaces",
    "bias": "atlas: frontier-biased chart sampling",
    "projection_cell_size": "KPIECE1: grid cell (m) of the held object's position",
    "simplify": "OMPL's PathSimplifier on the solution",
    "simplify_time": "time budget of the simplification (s)",
    "time_parameterize": "time the path with the timing stage, as the IK-switch planner's plans are (default True in plan())",
    "validity_resolution": "joint step (rad) of the returned path, every state checked",
    "constraint_tolerance": "projection tolerance on the constraint's residual",
    "max_projection_iterations": "Newton iterations of a projection",
}

#: OMPL as shipped: its defaults everywhere.
STOCK: dict = {}

#: The project's baseline, ``ompl-projected`` (see the module docstring for why).
BASELINE = {"space": "projected", "algorithm": "RRTConnect", "range": 0.3, "partial_extension": True}


TUNED_FILE = Path(__file__).with_name("ompl_tuned.json")


def tuned_table() -> dict:
    """The contents of ``ompl_tuned.json``: ``classes`` ({class: {"params": ..., ...}}),
    ``command`` (the sweep that wrote it) and its figures."""
    try:
        return json.loads(TUNED_FILE.read_text())
    except FileNotFoundError:
        raise ValueError(f"no tuned OMPL configurations: {TUNED_FILE.name} is missing (run 'ikswitch bench "
                         "ompl-sweep --write-tuned')") from None


def query_class_of(task) -> str:
    """The query class ``ompl-tuned`` uses for a task: a same-component query's own
    class, ``three-arm`` for three or more arms, else ``two-arm``."""
    from ..tasks.queries import class_of

    cls = class_of(task.name)
    if cls is not None:
        return cls
    return "three-arm" if task.num_arms >= 3 else "two-arm"


def tuned_configuration(task, query_class: str | None = None) -> tuple:
    """``(class, params)``: the tuned configuration of the task's query class (or of
    ``query_class``)."""
    table = tuned_table()["classes"]
    if query_class is not None and query_class not in table:
        raise ValueError(f"planner parameter 'query_class': no tuned configuration for {query_class!r}; "
                         f"classes: {', '.join(sorted(table))}")
    cls = query_class if query_class is not None else query_class_of(task)
    if cls not in table:   # a class the sweep did not see
        cls = "three-arm" if task.num_arms >= 3 and "three-arm" in table else "two-arm"
    return cls, dict(table[cls]["params"])


def configuration_for(planner: str, task, params: dict) -> tuple:
    """``(configuration, label)``: the parameters the C++ planner runs with for one of
    :data:`OMPL_PLANNERS` and the user's ``params``, and a label for tables."""
    params = dict(params)
    if planner == "ompl":
        return params, "ompl"
    if planner == "ompl-projected":
        for key in ("space", "algorithm"):
            if key in params and str(params[key]).lower() != BASELINE[key].lower():
                raise ValueError(f"planner parameter {key!r}: ompl-projected is {BASELINE['space']} "
                                 f"{BASELINE['algorithm']}; use planner='ompl' for another {key}")
        return {**BASELINE, **params}, "ompl-projected"
    if planner == "ompl-tuned":
        cls, tuned = tuned_configuration(task, params.pop("query_class", None))
        return {**tuned, **params}, f"ompl-tuned ({cls})"
    raise ValueError(f"not an OMPL planner: {planner!r}")


def geometric_plan(global_path: dict) -> dict:
    """The OMPL peer's path as a geometric plan (one closed-chain transfer, waypoints
    only), the form the IK-switch planner hands to the timing stage: so both planners'
    paths are timed by the same code."""
    transfers = global_path["transfers"]
    if len(transfers) != 1 or global_path.get("regrasps"):
        raise ValueError("the OMPL peer's path is one closed-chain transfer")
    t = transfers[0]
    return {"segments": [{"kind": "transfer", "arm": None, "object_poses": t["object_poses"],
                          "joints": t["joints"], "contacts": [], "equilibrium": {}}]}
