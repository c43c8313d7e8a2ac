# Type stubs of ikswitch._core, written by pybind11-stubgen (python -m ikswitch._stubs);
# do not edit: scripts/dev docs writes them again from the bindings.
"""
ikswitch C++ core: kinematics, inverse kinematics and collision checking
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Arm', 'ClosedChainSystem', 'CollisionWorld', 'InvalidInputError', 'RigidBody', 'SEGMENT_TIMING_DEFAULTS', 'TimingError', 'UnsupportedModelError', 'build_info', 'check_static_equilibrium', 'grasp_contact_model', 'package_search_path', 'placement_candidates', 'placement_equilibrium', 'plan_constrained', 'plan_ikswitch', 'planner_parameters', 'quintic_interval_extrema', 'resolve_resource', 'time_segment', 'track']
class InvalidInputError(ValueError):
    pass
class UnsupportedModelError(ValueError):
    pass
class RigidBody:
    """
    A rigid body (object or environment) read from a URDF with fixed joints only.
    
    RigidBody.from_urdf(path, *, mesh_collision=None, packages=None, package_path=None, density=None)
      mesh_collision: "bvh" (meshes as given; the default) or "convex" (one hull per mesh).
      packages, package_path: where package:// URIs point (see resolve_resource).
      density: kg/m^3; links without <inertial> get the mass properties of their closed
               collision geometry at this density (a mesh must be a closed surface).
    """
    @staticmethod
    def from_urdf(path: typing.Any, *, mesh_collision: typing.Any = None, packages: typing.Any = None, package_path: typing.Any = None, density: typing.Any = None) -> RigidBody:
        ...
    @property
    def com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @property
    def mass(self) -> float:
        ...
    @property
    def mesh_collision(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def root_link(self) -> str:
        ...
    @property
    def shapes(self) -> list:
        ...
class Arm:
    """
    A serial arm read from a URDF chain.
    
    Arm(urdf_path, base_link, tip_link, base_pose=None, acceleration_limits=None, expected_dof=None, *,
        redundancy=None, mesh_collision=None, packages=None, package_path=None, joint_positions=None,
        acceleration_time=None)
      base_pose: 4x4 world pose of the base link (identity by default).
      acceleration_limits: one value per joint, or a dict {joint name: value}.
      acceleration_time: without acceleration_limits, each joint's velocity limit divided by this (s:
        full speed from rest in that time); None: no acceleration limits.
      expected_dof: when given, a chain with another number of joints is an error.
      redundancy: 7-joint arms only: how ik() resolves the redundancy, a dict
        {"joint": name, "samples": n} or {"joint": name, "values": [...]}: the joint is
        held at each value (default: the centres of 8 equal cells of its range) and the
        other six are solved in every branch. Default joint: the first of joints 3, 7,
        1, 5, 2, 4, 6 whose holding leaves a closed form (iiwa: 3, Panda: 7), else 3.
      mesh_collision: "bvh" (meshes as given; the default) or "convex" (one hull per mesh).
      packages, package_path: where package:// URIs point (see resolve_resource).
      joint_positions: {joint: value} for movable joints off the chain (gripper fingers);
                       others stand at 0 clamped into their limits, mimic joints follow their master.
    """
    def __init__(self, urdf_path: str, base_link: str, tip_link: str, base_pose: typing.Any = None, acceleration_limits: typing.Any = None, expected_dof: typing.Any = None, *, redundancy: typing.Any = None, mesh_collision: typing.Any = None, packages: typing.Any = None, package_path: typing.Any = None, joint_positions: typing.Any = None, acceleration_time: typing.Any = None) -> None:
        ...
    def diff_ik(self, T: typing.Any, q0: typing.Any, max_iterations: typing.SupportsInt | typing.SupportsIndex = 8, tolerance_sq: typing.SupportsFloat | typing.SupportsIndex = 1e-07, damping: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> dict:
        """
        Damped least-squares iterations from q0 towards T; returns a dict (status, q, error_sq, iterations, limit_joint).
        """
    def fk(self, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        World pose (4x4) of the tip.
        """
    def fk_batch(self, qs: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Tip poses of an (m, n) batch: an (m, 4, 4) array.
        """
    def frame_poses(self, q: typing.Any) -> list:
        """
        World poses of the base frame and of the frame after each joint.
        """
    def ik(self, T: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Every IK solution of a world tip pose within the limits: an (m, n) array (m = 0 when unreachable).
        """
    def ik_analytic(self, T: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        The closed-form solver alone (raises UnsupportedModelError for other arms).
        """
    def ik_at(self, T: typing.Any, value: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        7-joint arms: every IK solution with the redundancy joint at `value`: an (m, 7) array.
        """
    def ik_batch(self, Ts: typing.Any) -> list:
        """
        IK of an (m, 4, 4) batch: a list of (k_i, n) arrays.
        """
    def ik_numeric(self, T: typing.Any, restarts: typing.SupportsInt | typing.SupportsIndex = 64, seed: typing.SupportsInt | typing.SupportsIndex = 1) -> numpy.typing.NDArray[numpy.float64]:
        """
        The multi-start numeric solver alone (deduplicated, within limits).
        """
    def ik_score(self, q: typing.Any) -> float:
        """
        (q_upper - q)^T (q - q_lower): larger is farther from the limits.
        """
    def jacobian(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Geometric Jacobian (6 x n) at the tip, world axes, rows (v; w).
        """
    def jacobian_batch(self, qs: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Jacobians of an (m, n) batch: an (m, 6, n) array.
        """
    def with_base_pose(self, base_pose: typing.Any) -> Arm:
        """
        The same arm at another base pose.
        """
    def with_mesh_collision(self, mode: str) -> Arm:
        """
        The same arm with its meshes checked as "bvh" or "convex".
        """
    def with_redundancy(self, redundancy: typing.Any) -> Arm:
        """
        The same arm with other redundancy options (see the class docstring; None: the defaults).
        """
    def within_limits(self, q: typing.Any, tol: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> bool:
        ...
    @property
    def acceleration_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def analytic_ik_reason(self) -> str:
        ...
    @property
    def base_link(self) -> str:
        ...
    @property
    def base_pose(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def has_analytic_ik(self) -> bool:
        ...
    @property
    def ik_method(self) -> str:
        """
        Which solver ik() uses, in words.
        """
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def link_shapes(self) -> list:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def mesh_collision(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def redundancy(self) -> typing.Any:
        """
        7-joint arms: the redundancy in force, {'joint', 'samples', 'values'}; None otherwise.
        """
    @property
    def redundancy_joint(self) -> int:
        """
        Index of the joint held by ik() (-1 unless the arm has 7 joints).
        """
    @property
    def tip_link(self) -> str:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def velocity_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class CollisionWorld:
    """
    Collision checking (FCL) of arms, one grasped object and a static environment.
    
    CollisionWorld(arms, object_urdf=None, environment=(), arm_names=None, grasp_links=None, allowed_pairs=(),
                   clearance=0.0, self_clearance=0.0)
      object_urdf: a URDF path or a RigidBody (RigidBody.from_urdf, to choose how it is read).
      environment: URDF paths or RigidBody objects, or (either, 4x4 pose) pairs.
      grasp_links: links allowed to touch the object while their arm holds it
                   (default: left_finger, right_finger).
      allowed_pairs: (name, name) pairs never checked; a name is a body ("left/link3")
                     or an owner ("left", "object", "env").
      clearance: bodies of different groups (arms, object, environment) closer than this (m)
                 collide. A query may give its own.
      self_clearance: two links of one arm closer than this (m) collide (0: in contact only).
    Queries take holding (one flag per arm), object_environment, clearance (m; None: the world's)
    and resting_on (environment body names the object may touch).
    """
    def __init__(self, arms: collections.abc.Sequence[Arm], object_urdf: typing.Any = None, environment: typing.Any = (), arm_names: typing.Any = None, grasp_links: typing.Any = None, allowed_pairs: typing.Any = (), clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0, self_clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def checked_pairs(self, holding: typing.Any = None, object_environment: bool = True) -> list:
        ...
    def collisions(self, qs: typing.Any, object_pose: typing.Any = None, holding: typing.Any = None, object_environment: bool = True, clearance: typing.Any = None, resting_on: typing.Any = ()) -> list:
        """
        Every colliding pair (closer than the clearance) as (body_a, body_b, kind).
        """
    def distance(self, qs: typing.Any, object_pose: typing.Any = None, holding: typing.Any = None, object_environment: bool = True, clearance: typing.Any = None, resting_on: typing.Any = ()) -> tuple[float, str, str, str]:
        """
        (distance, body_a, body_b, kind) of the closest checked pair; negative distance is penetration.
        """
    def in_collision(self, qs: typing.Any, object_pose: typing.Any = None, holding: typing.Any = None, object_environment: bool = True, clearance: typing.Any = None, resting_on: typing.Any = ()) -> bool:
        """
        True when any checked pair collides. qs: one joint vector per arm; holding: one flag per arm (default all).
        """
    @property
    def arms(self) -> list[Arm]:
        ...
    @property
    def body_names(self) -> list[str]:
        ...
    @property
    def clearance(self) -> float:
        ...
    @property
    def has_object(self) -> bool:
        ...
    @property
    def reference_contacts(self) -> list[tuple[str, str]]:
        """
        Self pairs left out: they touch at their arm's reference configuration (joints at 0 clamped into the limits), as the meshes of some robots do by design (Panda link5 - link7).
        """
class ClosedChainSystem:
    """
    Arms holding one object with fixed grasps, in a static environment.
    
    ClosedChainSystem(arms, object_urdf, grasps, environment=(), supports=(), arm_names=None,
                      object_mass=None, object_com=None, clearance=0.0, self_clearance=0.0)
      object_urdf: a URDF path or a RigidBody.
      grasps: one object -> TCP 4x4 transform per arm.
      environment: URDF paths or RigidBody objects, or (either, 4x4 pose) pairs.
      supports: dicts {name, pose (4x4, +z the normal), half_extents (x, y), friction}; each must lie
                on the top of environment bodies (support_bodies).
      clearance: least distance (m) between arms, object and environment in every check of the
                 planners (the object may touch only the support it is placed on).
      self_clearance: least distance (m) between two links of one arm in those checks (0: contact only).
    """
    def __init__(self, arms: collections.abc.Sequence[Arm], object_urdf: typing.Any, grasps: collections.abc.Sequence, environment: collections.abc.Sequence = (), supports: collections.abc.Sequence = (), arm_names: typing.Any = None, object_mass: typing.Any = None, object_com: typing.Any = None, clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0, self_clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def follow_leader(self, leader: typing.SupportsInt | typing.SupportsIndex, q: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]], qd_leader: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], qdd_leader: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> dict:
        """
        The closed chain driven by arm `leader`: per sample, the other arms re-solved (Newton, from the given q) to hold the object where the leader's hand holds it, with the velocities and accelerations that keep them there. q: per arm (k, n_i); qd_leader, qdd_leader: (k, n). Returns {q, qd, qdd (per arm), object_poses (k, 4, 4), object_velocity (k, 6: linear of the frame origin, angular), residual}.
        """
    def grasp_residual(self, qs: typing.Any, object_pose: typing.Any) -> tuple[float, float, int]:
        """
        (position m, rotation rad, worst arm) of the grasps.
        """
    def ik_combinations(self, object_pose: typing.Any, reference: typing.Any, limit_margin: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> list:
        """
        Every collision-free combination of the arms' IK solutions at the object pose (each joint at least limit_margin inside its limits), closest to the reference joint vectors first: a list of per-arm joint-vector lists. The IK-switch planner roots its goal tree with the first of these.
        """
    def is_valid(self, qs: typing.Any, object_pose: typing.Any) -> bool:
        """
        Joint limits and no collision, all arms holding.
        """
    @property
    def arm_names(self) -> list[str]:
        ...
    @property
    def arms(self) -> list[Arm]:
        ...
    @property
    def clearance(self) -> float:
        ...
    @property
    def grasps(self) -> list:
        ...
    @property
    def num_arms(self) -> int:
        ...
    @property
    def object_com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def object_mass(self) -> float:
        ...
    @property
    def support_bodies(self) -> list:
        """
        Per support surface, the environment bodies an object placed on it may touch.
        """
    @property
    def total_dof(self) -> int:
        ...
class TimingError(RuntimeError):
    pass
def build_info() -> dict:
    """
    The build type, compiler and library versions this module was built with (a dict of strings).
    """
def check_static_equilibrium(mass: typing.SupportsFloat | typing.SupportsIndex, com_world: typing.Any, contacts: collections.abc.Sequence = (), grasps: collections.abc.Sequence = (), cone_edges: typing.SupportsInt | typing.SupportsIndex = 8) -> dict:
    """
    Static equilibrium LP (COIN-OR Clp): support contacts (point, normal into the object, friction) and parallel grasps (tcp pose, half width, finger friction, max grip force). Returns a dict.
    """
def grasp_contact_model(system: ClosedChainSystem) -> list:
    """
    Stage 2's model of each arm's grasp in the statics (dicts: half_width, the distance from the TCP to the object's surface along TCP y; pad_half_length, half the length along TCP x of the finger pads' line contacts, found in the hand's shapes).
    """
def package_search_path(package_path: typing.Any = None) -> list[str]:
    """
    The folders package:// URIs are searched in before the URDF's own folder and its ancestors.
    """
def placement_candidates(system: ClosedChainSystem, object_pose: typing.Any, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> list:
    """
    The placements stage 2 tries near object_pose: the object resting on a support surface through a vertex, an edge or a face of its convex hull (dicts: pose, type, support, feature, rotation, contacts).
    """
def placement_equilibrium(system: ClosedChainSystem, object_pose: typing.Any, contacts: collections.abc.Sequence, released: typing.SupportsInt | typing.SupportsIndex, max_grip_force: typing.SupportsFloat | typing.SupportsIndex = 100.0, finger_friction: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> bool:
    """
    Whether the object at object_pose on these support contacts is in static equilibrium held by every arm except `released` (stage 2's LP, with its grasp model).
    """
def plan_constrained(system: ClosedChainSystem, start_q: typing.Any, start_pose: typing.Any, goal_q: typing.Any, goal_pose: typing.Any, timeout: typing.SupportsFloat | typing.SupportsIndex = 10.0, seed: typing.SupportsInt | typing.SupportsIndex = 1, **kwargs) -> dict:
    """
    OMPL's constrained planning with the closed-chain constraint (the OMPL peer). goal_q is one goal combination (a joint vector per arm) or a list of them (OMPL GoalStates). Parameters: space (projected|atlas|tangent-bundle), algorithm (the OMPL planner: RRTConnect|KPIECE1|BiTRRT|PRM|LazyPRM), range, delta, lambda, partial_extension, epsilon, rho, alpha, exploration, max_charts_per_extension, separate, bias, projection_cell_size, simplify, simplify_time, time_parameterize, validity_resolution, constraint_tolerance, max_projection_iterations. Returns a dict (success, status, configuration, stats, global_path, plan: with time_parameterize the path as one geometric transfer, which plan() times, else None).
    """
def plan_ikswitch(system: ClosedChainSystem, start_q: typing.Any, start_pose: typing.Any, goal_pose: typing.Any, box_lower: typing.Any, box_upper: typing.Any, timeout: typing.SupportsFloat | typing.SupportsIndex = 10.0, seed: typing.SupportsInt | typing.SupportsIndex = 1, max_regrasps: typing.SupportsInt | typing.SupportsIndex = 3, **kwargs) -> dict:
    """
    The IK-switch planner (both stages and post-processing). Keyword parameters: those of planner_parameters() (except max_regrasps, an argument) and goal_q, the designated goal configurations. Returns a dict.
    """
def planner_parameters() -> list:
    """
    The planner's parameter registry: a list of dicts (name, type, stage, default, lower, upper, lower_open, unit, doc), each parameter declared once in C++ (planner_parameters.hpp).
    """
def quintic_interval_extrema(times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], samples: typing.SupportsInt | typing.SupportsIndex = 4) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
    """
    Per interval of the quintic through the knots and per joint: (a bound on the largest |velocity| never below it, the largest |acceleration|), two (m - 1, n) arrays.
    """
def resolve_resource(uri: str, *, base_dir: typing.Any = None, packages: typing.Any = None, package_path: typing.Any = None) -> str:
    """
    The file a robot description's URI names, resolved as a URDF's meshes are.
    
    uri: package://NAME/path, file://path, an absolute path or a path relative to base_dir
    (default: the current directory; a URDF's own folder when reading one).
    packages: {NAME: folder}; package_path: folders holding packages, searched before
    IKSWITCH_PACKAGE_PATH and ROS_PACKAGE_PATH; then base_dir and its ancestors.
    Raises InvalidInputError naming the URI and every place looked.
    """
def time_segment(system: ClosedChainSystem, waypoints: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]], moving: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], closed_chain: bool, velocity_limits: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], acceleration_limits: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], object_speed_limit: typing.SupportsFloat | typing.SupportsIndex = 0.0, object_angular_speed_limit: typing.SupportsFloat | typing.SupportsIndex = 0.0, start_pose: typing.Any = None, *, solve: collections.abc.Callable) -> dict:
    """
    One moving segment timed (C++ ikswitch::timeSegment, cpp/include/ikswitch/timing/segment_timing.hpp). waypoints: per arm (m, n_i); moving: the arms that follow the path (all, in order, in a closed chain); velocity_limits, acceleration_limits: the moving joints' (scaled) limits; start_pose: the object where a closed-chain segment starts. solve(problem) -> s' at the grid points: the TOPP-RA solver, given {grid, a, b, h, x_upper, dof} (the canonical form: 0 <= x <= x_upper, F (a u + b x) <= h with F = diag(I, -I, I, -I)). Returns {times, q, qd, qdd (per arm), object_poses (k, 4, 4) or None, info}. Raises TimingError when no law is found or the limits stay exceeded.
    """
def track(system: ClosedChainSystem, start_q: typing.Any, start_pose: typing.Any, target_pose: typing.Any, allow_regrasp: bool = True, **kwargs) -> dict:
    """
    Closed-chain tracking of the object from start_pose to target_pose (ComputePath of the paper).
    """
SEGMENT_TIMING_DEFAULTS: dict = {'knot_period': 0.02, 'limit_target': 0.98, 'object_speed_checks': 2, 'object_speed_guard': 0.995, 'max_stretches': 4, 'leader': 0, 'smoothing_time': 0.1, 'grid_step': 0.3, 'min_intervals': 4, 'max_intervals': 20, 'curve_turn': 0.1, 'corner_angle': 0.25, 'corner_window': 0.01, 'min_spacing': 0.005, 'max_deviation': 0.0005}
__version__: str = '0.1.0'
