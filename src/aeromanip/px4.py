"""PX4 conventions: odometry in, offboard thrust-and-torque or direct-actuator setpoints out.

Our frames are a world with z up (x east, y north: ENU) and a base frame FLU (x forward, y left,
z up, lift along +z); PX4's are NED (x north, y east, z down) and a body frame FRD (x forward,
y right, z down). The maps between them are fixed rotations by pi, their own inverses:

* world: ``ENU <-> NED``, ``(x, y, z) -> (y, x, -z)`` (``T_W``, a half turn about (1, 1, 0)/sqrt 2);
* body: ``FLU <-> FRD``, ``(x, y, z) -> (x, -y, -z)`` (``T_B``, a half turn about x);
* attitude: ``R_enu_flu = T_W R_ned_frd T_B``, as quaternions ``q_W * q * q_B`` with
  ``q_W = (0, 1, 1, 0)/sqrt 2`` and ``q_B = (0, 1, 0, 0)``.

So our level attitude facing +x (east) is PX4's yaw of +90 degrees, as px4_ros_com's
``frame_transforms`` has it. Vectors change by permutations and sign changes only, exact in
floating point; the quaternion map multiplies by 1/sqrt 2, exact to the last bit or two.

PX4's offboard modes take normalized setpoints: ``VehicleThrustSetpoint.xyz`` (FRD, -1 = the
vehicle's largest collective thrust upwards) and ``VehicleTorqueSetpoint.xyz`` (FRD, 1 = the
largest torque about the axis) in thrust-and-torque mode, ``ActuatorMotors.control`` (12 entries,
each rotor's thrust over its largest, NaN = unused) in direct-actuator mode. :class:`Px4Vehicle`
holds the scales that turn our newtons and newton-metres into them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeromanip.control.flight import Command, SignalError, State
from aeromanip.errors import ArgumentError, numbers
from aeromanip.rotors import RotorLayout

POSE_FRAME_NED = 1  # VehicleOdometry.pose_frame
VELOCITY_FRAME_NED = 1  # VehicleOdometry.velocity_frame
VELOCITY_FRAME_BODY_FRD = 3
ACTUATOR_MOTORS = 12  # entries of ActuatorMotors.control

_S = math.sqrt(0.5)


def world_to_px4(v) -> np.ndarray:
    """A world vector in NED from ENU (and back: the map is its own inverse), ``(y, x, -z)``."""
    return np.array([v[1], v[0], -v[2]], float)


def body_to_px4(v) -> np.ndarray:
    """A body vector in FRD from FLU (and back), ``(x, -y, -z)``."""
    return np.array([v[0], -v[1], -v[2]], float)


def quaternion_to_px4(q) -> np.ndarray:
    """The attitude quaternion ``(w, x, y, z)`` FRD body to NED world of one FLU body to ENU world
    (and back), ``q_W * q * q_B``: ``(w + z, x + y, x - y, w - z) / sqrt 2``."""
    w, x, y, z = (float(c) for c in q)
    return np.array([w + z, x + y, x - y, w - z]) * _S


@dataclass(frozen=True)
class Odometry:
    """The fields of PX4's ``VehicleOdometry`` that :meth:`State.from_px4` reads: ``position``
    (m, NED), ``q`` (FRD to NED, ``(w, x, y, z)``), ``velocity`` (m/s, in ``velocity_frame``: NED
    or body FRD), ``angular_velocity`` (rad/s, body FRD)."""

    position: np.ndarray
    q: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    pose_frame: int = POSE_FRAME_NED
    velocity_frame: int = VELOCITY_FRAME_NED


def _field(msg, name: str):
    return msg[name] if isinstance(msg, dict) else getattr(msg, name)


def state_from_px4(odometry, joints=(), joint_rates=()) -> State:
    """The :class:`State` (ENU world, FLU base) of a ``VehicleOdometry`` message, or anything with
    its fields as attributes or keys (``position``, ``q``, ``velocity``, ``angular_velocity``, and
    optionally ``pose_frame``, ``velocity_frame``), and the joints (rad) and their rates in
    ``model.joint_names`` order, which PX4 does not know.

    The position is taken as the base-frame origin's. PX4 marks what it does not know with NaN:
    such a field raises :class:`SignalError` naming it (``odometry.velocity: ...``), as does a
    pose frame other than NED (an FRD pose frame has an arbitrary heading) or an unknown
    velocity frame.
    """
    try:
        fields = {k: _field(odometry, k) for k in ("position", "q", "velocity", "angular_velocity")}
    except (AttributeError, KeyError, TypeError) as e:
        raise SignalError(f"odometry: expected a VehicleOdometry (position, q, velocity, angular_velocity), "
                          f"missing {e}") from None
    pose_frame = _optional(odometry, "pose_frame", POSE_FRAME_NED)
    velocity_frame = _optional(odometry, "velocity_frame", VELOCITY_FRAME_NED)
    if pose_frame != POSE_FRAME_NED:
        raise SignalError(f"odometry.pose_frame: only NED ({POSE_FRAME_NED}) is supported, got {pose_frame}")
    if velocity_frame not in (VELOCITY_FRAME_NED, VELOCITY_FRAME_BODY_FRD):
        raise SignalError(f"odometry.velocity_frame: expected NED ({VELOCITY_FRAME_NED}) or body FRD "
                          f"({VELOCITY_FRAME_BODY_FRD}), got {velocity_frame}")
    v = {}
    for name, value in fields.items():
        size = 4 if name == "q" else 3
        try:
            a = np.asarray(value, float)
        except (TypeError, ValueError):
            raise SignalError(f"odometry.{name}: expected {size} numbers, got {value!r}") from None
        if a.shape != (size,):
            raise SignalError(f"odometry.{name}: expected {size} numbers, got shape {a.shape}")
        if not np.isfinite(a).all():
            raise SignalError(f"odometry.{name}: must be finite (PX4 sends NaN for what it does not know), got {a}")
        v[name] = a
    q = quaternion_to_px4(v["q"])
    if velocity_frame == VELOCITY_FRAME_NED:
        velocity = world_to_px4(v["velocity"])
    else:  # body FRD: to FLU, then to the world with our attitude
        velocity = State(np.zeros(3), q, np.zeros(3), np.zeros(3)).rotation @ body_to_px4(v["velocity"])
    return State(world_to_px4(v["position"]), q, velocity, body_to_px4(v["angular_velocity"]), joints, joint_rates)


def _optional(msg, name, default):
    try:
        return int(_field(msg, name))
    except (AttributeError, KeyError):
        return default


def odometry_of(state: State) -> Odometry:
    """The ``VehicleOdometry`` fields of a :class:`State` (NED pose and velocity, FRD rates): what a
    simulator bridge publishes; :func:`state_from_px4` inverts it."""
    return Odometry(world_to_px4(state.position), quaternion_to_px4(state.quaternion), world_to_px4(state.velocity),
                    body_to_px4(state.angular_velocity))


@dataclass(frozen=True)
class Px4Setpoint:
    """PX4's offboard setpoints of one :class:`Command`.

    ``thrust``: ``VehicleThrustSetpoint.xyz``, body FRD, normalized: ``(0, 0, -u / max_thrust)``
    clipped to [-1, 0] (multirotors do not push down); ``torque``: ``VehicleTorqueSetpoint.xyz``,
    body FRD, ``tau_FRD / max_torque`` per axis clipped to [-1, 1]; ``motors``: with rotors,
    ``ActuatorMotors.control`` for direct-actuator mode, 12 entries: in PX4's motor order each
    rotor's thrust over its largest thrust, clipped to [0, 1], NaN beyond the vehicle's rotors
    (else None); ``saturated``: some value was clipped.
    """

    thrust: np.ndarray
    torque: np.ndarray
    motors: np.ndarray | None
    saturated: bool


@dataclass(frozen=True, eq=False)
class Px4Vehicle:
    """The scales of PX4's normalized setpoints on one vehicle.

    ``max_thrust`` (N): the collective thrust of a thrust setpoint of -1; ``max_torque`` (N m, a
    number or one per FRD axis): the torque of a torque setpoint of 1 about each axis. Set them to
    what PX4's allocation makes of a unit setpoint on the vehicle (its effectiveness from the
    ``CA_ROTOR*`` parameters), or take :meth:`from_layout`'s. ``layout`` (optional): the rotors, for
    direct-actuator commands; ``motor_order``: for each PX4 motor (``ActuatorMotors.control[i]``),
    our rotor's index (0-based), by default the same order.
    """

    max_thrust: float
    max_torque: np.ndarray
    layout: RotorLayout | None = None
    motor_order: tuple[int, ...] | None = None

    def __post_init__(self):
        thrust = numbers(self.max_thrust, "max_thrust", 1)
        torque = numbers(self.max_torque, "max_torque").ravel()
        if torque.size not in (1, 3):
            raise ArgumentError(f"max_torque: expected a number or 3 (N m, FRD x, y, z), got {torque.size}")
        torque = np.broadcast_to(torque, 3)
        if not (thrust > 0 and (torque > 0).all()):
            raise ArgumentError(f"max_thrust, max_torque: must be > 0, got {float(thrust)} N, {torque.tolist()} N m")
        if self.layout is not None and not isinstance(self.layout, RotorLayout):
            raise ArgumentError(f"layout: expected a RotorLayout, got {type(self.layout).__name__}")
        order = self.motor_order
        if order is not None:
            k = len(self.layout.rotors) if self.layout is not None else None
            if self.layout is None or sorted(order) != list(range(k)) or k > ACTUATOR_MOTORS:
                raise ArgumentError(f"motor_order: expected a permutation of 0..{(k or 1) - 1} (one entry per rotor "
                                    f"of the layout), got {order!r}")
        elif self.layout is not None and len(self.layout.rotors) > ACTUATOR_MOTORS:
            raise ArgumentError(f"layout: PX4's ActuatorMotors has {ACTUATOR_MOTORS} entries, the layout "
                                f"{len(self.layout.rotors)} rotors")
        object.__setattr__(self, "max_thrust", float(thrust))
        object.__setattr__(self, "max_torque", np.array(torque, float))
        if order is not None:
            object.__setattr__(self, "motor_order", tuple(int(i) for i in order))

    @classmethod
    def from_layout(cls, layout: RotorLayout, motor_order=None) -> "Px4Vehicle":
        """Scales from the rotors: ``max_thrust`` the base-z thrust of every rotor at its largest
        thrust; ``max_torque`` about each axis the smaller of the largest positive and negative
        torque the rotors give within their thrust limits, whatever the other axes (N m)."""
        lo, hi = layout.thrust_bounds
        W = layout.wrench_matrix()  # rows: torque x, y, z, force x, y, z
        up = np.maximum(W[:3], 0) @ hi + np.minimum(W[:3], 0) @ lo
        down = np.minimum(W[:3], 0) @ hi + np.maximum(W[:3], 0) @ lo
        return cls(float(W[5] @ hi), np.minimum(up, -down), layout, motor_order)

    def setpoint(self, command: Command) -> Px4Setpoint:
        """The normalized setpoints of ``command`` (see :class:`Px4Setpoint`)."""
        if not isinstance(command, Command):
            raise ArgumentError(f"command: expected a Command, got {type(command).__name__}")
        thrust = np.array([0.0, 0.0, -command.lift / self.max_thrust])
        torque = body_to_px4(command.torque) / self.max_torque
        clipped = [np.clip(thrust, -1.0, 0.0), np.clip(torque, -1.0, 1.0)]
        motors = None
        if self.layout is not None:
            if command.rotor_speeds is None or command.rotor_speeds.size != len(self.layout.rotors):
                raise ArgumentError(f"command.rotor_speeds: expected {len(self.layout.rotors)} values of the layout's "
                                    f"rotors (a FlightController with actuators), got {command.rotor_speeds}")
            share = self.rotor_thrusts(command.rotor_speeds) / self.layout.thrust_bounds[1]
            order = self.motor_order or range(share.size)
            motors = np.full(ACTUATOR_MOTORS, np.nan)
            motors[: share.size] = share[list(order)]
            clipped.append(np.clip(motors[: share.size], 0.0, 1.0))
            saturated = any((a != b).any() for a, b in zip(clipped, (thrust, torque, motors[: share.size])))
            motors[: share.size] = clipped[2]
        else:
            saturated = any((a != b).any() for a, b in zip(clipped, (thrust, torque)))
        return Px4Setpoint(clipped[0], clipped[1], motors, bool(saturated))

    def rotor_thrusts(self, rotor) -> np.ndarray:
        """Thrusts (N) of the layout's rotor variables: ``kt w^2`` of speeds (rad/s), thrusts as given."""
        unit = np.array([r.unit for r in self.layout.rotors])
        rotor = np.asarray(rotor, float)
        return unit * rotor * rotor if self.layout.speed_based else rotor.copy()

    def command(self, thrust, torque, joint_torques=()) -> Command:
        """The lift (N) and base torque (N m, FLU) of normalized thrust and torque setpoints (FRD),
        and the joint torques as given: the inverse of :meth:`setpoint` within its limits."""
        thrust, torque = numbers(thrust, "thrust", 3), numbers(torque, "torque", 3)
        return Command(-thrust[2] * self.max_thrust, body_to_px4(torque * self.max_torque), joint_torques)
