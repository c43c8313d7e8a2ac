"""The PyBullet scene of a task: arms, grippers, object and support, and the grasps.

:class:`SimWorld` loads the same URDFs the planner uses (the task's arms at
their base poses, its environment, its object) into its own PyBullet client,
headless (``DIRECT``) unless a GUI is asked for, with the masses and inertias
of the URDF files and Coulomb friction on the object-support contact.

Grasp model
-----------
A grasp holds what the planner's grasp model holds (``GraspContactModel`` of
the static-equilibrium check): the two finger pads at +-half width along the
TCP y axis (where the fingers meet the object, from its collision boxes or hull), each
pad two contact points at +-its half length along TCP x, each of the four
points pressed with half the grip force F and holding, by friction, up to
mu F / 2 (mu: the task's ``finger_friction``). In PyBullet each point is a
point-to-point constraint between the hand (the ``gripper_base`` link, behind
the wrist F/T sensor) and the object, its force capped at mu F / 2 (on each
world axis: a box rather than the friction circle, and along the closing axis,
which the model leaves to the fingers' normal forces, the same). Four
non-collinear points fix the object in the hand; their lever arms give the
grasp's torque capacity, as in the model. An overloaded grasp slips: a point
whose constraint is stretched more than :data:`SLIP_DISTANCE` is re-anchored
where the hand now holds the object (Coulomb slip is permanent), so a grasp
that cannot hold its load walks along the object, which
:meth:`SimWorld.grasp_slip` reports, and a plan whose statics are wrong drops
or slides the object. Why not fingers with friction in the contact solver: the
bundled gripper model has its fingers fixed fully open (the planner's
conservative collision model), and a friction grasp of a 30 mm bar between two
boxes in PyBullet jitters at the contact-solver level, which would swamp the
few-newton internal forces this simulation measures.

A grasp closes over the gripper's closing time (the plan's gripper duration):
the contact points move from where the object is found in the hand to the
grasp, each pushing with up to F / 2 (the closing fingers centre the bar with
the gripper's force, as a real parallel gripper does, so a hand that arrives a
few millimetres off, a model error, pulls the object, and the closed chain, by
that much); once closed, friction holds (mu F / 2 per point). A release ramps
the force down to 0 over the opening time, then removes the constraints.

Joint servos
------------
The arms are PyBullet multibodies whose joints are driven by torque
(``TORQUE_CONTROL``; PyBullet's own velocity motors are switched off): a
position servo per joint, a PD law of finite stiffness (:data:`JOINT_STIFFNESS`)
plus the feed-forward the caller gives (the arm's inverse dynamics along the
reference and the expected payload). The PD law is evaluated at the end of
each physics step (backward Euler, with the arm's joint mass matrix from
PyBullet): the torque is the PD of the state the arm reaches under it,

    (M + h D + h^2 K) v+ = M (v + h qdd*) + h (K (q* - q) + D qd*),
    tau = tau_ff + K (q* - q - h v+) + D (qd* - v+),

with q*, qd* the reference at the end of the step. An explicit PD
(``tau = K (q* - q) + D (qd* - qd)``) was unstable here: the wrist's small
inertias (the gripper about its own axis, 0.005 kg m^2, against 1e3 N m/rad)
give modes of 250 to 460 rad/s, beyond what an explicit law integrates at a
1-2 ms step (near wrist singularities even at 1 ms; at 2 ms the arms
oscillated into their torque limits within 0.1 s of the start, and the wrist
sensors read hundreds of newtons with the hands empty). Against a static
load the implicit servo is slightly softer than K (``M (M + h D + h^2 K)^-1
K``: about 10 % at the shoulder and elbow, about half at the wrist roll, at
the 960 Hz physics rate).

All poses are 4x4 world matrices of URDF frames (the object's link frame, not
its centre of mass, which is what PyBullet's base pose is).
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile

import numpy as np

from ..geometry import inverse

__all__ = ["SLIP_DISTANCE", "SimWorld", "pose_from_pq", "pq_from_pose"]

#: Control period (s): sensors, compliance and plan at 240 Hz, PyBullet's
#: default rate (its contact and constraint solver is tuned for it).
TIME_STEP = 1.0 / 240.0
#: Constraint-solver iterations per step (PyBullet's default is 50); the two
#: grasp constraints close a loop through two 6-joint arms, which needs more.
SOLVER_ITERATIONS = 150
#: m: a finger contact point whose constraint is stretched more than this slips:
#: it is re-anchored where the hand holds the object now.
SLIP_DISTANCE = 2e-4
#: Joint torque limit (N m) of the simulated servos. chosen: the URDF's
#: effort limit (100 N m) is a placeholder the URDF format requires, close to
#: the shoulder's gravity torque alone; 300 N m leaves the servos headroom
#: (no public figure for the VS060's drives was used).
JOINT_EFFORT = 300.0
#: Joint servo stiffness (N m/rad): the arms' joint position servos are
#: PD laws of finite stiffness, as a real position-controlled arm's drives
#: and gears are (a rigid servo would make the internal force of an
#: over-constrained chain a matter of the constraint solver). Shoulder and
#: elbow 2e4 N m/rad, wrist 2e3 / 2e3 / 1e3 N m/rad: about 1e4 N/m at the
#: TCP (measured, see the README), the order of a small industrial arm with
#: its gripper (no public figure for the VS060's drives was used).
JOINT_STIFFNESS = (2.0e4, 2.0e4, 1.0e4, 2.0e3, 2.0e3, 1.0e3)
#: Damping ratio of each joint servo against its own inertia (the diagonal of
#: the joint mass matrix at the commanded configuration).
JOINT_DAMPING_RATIO = 0.7
#: Physics steps per control cycle: the servos run at 960 Hz, the control
#: (sensors, compliance, plan) at 240 Hz.
SUBSTEPS = 4
#: Friction of the object (PyBullet multiplies the two bodies' coefficients,
#: so with 1.0 here the object-support contact gets the support's own
#: coefficient, the task's ``friction``).
OBJECT_FRICTION = 1.0

#: The planner's defaults of the grasp model (C++ SwitchOptions): grip force bound
#: (N), finger pad - object friction. The pads' half length along TCP x and their
#: half opening come from the planner's model of each arm's grasp
#: (``_core.grasp_contact_model``: the hand's finger shapes, the object's geometry).
DEFAULT_GRIP_FORCE = 100.0
DEFAULT_FINGER_FRICTION = 0.5

_HAND_LINK = "gripper_base"
_SENSOR_JOINT = "ft_sensor_joint"


def joint_stiffness(n: int) -> np.ndarray:
    """The servo stiffness of an arm of ``n`` joints (N m/rad): :data:`JOINT_STIFFNESS`
    for six; for another count the three proximal joints keep the shoulder and elbow
    values, the last keeps the wrist roll's and the others the wrist's 2e3 (a 7-joint
    arm: 2e4, 2e4, 1e4, 2e3, 2e3, 2e3, 1e3)."""
    if n == len(JOINT_STIFFNESS):
        return np.array(JOINT_STIFFNESS, dtype=float)
    if n <= 3:
        return np.array(JOINT_STIFFNESS[:n], dtype=float)
    return np.array(list(JOINT_STIFFNESS[:3]) + [2.0e3] * (n - 4) + [JOINT_STIFFNESS[-1]], dtype=float)


def _sensor_and_hand(client, body, spec, tcp_link, names, links):
    """The wrist F/T sensor joint and the hand link behind it: the URDF's
    ``ft_sensor_joint`` and ``gripper_base`` when it has them (the bundled VS060);
    otherwise, on the path from the TCP up to the last movable joint, the fixed
    joint right after that movable joint (a UR's flange - tool0 joint, the Panda's
    link7 - link8 joint) and its child link: the whole tool is behind the sensor."""
    if _SENSOR_JOINT in names and _HAND_LINK in links:
        return names[_SENSOR_JOINT], links[_HAND_LINK]
    j = links[tcp_link]
    path = []
    while j != -1:
        info = client.getJointInfo(body, j)
        if info[2] != client.JOINT_FIXED:
            break
        path.append(j)
        j = info[16]                              # the parent link's index = its joint's index
    if not path:
        raise ValueError(f"arm {spec.name!r}: the TCP link {tcp_link!r} of {os.path.basename(spec.urdf)} is moved by a "
                         "joint; the simulation's wrist sensor needs a fixed joint between the last moving joint "
                         "and the TCP (give a tcp_offset)")
    sensor = path[-1]
    return sensor, sensor                          # a joint's child link has the joint's index


@contextlib.contextmanager
def _quiet_native(streams=("stdout",)):
    """Silence what PyBullet's C code prints meanwhile on the given streams (its
    build time on stderr at import; on stdout a warning per URDF link without an
    <inertial>, which the workcell's fixed boards and pedestals do not need).
    Python's own output is untouched; a stream without a file descriptor (captured)
    is left alone."""
    import ctypes

    saved = []
    try:
        libc = ctypes.CDLL(None)
        for name in streams:
            stream = getattr(sys, name)
            try:
                fd = stream.fileno()
            except (AttributeError, ValueError, OSError):
                continue
            stream.flush()
            null = os.open(os.devnull, os.O_WRONLY)
            saved.append((fd, os.dup(fd)))
            os.dup2(null, fd)
            os.close(null)
        yield
    finally:
        if saved:
            libc.fflush(None)                   # what the C library still buffers goes to /dev/null
        for fd, old in saved:
            os.dup2(old, fd)
            os.close(old)


def _exit(p, d, size) -> float:
    """Exit distance of the ray p + t d (t > 0) from an origin-centred box of full sizes ``size``."""
    t = np.inf
    for k in range(3):
        if abs(d[k]) > 1e-12:
            t = min(t, ((0.5 if d[k] > 0 else -0.5) * size[k] - p[k]) / d[k])
    return t


def _finger_contacts(object_urdf, G, model) -> np.ndarray:
    """The four finger contact points of grasp G in its TCP frame (4, 3): where TCP +y and
    -y leave the object's box that holds the TCP, else at the planner's half opening
    (``model``: one arm's ``_core.grasp_contact_model``, which finds it on the object's
    hull), at +-the planner's pad half length along TCP x."""
    from .. import _core

    G = np.asarray(G, dtype=float)
    w_plus = w_minus = float(model["half_width"])
    for shape in _core.RigidBody.from_urdf(object_urdf).shapes:
        if shape["type"] != "box":
            continue
        L = np.asarray(shape["pose"], dtype=float)
        size = np.asarray(shape["size"], dtype=float)
        R = L[:3, :3].T
        p = R @ (G[:3, 3] - L[:3, 3])
        d = R @ G[:3, 1]
        if np.any(np.abs(p) - 0.5 * size > 1e-9):
            continue
        w_plus, w_minus = _exit(p, d, size), _exit(p, -d, size)
        break
    l = float(model["pad_half_length"])
    return np.array([[l, w_plus, 0.0], [-l, w_plus, 0.0], [l, -w_minus, 0.0], [-l, -w_minus, 0.0]])


