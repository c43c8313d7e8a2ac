"""The OMPL peer: closed-chain planning with OMPL's constrained planning framework
(C++ ``planConstrained``, ``cpp/include/ikswitch/baseline/constrained_planner.hpp``),
under two planner names of :func:`ikswitch.planner.plan`:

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

__all__ = ["PARAMETERS", "STOCK", "BASELINE", "OMPL_PLANNERS", "configuration_for"]

#: The planner names served by this module.
OMPL_PLANNERS = ("ompl", "ompl-projected")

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
    "validity_resolution": "joint step (rad) of the returned path, every state checked",
    "constraint_tolerance": "projection tolerance on the constraint's residual",
    "max_projection_iterations": "Newton iterations of a projection",
}

#: OMPL as shipped: its defaults everywhere.
STOCK: dict = {}

#: The project's baseline, ``ompl-projected`` (see the module docstring for why).
BASELINE = {"space": "projected", "algorithm": "RRTConnect", "range": 0.3, "partial_extension": True}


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
    raise ValueError(f"not an OMPL planner: {planner!r}")
