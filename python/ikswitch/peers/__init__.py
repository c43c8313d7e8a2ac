"""Peer planners that ikswitch is benchmarked against, configured as their experts would.

:mod:`ikswitch.peers.ompl`: OMPL's constrained planning over the closed-chain
constraint, as ``planner="ompl"`` (any configuration) and ``"ompl-projected"``
(the project's baseline).
:mod:`ikswitch.peers.hpp`: the Humanoid Path Planner's manipulation planner
(``pip install 'ikswitch[peers]'``), as ``planner="hpp"``.
"""
