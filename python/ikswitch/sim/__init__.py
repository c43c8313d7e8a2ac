"""Execution of plans in PyBullet: section V-C of the paper, in simulation.

* :mod:`~ikswitch.sim.world`: the PyBullet scene of a task (the planner's
  URDFs, masses, friction), joint servos, grasp constraints;
* :mod:`~ikswitch.sim.ft_sensor`: the wrist F/T sensors (reading, tool-weight
  offset, filter);
* :mod:`~ikswitch.sim.compliance`: the follower's leader-follower compliance
  controller;
* :mod:`~ikswitch.sim.execute`: running a plan (:func:`execute`) with a model
  error (:class:`ModelError`) and its metrics (:class:`ExecutionResult`);
* :mod:`~ikswitch.sim.render` and :mod:`~ikswitch.sim.report`: the
  animation (GIF), the internal-force plot and the JSON report.

PyBullet is imported when a world is made, not with this package.
"""

from .compliance import ComplianceController, ComplianceGains, damped_inverse
from .execute import ExecutionConfig, ExecutionResult, ModelError, execute, load_plan
from .render import Recorder, save_gif
from .report import make_report, plot_internal_force, write_report

__all__ = [
    "ComplianceController",
    "ComplianceGains",
    "ExecutionConfig",
    "ExecutionResult",
    "ModelError",
    "Recorder",
    "damped_inverse",
    "execute",
    "load_plan",
    "make_report",
    "plot_internal_force",
    "save_gif",
    "write_report",
]
