"""Peer planners that ikswitch is benchmarked against (optional extras).

:mod:`ikswitch.peers.hpp`: the Humanoid Path Planner's manipulation planner
(``pip install 'ikswitch[peers]'``), as ``planner="hpp"``.
"""