def pose_from_pq(pos, quat) -> np.ndarray:
    """4x4 pose from a PyBullet position and (x, y, z, w) quaternion."""
    x, y, z, w = quat
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = pos
    return T


def pq_from_pose(T) -> tuple:
    """PyBullet (position, (x, y, z, w) quaternion) of a 4x4 pose."""
    R = np.asarray(T, dtype=float)[:3, :3]
    # Shepperd's method (numerically safe for every rotation); a few lines, so
    # no dependency on scipy for it.
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    q = np.array(q) / np.linalg.norm(q)
    return tuple(np.asarray(T, dtype=float)[:3, 3]), tuple(q)


class _ArmBody:
    """Indices of one arm in PyBullet: the task's joints, the hand, the sensor and the TCP."""

    def __init__(self, client, body, spec, joint_names):
        self.body = body
        names = {}
        links = {}
        for j in range(client.getNumJoints(body)):
            info = client.getJointInfo(body, j)
            names[info[1].decode()] = j
            links[info[12].decode()] = j
        missing = [n for n in joint_names if n not in names]
        if missing:
            raise ValueError(f"arm {spec.name!r}: joint {missing[0]!r} of the planning model is not in "
                             f"{os.path.basename(spec.urdf)} as PyBullet reads it")
        tcp_link = getattr(spec, "model_tip_link", spec.tip_link)
        if tcp_link not in links:
            raise ValueError(f"arm {spec.name!r}: the simulation needs the TCP link {tcp_link!r} in "
                             f"{os.path.basename(spec.urdf)}")
        self.joints = [names[n] for n in joint_names]
        self.sensor_joint, self.hand = _sensor_and_hand(client, body, spec, tcp_link, names, links)
        self.tcp = links[tcp_link]
        # The hand's subtree (gripper body, fingers, TCP): the tool behind the sensor.
        parent = {j: client.getJointInfo(body, j)[16] for j in range(client.getNumJoints(body))}
        self.tool_links = [j for j in parent if self._below(j, self.hand, parent)]

    @staticmethod
    def _below(j, root, parent):
        while j != -1:
            if j == root:
                return True
            j = parent[j]
        return False


class SimWorld:
    """One PyBullet world of a task.

    ``base_offsets``: per arm, a world translation (m) added to the arm's base
    in the simulation only (a model error; the planner does not know it).
    ``gui``: open PyBullet's OpenGL window (needs a display) instead of
    ``DIRECT``. Close with :meth:`close` (or use it as a context manager).
    """

    def __init__(self, task, base_offsets=None, gui: bool = False, time_step: float = TIME_STEP):
        with _quiet_native(("stdout", "stderr")):
            import pybullet  # noqa: F401  (its build time, once, on stderr)
        with _quiet_native():
            self._setup(task, base_offsets, gui, time_step)

    def _setup(self, task, base_offsets, gui, time_step):
        import pybullet as p
        from pybullet_utils.bullet_client import BulletClient

        self.p = p
        self.task = task
        self.time_step = float(time_step)
        if gui and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise ValueError("--gui needs a display (DISPLAY is not set); run headless without --gui")
        self.client = BulletClient(connection_mode=p.GUI if gui else p.DIRECT)
        c = self.client
        c.setGravity(0, 0, -9.81)
        self.physics_step = self.time_step / SUBSTEPS
        c.setTimeStep(self.physics_step)
        c.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS)
        if gui:
            c.configureDebugVisualizer(c.COV_ENABLE_GUI, 0)

        flags = p.URDF_USE_INERTIA_FROM_FILE       # fixed joints stay links (no URDF_MERGE_FIXED_LINKS)
        self._tmp = tempfile.TemporaryDirectory(prefix="ikswitch-sim-")
        self.environment = []
        for k, env in enumerate(task.environment):
            pos, orn = pq_from_pose(env.pose)
            self.environment.append(c.loadURDF(self._loadable(env.urdf, env.packages, f"env{k}"), pos, orn,
                                               useFixedBase=True, flags=flags))
        # Support friction: every environment link gets the (largest) support coefficient.
        mu = max((s.friction for s in task.supports), default=0.5)
        for b in self.environment:
            for link in range(-1, c.getNumJoints(b)):
                c.changeDynamics(b, link, lateralFriction=mu)

        offsets = [np.zeros(3)] * task.num_arms if base_offsets is None else [np.asarray(o, float) for o in base_offsets]
        self.base_poses = []
        self.arms = []
        for k, (spec, model, off) in enumerate(zip(task.arms, task.make_arms(), offsets)):
            self._load_arm(k, spec, model, off, flags)
        self.stiffnesses = [joint_stiffness(len(a.joints)) for a in self.arms]
        for arm in self.arms:        # the sensor reports the wrench in the fixed joint
            c.enableJointForceTorqueSensor(arm.body, arm.sensor_joint, True)
            # A resting body falls asleep in Bullet and its sensor then reads zero.
            c.changeDynamics(arm.body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
            for j in arm.joints:     # no joint friction / damping beyond the servos
                c.changeDynamics(arm.body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
            # Torque-controlled joints: switch PyBullet's default velocity motors off.
            c.setJointMotorControlArray(arm.body, arm.joints, p.VELOCITY_CONTROL, forces=[0.0] * len(arm.joints))
        self._targets = [None] * len(self.arms)

        pos, orn = pq_from_pose(task.start_pose)
        self.object = c.loadURDF(self._object_urdf(task), pos, orn, flags=flags)
        c.changeDynamics(self.object, -1, lateralFriction=OBJECT_FRICTION,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        info = c.getDynamicsInfo(self.object, -1)
        self.object_mass = float(info[0])
        # PyBullet's base pose is the inertial (COM) frame: C maps it from the URDF link frame.
        self._C = pose_from_pq(info[3], info[4])
        self.set_object_pose(task.start_pose)

        # The planner lets a holding hand touch the object (the open fingers); so does the simulation.
        for arm in self.arms:
            for link in arm.tool_links:
                c.setCollisionFilterPair(arm.body, self.object, link, -1, 0)
            for b in self.environment:   # the base stands on its pedestal
                c.setCollisionFilterPair(arm.body, b, -1, -1, 0)

        self._grasps = [None] * task.num_arms      # per arm: its contact constraints and their state
        params = task.params or {}
        self.grip_force = float(params.get("max_grip_force", DEFAULT_GRIP_FORCE))
        self.friction = float(params.get("finger_friction", DEFAULT_FINGER_FRICTION))
        from .. import _core
        from ..planner import system_of

        models = _core.grasp_contact_model(system_of(task))
        self._contacts = [_finger_contacts(task.object.urdf, G, m) for G, m in zip(task.grasps, models)]
        self.time = 0.0

    def _load_arm(self, k, spec, model, offset, flags) -> None:
        """Arm k at its base pose (moved by ``offset``, m), its fingers at the task's joint_positions."""
        c, p = self.client, self.p
        B = np.array(spec.base_pose, dtype=float)
        B[:3, 3] += offset
        self.base_poses.append(B)
        urdf = self._loadable(getattr(spec, "model_urdf", spec.urdf), spec.packages, f"arm{k}")
        body = c.loadURDF(urdf, [0, 0, 0], [0, 0, 0, 1], useFixedBase=True, flags=flags)
        # The task places the base link; the URDF's root may be above it (a UR's world link).
        # PyBullet's base pose is the root link's inertial frame, not its URDF frame.
        info = c.getDynamicsInfo(body, -1)
        pos, orn = pq_from_pose(B @ inverse(self._root_to(c, body, spec.base_link)) @ pose_from_pq(info[3], info[4]))
        c.resetBasePositionAndOrientation(body, pos, orn)
        self.arms.append(_ArmBody(c, body, spec, list(model.joint_names)))
        for name, v in (spec.joint_positions or {}).items():   # fingers off the chain, as the planner has them
            j = next((j for j in range(c.getNumJoints(body)) if c.getJointInfo(body, j)[1].decode() == name), None)
            if j is not None:
                c.resetJointState(body, j, float(v))
                c.setJointMotorControl2(body, j, p.POSITION_CONTROL, targetPosition=float(v), force=200.0)

    # -- state -------------------------------------------------------------

    def close(self):
        if self.client is not None:
            try:
                self.client.disconnect()
            except Exception:                      # already gone (window closed)
                pass
            self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def joint_positions(self, i: int) -> np.ndarray:
        states = self.client.getJointStates(self.arms[i].body, self.arms[i].joints)
        return np.array([s[0] for s in states])

    def set_joint_positions(self, i: int, q) -> None:
        """Teleport arm i (no dynamics): only to set up the start."""
        for j, v in zip(self.arms[i].joints, q):
            self.client.resetJointState(self.arms[i].body, j, float(v), 0.0)

    def joint_state(self, i: int) -> tuple:
        """(positions, velocities) of arm i's joints."""
        states = self.client.getJointStates(self.arms[i].body, self.arms[i].joints)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def command(self, i: int, q, qd=None, qdd=None, tau_ff=None) -> None:
        """Servo reference of arm i for the next control period, from now: joint
        positions ``q`` (rad), velocities ``qd`` (rad/s) and accelerations ``qdd``
        (rad/s^2; default 0; the reference moves on with them within the period)
        and a feed-forward torque ``tau_ff`` (N m, default: the arm's inverse
        dynamics along q, qd, qdd, see :meth:`inverse_dynamics`)."""
        q = np.asarray(q, dtype=float)
        qd = np.zeros_like(q) if qd is None else np.asarray(qd, dtype=float)
        qdd = np.zeros_like(q) if qdd is None else np.asarray(qdd, dtype=float)
        tau = self.inverse_dynamics(i, q, qd, qdd) if tau_ff is None else np.asarray(tau_ff, dtype=float)
        # The implicit servo's matrices, at the arm's present configuration (they change slowly).
        q_now = self.joint_positions(i)
        M = self._arm_mass_matrix(i, q_now)
        K = self.stiffnesses[i]
        D = 2.0 * JOINT_DAMPING_RATIO * np.sqrt(K * np.diag(M))
        h = self.physics_step
        A_inv = np.linalg.inv(M + h * np.diag(D) + h * h * np.diag(K))
        self._targets[i] = [q, qd, qdd, tau, M, D, A_inv, 0]

    def _movable(self, i):
        """Indices (into PyBullet's list of movable joints) of arm i's planning joints, and
        the positions of the others (fingers), which PyBullet's dynamics calls need too."""
        cache = self.__dict__.setdefault("_movable_cache", {})
        if i not in cache:
            c, arm = self.client, self.arms[i]
            movable = [j for j in range(c.getNumJoints(arm.body)) if c.getJointInfo(arm.body, j)[2] != c.JOINT_FIXED]
            cache[i] = (movable, [movable.index(j) for j in arm.joints])
        return cache[i]

    def _full(self, i, q):
        """Arm i's planning joints ``q`` in PyBullet's full list of movable joints."""
        movable, idx = self._movable(i)
        if len(movable) == len(idx):
            return [float(v) for v in q]
        full = [s[0] for s in self.client.getJointStates(self.arms[i].body, movable)]
        for k, v in zip(idx, q):
            full[k] = float(v)
        return full

    def _arm_mass_matrix(self, i, q):
        M = np.array(self.client.calculateMassMatrix(self.arms[i].body, self._full(i, q)))
        idx = self._movable(i)[1]
        return M[np.ix_(idx, idx)]

    def inverse_dynamics(self, i: int, q, qd=None, qdd=None) -> np.ndarray:
        """Joint torques (N m) that move arm i (tool included, no object) along q, qd, qdd."""
        n = len(q)
        qd = [0.0] * n if qd is None else [float(v) for v in qd]
        qdd = [0.0] * n if qdd is None else [float(v) for v in qdd]
        movable, idx = self._movable(i)
        if len(movable) == len(idx):
            return np.array(self.client.calculateInverseDynamics(self.arms[i].body, [float(v) for v in q], qd, qdd))
        zeros = [0.0] * len(movable)
        qd_full, qdd_full = list(zeros), list(zeros)
        for k, a, b in zip(idx, qd, qdd):
            qd_full[k], qdd_full[k] = a, b
        tau = self.client.calculateInverseDynamics(self.arms[i].body, self._full(i, q), qd_full, qdd_full)
        return np.array([tau[k] for k in idx])

    @staticmethod
    def _root_to(c, body, link_name) -> np.ndarray:
        """The pose of ``link_name`` in the URDF frame of the body's root link (identity for the root)."""
        if c.getBodyInfo(body)[0].decode() == link_name:
            return np.eye(4)
        for j in range(c.getNumJoints(body)):
            if c.getJointInfo(body, j)[12].decode() == link_name:
                pos, orn = c.getBasePositionAndOrientation(body)          # the root's inertial frame
                info = c.getDynamicsInfo(body, -1)
                root = pose_from_pq(pos, orn) @ inverse(pose_from_pq(info[3], info[4]))
                s = c.getLinkState(body, j, computeForwardKinematics=True)
                return inverse(root) @ pose_from_pq(s[4], s[5])
        raise ValueError(f"no link {link_name!r} in the arm's URDF as PyBullet reads it")

    def _loadable(self, urdf, packages, key) -> str:
        """A URDF PyBullet can read: mesh URIs made absolute (PyBullet resolves no
        ``package://`` as ikswitch does), links without ``<inertial>`` given a tiny one
        (PyBullet would give them 1 kg: the frames a task adds, such as a TCP)."""
        from ..models import urdf_with_resolved_meshes
        from ..tasks.task import search_packages

        out = urdf_with_resolved_meshes(urdf, out_dir=os.path.join(self._tmp.name, key),
                                        packages=search_packages(packages))
        import xml.etree.ElementTree as ET

        tree = ET.parse(out)
        changed = False
        for link in tree.getroot().findall("link"):
            if link.find("inertial") is None and link.find("collision") is None and link.find("visual") is None:
                inertial = ET.SubElement(link, "inertial")
                ET.SubElement(inertial, "mass", value="1e-4")
                ET.SubElement(inertial, "inertia", ixx="1e-9", iyy="1e-9", izz="1e-9", ixy="0", ixz="0", iyz="0")
                changed = True
        if changed:
            tree.write(out)
        return out

    def _object_urdf(self, task) -> str:
        """The object's URDF with the task's mass, centre of mass and inertia (the
        planner's; computed from a density when the file has no <inertial>)."""
        import xml.etree.ElementTree as ET

        out = self._loadable(task.object.urdf, task.object.packages, "object")
        tree = ET.parse(out)
        links = tree.getroot().findall("link")
        if len(links) == 1:                       # one rigid link: its inertial is the object's
            link = links[0]
            for e in link.findall("inertial"):
                link.remove(e)
            inertial = ET.SubElement(link, "inertial")
            com = np.asarray(task.object.com, dtype=float)
            ET.SubElement(inertial, "origin", xyz=" ".join(f"{v:.17g}" for v in com), rpy="0 0 0")
            ET.SubElement(inertial, "mass", value=f"{float(task.object.mass):.17g}")
            I = np.asarray(task.object.inertia, dtype=float)
            ET.SubElement(inertial, "inertia", ixx=f"{I[0, 0]:.17g}", iyy=f"{I[1, 1]:.17g}", izz=f"{I[2, 2]:.17g}",
                          ixy=f"{I[0, 1]:.17g}", ixz=f"{I[0, 2]:.17g}", iyz=f"{I[1, 2]:.17g}")
            tree.write(out)
        return out

    def _servo(self):
        """The joint servos, once per physics step (see the module docstring:
        the PD law at the end of the step, backward Euler)."""
        h = self.physics_step
        for i, target in enumerate(self._targets):
            if target is None:
                continue
            K = self.stiffnesses[i]
            q_ref, qd_ref, qdd_ref, tau_ff, M, D, A_inv, n = target
            target[-1] = n + 1
            t1 = (n + 1) * h                               # the end of this physics step, in the period
            q_star = q_ref + qd_ref * t1 + 0.5 * qdd_ref * t1 * t1
            qd_star = qd_ref + qdd_ref * t1
            q, qd = self.joint_state(i)
            e = q_star - q
            # The velocity at the end of the step if the feed-forward gives the reference
            # acceleration and the PD law acts at the end of the step,
            #   M (v+ - v) = h (M qdd_ref + K (e - h v+) + D (qd* - v+)),
            # and the PD torque at that velocity.
            v_next = A_inv @ (M @ (qd + h * qdd_ref) + h * (K * e + D * qd_star))
            tau = tau_ff + K * (e - h * v_next) + D * (qd_star - v_next)
            tau = np.clip(tau, -JOINT_EFFORT, JOINT_EFFORT)
            self.client.setJointMotorControlArray(self.arms[i].body, self.arms[i].joints, self.p.TORQUE_CONTROL,
                                                  forces=[float(v) for v in tau])

    def link_pose(self, i: int, link: int) -> np.ndarray:
        """World pose of a link's URDF frame."""
        s = self.client.getLinkState(self.arms[i].body, link, computeForwardKinematics=True)
        return pose_from_pq(s[4], s[5])

    def link_com_pose(self, i: int, link: int) -> np.ndarray:
        """World pose of a link's inertial (COM) frame."""
        s = self.client.getLinkState(self.arms[i].body, link, computeForwardKinematics=True)
        return pose_from_pq(s[0], s[1])

    def tcp_pose(self, i: int) -> np.ndarray:
        return self.link_pose(i, self.arms[i].tcp)

    def object_pose(self) -> np.ndarray:
        pos, orn = self.client.getBasePositionAndOrientation(self.object)
        return pose_from_pq(pos, orn) @ inverse(self._C)

    def object_velocity(self) -> tuple:
        v, w = self.client.getBaseVelocity(self.object)
        return np.array(v), np.array(w)

    def set_object_pose(self, T) -> None:
        pos, orn = pq_from_pose(np.asarray(T, dtype=float) @ self._C)
        self.client.resetBasePositionAndOrientation(self.object, pos, orn)
        self.client.resetBaseVelocity(self.object, [0, 0, 0], [0, 0, 0])

    # -- grasps ------------------------------------------------------------

    def holding(self, i: int) -> bool:
        """Whether arm i's gripper is on the object (closing, closed or opening)."""
        return self._grasps[i] is not None

    def contact_points(self, i: int) -> np.ndarray:
        """Arm i's four finger contact points in its TCP frame (4, 3): the pads at the
        object's surface along TCP +y and -y, each at +-pad_half_length along TCP x."""
        return self._contacts[i].copy()

    def grasp_capacity(self, i: int) -> float:
        """N: what each finger contact point of arm i holds now: mu F / 2 once closed
        (ramped down while the gripper opens), F / 2 while it closes; 0 when it does not
        hold the object."""
        g = self._grasps[i]
        return 0.0 if g is None else g["cap"]

    def _hand_points(self, i):
        """The contact points in the hand's COM frame (rigid) and in the world."""
        arm = self.arms[i]
        T_tcp = self.tcp_pose(i)
        H = inverse(self.link_com_pose(i, arm.hand)) @ T_tcp
        P = self._contacts[i]
        return (P @ H[:3, :3].T + H[:3, 3]), (P @ T_tcp[:3, :3].T + T_tcp[:3, 3])

    def _object_points(self, i, G):
        """Arm i's contact points for grasp G (object -> TCP) in the object's COM frame (4, 3)."""
        X = inverse(self._C) @ np.asarray(G, dtype=float)
        return self._contacts[i] @ X[:3, :3].T + X[:3, 3]

    def grasp(self, i: int, G, closing_time: float = 0.0, force: float | None = None) -> None:
        """Close arm i's gripper on the object at grasp ``G`` (object -> TCP, 4x4) with
        ``force`` N (default: the task's max_grip_force).

        Over ``closing_time`` s of :meth:`step` (at once when 0) the contact points move
        from where the object is now in the hand to ``G`` and the force ramps up."""
        if self._grasps[i] is not None:
            raise ValueError(f"arm {self.task.arm_names[i]!r} already holds the object")
        F = self.grip_force if force is None else float(force)
        if not (F >= 0 and np.isfinite(F)):
            raise ValueError(f"grip force must be a finite force >= 0 (N), got {force!r}")
        arm = self.arms[i]
        G = np.asarray(G, dtype=float)
        target = self._object_points(i, G)
        T_obj = self.object_pose()
        found_G = inverse(T_obj) @ self.tcp_pose(i)
        start = self._object_points(i, found_G) if closing_time > 0 else target
        hand, _ = self._hand_points(i)
        cap = self.friction * F / 2.0          # friction, once closed
        cids = []
        for k in range(4):
            cid = self.client.createConstraint(arm.body, arm.hand, self.object, -1, self.p.JOINT_POINT2POINT,
                                               [0, 0, 0], hand[k].tolist(), start[k].tolist())
            cids.append(cid)
        self._grasps[i] = {"cids": cids, "anchors": start.copy(), "start": start, "target": target, "G": G,
                           "force": F, "full": cap, "cap": cap if closing_time <= 0 else F / 2.0,
                           "phase": "closing" if closing_time > 0 else "closed", "t0": self.time,
                           "duration": float(closing_time)}
        self._set_caps(i)

    def release(self, i: int, opening_time: float = 0.0) -> None:
        """Open arm i's gripper: the force ramps down over ``opening_time`` s of
        :meth:`step`, then the constraints go (at once when 0)."""
        g = self._grasps[i]
        if g is None:
            raise ValueError(f"arm {self.task.arm_names[i]!r} does not hold the object")
        if opening_time <= 0:
            self._remove(i)
            return
        g.update(phase="opening", t0=self.time, duration=float(opening_time))

    def _remove(self, i):
        for cid in self._grasps[i]["cids"]:
            self.client.removeConstraint(cid)
        self._grasps[i] = None

    def _set_caps(self, i):
        g = self._grasps[i]
        for cid in g["cids"]:
            self.client.changeConstraint(cid, maxForce=max(g["cap"], 1e-6))

    def grasp_slip(self, i: int) -> tuple:
        """(m, rad) between where arm i holds the object and the grasp it closed on
        (0 for a released arm and while the gripper closes or opens)."""
        g = self._grasps[i]
        if g is None or g["phase"] != "closed":
            return 0.0, 0.0
        from ..geometry import pose_residual

        return pose_residual(inverse(self.object_pose()) @ self.tcp_pose(i), g["G"])

    def _update_grasps(self):
        T_com = self.object_pose() @ self._C
        for i, g in enumerate(self._grasps):
            if g is None:
                continue
            if g["phase"] in ("closing", "opening"):
                s = 1.0 if g["duration"] <= 0 else min(1.0, (self.time - g["t0"]) / g["duration"])
                s = s * s * (3.0 - 2.0 * s)       # smooth step: no jerk at either end
                if g["phase"] == "closing":
                    g["anchors"] = g["start"] + s * (g["target"] - g["start"])
                    if s >= 1.0:
                        g["phase"], g["cap"] = "closed", g["full"]
                    for cid, a in zip(g["cids"], g["anchors"]):
                        self.client.changeConstraint(cid, jointChildPivot=a.tolist(), maxForce=g["cap"])
                else:
                    g["cap"] = (1.0 - s) * g["full"]
                    if s >= 1.0:
                        self._remove(i)
                        continue
                    self._set_caps(i)
            # Slip: a contact point pulled further than SLIP_DISTANCE from its anchor on the
            # object moves its anchor there (Coulomb friction does not pull back).
            _, hand_world = self._hand_points(i)
            anchors_world = g["anchors"] @ T_com[:3, :3].T + T_com[:3, 3]
            gap = np.linalg.norm(hand_world - anchors_world, axis=1)
            for k in np.flatnonzero(gap > SLIP_DISTANCE):
                a = inverse(T_com) @ np.append(hand_world[k], 1.0)
                g["anchors"][k] = a[:3]
                if g["phase"] == "closing":
                    g["start"][k] = a[:3]
                    g["target"][k] = a[:3]
                self.client.changeConstraint(g["cids"][k], jointChildPivot=a[:3].tolist(), maxForce=max(g["cap"], 1e-6))

    def closing(self, i: int) -> bool:
        g = self._grasps[i]
        return g is not None and g["phase"] == "closing"

    # -- stepping ------------------------------------------------------------

    def step(self) -> None:
        """One control period: the servos and PyBullet at each of its physics steps."""
        self._update_grasps()
        for _ in range(SUBSTEPS):
            self._servo()
            self.client.stepSimulation()
        self.time += self.time_step

    def sensor_raw(self, i: int) -> np.ndarray:
        """PyBullet's reaction wrench of arm i's sensor joint: (force, moment) that the
        sensor applies on the hand, in the hand's inertial frame, the moment about
        the hand's centre of mass (checked against the tool's weight in the tests)."""
        arm = self.arms[i]
        return np.array(self.client.getJointState(arm.body, arm.sensor_joint)[2], dtype=float)

    def tool_mass_properties(self, i: int) -> tuple:
        """(mass, COM in the hand's link frame) of the tool behind arm i's sensor."""
        arm = self.arms[i]
        H = self.link_pose(i, arm.hand)
        m_tot, mc = 0.0, np.zeros(3)
        for link in arm.tool_links:
            m = self.client.getDynamicsInfo(arm.body, link)[0]
            c = self.link_com_pose(i, link)[:3, 3]
            m_tot += m
            mc += m * c
        com_world = mc / m_tot
        return m_tot, (inverse(H) @ np.append(com_world, 1.0))[:3]
