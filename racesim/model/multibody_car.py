"""The multibody car (issue [L], in progress): the paper's car as a tree of rigid bodies on a road (the plane
z = 0, or a Surface through :mod:`racesim.model.multibody_road`).

Built from the same car file as the paper's model (:class:`racesim.car.Car`: Table A2 chassis, the
corner springs and their Appendix 5 preloads, the tyres' radii) plus the data the paper does not give
(:class:`racesim.multibody_data.MultibodyCarData`).

Bodies (body axes x forward, y right, z down; world: a flat road at z = 0, z down)

* ``chassis`` (the sprung mass) on a free-flyer: the Table A2 car less the unsprung parts. Its frame
  is the Table A2 reference point at road level in the static garage state, so the chassis points
  P1-P7 sit at ``(x_i, y_i, -z_i)``. With ``driver=False`` the car is the driver-less set-up of
  Appendix 5 (mass ``sum M_ij``, mass centre ``(c, d)``), else the full car with its driver
  (:meth:`racesim.chassis.Chassis.mass_centre`); the mass centre height is Table A2's ``h``.
* per corner ``c`` (fr, fl, rr, rl): ``carrier_c`` on a curve joint whose coordinate is the corner's
  bump travel from the garage state (m, positive: the wheel moves up), placed at the garage wheel
  centre ``(x_c, y_c, -R_c)``; its curves give the track change, camber and bump steer
  (linear in the travel, from the params); front corners carry ``knuckle_c`` on a revolute steer
  joint about z; ``wheel_c`` spins on a revolute joint about y.

Force elements

* corner springs with the paper's rates: at zero travel a spring carries the set-up corner load less
  the unsprung weight, ``k_c (X_c + p_c) - m_u g`` (Appendix 5: ``k (X + p) = M_c g``);
* dampers and anti-roll bars (when their rates are positive); a stiff servo steers the knuckles;
* tyres: the radial force ``k_t delta + c_t d(delta)/dt`` (smoothly zero off the road) at the lowest
  point of the wheel's circle, where ``delta`` is the free radius less the distance from the wheel
  centre to the road along the wheel plane (the free radius is the tyre's rolling radius ``R_c`` plus
  its deflection under the set-up load, so the Table A2 radii are the loaded radii of the set-up);
  along the road the Tyre component's combined-slip forces at transient slips (relaxation lengths);
* the drive (the paper's power limit on the rear wheels, coupled by the locked axle's torsion), the
  brakes at the paper's balance, the aero map on the chassis at its dynamic ride heights.

State ``x = (q, v, kappa_c, alpha_c)``; controls ``(steering-wheel angle, throttle 0-1, brake 0-1)``;
:meth:`MultibodyCar.rates` gives ``dx/dt``. docs/model.md §7.2 lists the checks against the paper's
model and what is not built yet. Any registered Tyre component gives the tyre forces; one with camber
terms (``uses_camber``, the MF 6.1 tyre of :mod:`racesim.tyres.magic_formula`) gets each wheel's camber
relative to the road normal.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.car import Car
from racesim.chassis import CORNERS
from racesim.core.smooth import smooth_max
from racesim.multibody import Body, Curve, CurveJoint, FreeFlyer, MultibodyTree, Revolute, Transform
from racesim.multibody.forces import AntiRollBar, BumpStop, JointCoupling, JointDamper, JointSpring
from racesim.multibody.spatial import rotation
from racesim.multibody.tree import point_force
from racesim.multibody_data import MultibodyCarData

#: stiffness (N m/rad) and damping (N m s/rad) of the servo that holds a front wheel's steer angle
STEER_SERVO = (2e4, 200.0)
#: knuckle mass (kg) taken from a front carrier's, and its inertia (kg m^2)
KNUCKLE = (2.0, 0.05)
#: smoothing of the tyre's lift-off, m of deflection
LIFT_OFF_SMOOTH = 1e-4
#: the smallest wheel speed (m/s) the slips are divided by (below it they relax to the creep at this speed)
SLIP_SPEED_FLOOR = 1.0


def _slip_speed(vx: Any) -> Any:
    """``|vx|`` kept above :data:`SLIP_SPEED_FLOOR` (smoothly), the speed the slips are divided by, m/s."""
    return smooth_max(ca.fabs(vx), SLIP_SPEED_FLOOR, 0.1)


def _parallel_axis(r: np.ndarray) -> np.ndarray:
    return float(r @ r) * np.eye(3) - np.outer(r, r)


@attrs.frozen
class MultibodyCar:
    """The tree, its car and data, and what the tyre forces need (module docstring)."""

    tree: MultibodyTree
    car: Car
    params: MultibodyCarData
    driver: bool
    #: free tyre radius per corner, m
    free_radius: dict[str, float]
    #: the wheel body's index per corner
    wheels: dict[str, int]
    #: the carrier body's index per corner
    carriers: dict[str, int]
    #: the full car's mass centre in chassis coordinates (m); the aero loads act at the road point below it
    mass_centre: tuple[float, float, float]

    # ------------------------------------------------------------------ state
    @property
    def n_slips(self) -> int:
        """Transient slip states after ``(q, v)``: ``kappa_c`` then ``alpha_c`` per corner (fr, fl, rr, rl)."""
        return 8

    def split(self, x: Any) -> tuple[Any, Any, Any, Any]:
        """``(q, v, kappa, alpha)`` of a state column."""
        nq, nv = self.tree.nq, self.tree.nv
        return x[:nq], x[nq : nq + nv], x[nq + nv : nq + nv + 4], x[nq + nv + 4 : nq + nv + 8]

    # ------------------------------------------------------------------ tyres
    def wheel_centres(self, q: Any) -> dict[str, Any]:
        """Each wheel's centre (world, m)."""
        poses = self.tree.placements(q)
        return {c: poses[self.wheels[c]].r for c in CORNERS}

    def tyre_contacts(self, q: Any, v: Any, road: dict[str, Any] | None = None) -> dict[str, dict[str, Any]]:
        """Per corner: ``deflection`` (m) and its rate (m/s), the ``contact`` point (world, m), the wheel's
        ``pose``, its heading ``l`` and lateral ``t`` directions in the road plane (world), the hub's speeds
        ``vx``, ``vy`` along them (m/s) and the forward ``spin`` rate (rad/s).

        ``road`` gives per corner the road's tangent plane under the wheel (``point``, downward ``normal``;
        :class:`racesim.model.multibody_road.SurfaceRoad`); without it the road is the plane z = 0."""
        poses, velocities = self.tree.placements(q), self.tree.velocities(q, v)
        out = {}
        down = ca.DM([0.0, 0.0, 1.0])
        for c in CORNERS:
            X = poses[self.wheels[c]]
            centre = X.r
            if road is None:
                point, normal = ca.vertcat(centre[0], centre[1], 0), down
            else:
                point, normal = road[c]["point"], road[c]["normal"]
            axis = X.rotation[:, 1]
            d = normal - ca.dot(normal, axis) * axis
            d = d / ca.sqrt(ca.dot(d, d))
            along = ca.dot(d, normal)
            reach = ca.dot(point - centre, normal) / along  # from the centre along d to the road plane
            body_velocity = velocities[self.wheels[c]]
            hub = ca.mtimes(X.rotation, body_velocity[3:])  # the centre's velocity, world
            heading = ca.cross(axis, normal)
            heading = heading / ca.sqrt(ca.dot(heading, heading))
            lateral = ca.cross(normal, heading)
            out[c] = {
                "deflection": self.free_radius[c] - reach,
                "deflection_rate": ca.dot(hub, normal) / along,
                "contact": centre + reach * d,
                "pose": X,
                "normal": normal,
                "l": heading,
                "t": lateral,
                "vx": ca.dot(hub, heading),
                "vy": ca.dot(hub, lateral),
                "spin": -body_velocity[1],  # rolling forward turns the wheel about -y (y right, z down)
            }
        return out

    def kinematic_slips(self, contacts: dict[str, dict[str, Any]]) -> tuple[list[Any], list[Any]]:
        """The steady-state slip ratios ``(spin R - vx) / |vx|`` and slip angles ``-atan(vy / |vx|)`` (the
        paper model's signs), with ``|vx|`` kept above :data:`SLIP_SPEED_FLOOR`."""
        kappa, alpha = [], []
        for c in CORNERS:
            k = contacts[c]
            speed = _slip_speed(k["vx"])
            kappa.append((k["spin"] * self.car.tyres[c].radius - k["vx"]) / speed)
            alpha.append(-ca.atan(k["vy"] / speed))
        return kappa, alpha

    def tyre_normal_forces(self, q: Any, v: Any, contacts: dict | None = None) -> dict[str, Any]:
        """Radial tyre force per corner (N, positive pushing the wheel off the road)."""
        p = self.params
        out = {}
        for c, contact in (contacts or self.tyre_contacts(q, v)).items():
            delta = smooth_max(contact["deflection"], 0.0, LIFT_OFF_SMOOTH)
            on = delta / (delta + LIFT_OFF_SMOOTH)
            out[c] = p.tyre_vertical_stiffness * delta + on * p.tyre_vertical_damping * contact["deflection_rate"]
        return out

    def external_forces(self, q: Any, v: Any, slips: Any = None, road: dict[str, Any] | None = None,
                        contacts: dict[str, dict[str, Any]] | None = None) -> list[Any]:  # fmt: skip
        """The tyres' spatial forces on the wheels (body coordinates; radial only without ``slips``, else with
        the Tyre component's combined-slip forces at the transient slips) and the aero loads on the chassis;
        ``contacts``: :meth:`tyre_contacts` at ``(q, v, road)`` when the caller has them."""
        f_ext: list[Any] = [None] * len(self.tree.links)
        contacts = contacts or self.tyre_contacts(q, v, road)
        normal = self.tyre_normal_forces(q, v, contacts)
        for i, c in enumerate(CORNERS):
            contact = contacts[c]
            force = -normal[c] * contact["normal"]  # off the road (the normal points down)
            if slips is not None:
                kappa, alpha = slips
                component = self.car.tyres[c]
                if component.uses_camber:  # the wheel's lean from the road normal, top to the right positive
                    camber = ca.asin(ca.dot(contact["pose"].rotation[:, 1], contact["normal"]))
                    tyre = component.forces_cambered(kappa[i], alpha[i], -normal[c], camber)
                else:
                    tyre = component.forces(kappa[i], alpha[i], -normal[c])
                force = force + tyre.fx * contact["l"] + tyre.fy * contact["t"]
            X = contact["pose"]
            f_ext[self.wheels[c]] = point_force(X, X.point(contact["contact"]), force)
        if slips is not None and self.car.aero is not None:
            plane = None if road is None else (road["chassis"]["point"], road["chassis"]["normal"])
            f_ext[0] = self.aero_force(q, v, plane)
        return f_ext

    def chassis_posture(self, q: Any, v: Any, plane: tuple[Any, Any] | None = None) -> dict[str, Any]:
        """Ride heights (P5; mean of P3, P4; m) above the road plane ``plane = (point, downward normal)``
        under the chassis (default z = 0), roll (right side down positive) and pitch (nose up positive, rad)
        relative to it, forward and lateral speed (m/s, chassis axes) and side-slip (rad) of the chassis."""
        X = self.tree.placements(q)[0]
        ch = self.car.chassis
        point, normal = plane if plane is not None else (ca.DM.zeros(3), ca.DM([0.0, 0.0, 1.0]))

        def height(p: Any) -> Any:
            return ca.dot(point - X.inverse_point(ca.DM([p[0], p[1], -p[2]])), normal)

        R = X.rotation
        vel = self.tree.velocities(q, v)[0]
        u, w = vel[3], vel[4]
        return {
            "front_ride_height": height(ch.p5),
            "rear_ride_height": (height(ch.p3) + height(ch.p4)) / 2,
            "roll": ca.asin(ca.dot(R[:, 1], normal)),
            "pitch": ca.asin(-ca.dot(R[:, 0], normal)),
            "u": u,
            "v": w,
            "sideslip": ca.atan(w / smooth_max(u, SLIP_SPEED_FLOOR, 0.1)),
        }

    def heading(self, q: Any) -> Any:
        """The chassis yaw angle in the world (rad, about z down: positive turned right) and its position
        ``(x, y)`` (m)."""
        X = self.tree.placements(q)[0]
        R = X.rotation
        return ca.atan2(R[1, 0], R[0, 0]), X.r[0], X.r[1]

    def aero_force(self, q: Any, v: Any, plane: tuple[Any, Any] | None = None) -> Any:
        """The aero map's forces and moments (A7)-(A12) on the chassis at its dynamic ride heights, roll and
        side-slip, applied at the road point below the full car's mass centre (where the paper's model sums
        them, comments below)."""
        post = self.chassis_posture(q, v, plane)
        loads = self.car.aero.loads(post["u"], post["front_ride_height"], post["rear_ride_height"], post["roll"],
                                    post["sideslip"])  # fmt: skip
        force = ca.vertcat(loads.f_ax, loads.f_ay, -loads.f_az)  # the paper's F_z = ... - F_az (z down)
        # the paper's roll and pitch sums (44), (45) are the negatives of the moments about body x and y (an
        # upward front load enters (45) as a_c F_z with F_z < 0), and the map's CM_x, CM_y follow them
        # (racesim/aero/synthetic.py); its yaw sum (46) is the moment about z
        moment = ca.vertcat(-loads.m_ax, -loads.m_ay, loads.m_az)
        # the paper sums the aero forces with the tyre forces in F_x, F_y (41), (42), whose moments (44), (45)
        # take them at the road (-h F_x, h F_y): the map's loads act at the road point below the mass centre
        at = ca.DM([self.mass_centre[0], self.mass_centre[1], 0.0])
        return ca.vertcat(moment + ca.cross(at, force), force)

    def applied_torques(self, q: Any, v: Any, controls: Any, spin: dict[str, Any] | None = None) -> Any:
        """Joint forces of the driver's controls ``(steering-wheel angle (rad), throttle 0-1, brake 0-1)``:
        the steering servo on the knuckles, the power-limited drive shared by the rear wheels (the locked
        differential is the element coupling their spins) and the brakes at the paper's balance. ``spin``: the
        wheels' forward spin rates (rad/s) when the caller has them (:meth:`tyre_contacts`)."""
        p, pt = self.params, self.car.powertrain.params
        tree = self.tree
        tau = [0] * tree.nv
        steer = controls[0] / p.rack_ratio
        for c in ("fr", "fl"):
            knuckle = tree.links[tree.index(f"knuckle_{c}")]
            angle, rate = q[knuckle.q_index.start], v[knuckle.v_index.start]
            tau[knuckle.v_index.start] = STEER_SERVO[0] * (steer - angle) - STEER_SERVO[1] * rate
        if spin is None:
            velocities = tree.velocities(q, v)
            spin = {c: -velocities[self.wheels[c]][1] for c in CORNERS}
        rear_spin = smooth_max((spin["rr"] + spin["rl"]) / 2, 1.0, 0.1)
        drive = ca.fmin(controls[1] * pt.p_max / rear_spin, p.max_drive_torque)
        brake = controls[2] * p.brake_torque_max
        front_share = 1 - pt.brake_balance  # the paper's (55) read literally (MODEL_NOTES §3)
        forward = {
            "rr": drive / 2 - brake * (1 - front_share) / 2 * ca.tanh(spin["rr"] / 0.5),
            "rl": drive / 2 - brake * (1 - front_share) / 2 * ca.tanh(spin["rl"] / 0.5),
            "fr": -brake * front_share / 2 * ca.tanh(spin["fr"] / 0.5),
            "fl": -brake * front_share / 2 * ca.tanh(spin["fl"] / 0.5),
        }
        for c in CORNERS:
            tau[tree.links[self.wheels[c]].v_index.start] = -forward[c]  # a forward torque turns the wheel about -y
        return ca.vertcat(*tau)

    def rates(self, x: Any, controls: Any, road: dict[str, Any] | None = None) -> Any:
        """``dx/dt`` of the driving car: configuration rates, accelerations, transient slip rates
        ``(|vx| / sigma) (slip_kinematic - slip)``; ``road`` as :meth:`tyre_contacts` takes it."""
        q, v, kappa, alpha = self.split(x)
        contacts = self.tyre_contacts(q, v, road)
        k_kin, a_kin = self.kinematic_slips(contacts)
        p = self.params
        speeds = [_slip_speed(contacts[c]["vx"]) for c in CORNERS]
        slip_rates = [speeds[i] / p.relaxation_length_x * (k_kin[i] - kappa[i]) for i in range(4)]
        slip_rates += [speeds[i] / p.relaxation_length_y * (a_kin[i] - alpha[i]) for i in range(4)]
        f_ext = self.external_forces(q, v, (kappa, alpha), road, contacts)
        tau = self.applied_torques(q, v, controls, {c: contacts[c]["spin"] for c in CORNERS})
        acc = self.tree.dynamics(q, v, tau, f_ext)
        return ca.vertcat(self.tree.configuration_rate(q, v), acc, *slip_rates)

    def accelerations(self, q: Any, v: Any, tau: Any) -> Any:
        """Forward dynamics with the force elements, gravity and the radial tyre forces only (a car on scale
        pads: no horizontal tyre forces, no aero)."""
        return self.tree.dynamics(q, v, tau, self.external_forces(q, v))

    def rolling_state(self, speed: float, rest: dict[str, Any] | None = None) -> np.ndarray:
        """A state rolling straight ahead at ``speed`` (m/s) from the rest posture (``static_equilibrium``)."""
        rest = rest or self.static_equilibrium()
        q = np.asarray(self.configuration(rest["z"], rest["roll"], rest["pitch"], list(rest["travel"].values())))
        v = np.zeros(self.tree.nv)
        v[0] = speed
        for c in CORNERS:
            v[self.tree.links[self.wheels[c]].v_index.start] = -speed / float(self.car.tyres[c].radius)
        return np.r_[q.ravel(), v, np.zeros(8)]

    # ------------------------------------------------------------------ statics
    def configuration(self, z: Any, roll: Any, pitch: Any, travels: Any) -> Any:
        """``q`` for the chassis at height ``z`` (m, down positive), ``roll`` (about x), ``pitch`` (about y)
        (rad) and the four bump travels (m); steer and wheel angles zero."""
        R = ca.mtimes(rotation((0, 1, 0), pitch), rotation((1, 0, 0), roll))
        quat = _quaternion(R)
        q = [0.0, 0.0, z, *[quat[i] for i in range(4)]]
        for c, travel in zip(CORNERS, [travels[i] for i in range(4)]):
            q.append(travel)
            if c.startswith("f"):
                q.append(0.0)  # steer
            q.append(0.0)  # wheel angle
        return ca.vertcat(*q)

    def static_equilibrium(self) -> dict[str, Any]:
        """The car at rest on scale pads (vertical tyre forces only): chassis height, roll, pitch, travels,
        the four tyre loads (N), and the front and rear ride heights (P5; mean of P3, P4; m)."""
        u = ca.SX.sym("u", 7)
        q = self.configuration(u[0], u[1], u[2], u[3:7])
        zero = ca.DM.zeros(self.tree.nv)
        tau_e, f_e = self.tree.element_forces(q, zero)
        f_t = self.external_forces(q, zero)
        f_all = [a if b is None else (b if a is None else a + b) for a, b in zip(f_e, f_t)]
        generalized = self.tree.rnea(q, zero, zero, f_all) - tau_e
        rows = [2, 3, 4] + [self.tree.links[self.carriers[c]].v_index.start for c in CORNERS]
        residual = ca.vertcat(*[generalized[r] for r in rows])
        solver = ca.rootfinder("statics", "newton", ca.Function("g", [u], [residual]), {"abstol": 1e-10})
        sol = np.asarray(solver(np.zeros(7))).ravel()
        q_static = self.configuration(*sol[:3], sol[3:7])
        loads = {c: float(f) for c, f in self.tyre_normal_forces(q_static, zero).items()}
        chassis_pose = self.tree.placements(q_static)[0]
        ch = self.car.chassis
        heights = {}
        for name in ("p3", "p4", "p5"):
            x, y, z = getattr(ch, name)
            heights[name] = -float(chassis_pose.inverse_point(ca.DM([x, y, -z]))[2])
        residual_fn = ca.Function("r", [u], [residual])
        return {
            "z": sol[0],
            "roll": sol[1],
            "pitch": sol[2],
            "travel": dict(zip(CORNERS, sol[3:7])),
            "loads": loads,
            "front_ride_height": heights["p5"],
            "rear_ride_height": (heights["p3"] + heights["p4"]) / 2,
            "residual": float(np.abs(np.asarray(residual_fn(sol))).max()),
        }


def _quaternion(R: Any) -> Any:
    """A unit quaternion ``(x, y, z, w)`` of a rotation matrix near the identity (w > 0)."""
    w = ca.sqrt(1 + R[0, 0] + R[1, 1] + R[2, 2]) / 2
    return ca.vertcat((R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w), w)


def _linear(gain: float, name: str) -> Curve:
    return Curve([-0.2, 0.2], [-0.2 * gain, 0.2 * gain], name=name)


def build(car: Car, params: MultibodyCarData | None = None, *, driver: bool = True) -> MultibodyCar:
    """The multibody car of ``car`` (module docstring); ``driver=False``: the driver-less set-up of Appendix 5."""
    p = params or MultibodyCarData()
    ch = car.chassis
    g = ch.g
    setup = car.static_setup()
    k = car.suspension.rates()
    radius = {c: float(car.tyres[c].params.radius) for c in CORNERS}
    positions = {c: np.array([*ch.corner_positions()[c], -radius[c]]) for c in CORNERS}
    unsprung = {c: p.unsprung_mass_front if c.startswith("f") else p.unsprung_mass_rear for c in CORNERS}
    if driver:
        mass = ch.mass
        x_cg, y_cg = ch.mass_centre()
    else:
        mass = ch.setup_mass
        x_cg, y_cg = setup.c, setup.d
    r_cg = np.array([x_cg, y_cg, -ch.h])
    m_s = mass - sum(unsprung.values())
    r_s = (mass * r_cg - sum(unsprung[c] * positions[c] for c in CORNERS)) / m_s
    carrier_I = p.carrier_inertia * np.eye(3)
    wheel_I = np.diag([0.55 * p.wheel_spin_inertia, p.wheel_spin_inertia, 0.55 * p.wheel_spin_inertia])
    I_full = np.diag([ch.i_xx, ch.i_yy, ch.i_zz])
    I_s = I_full - m_s * _parallel_axis(r_s - r_cg)
    for c in CORNERS:
        I_s = I_s - carrier_I - wheel_I - unsprung[c] * _parallel_axis(positions[c] - r_cg)
    tree = MultibodyTree(gravity=(0.0, 0.0, g))
    tree.add(Body("chassis", m_s, tuple(r_s), I_s), FreeFlyer())
    wheels, carriers = {}, {}
    static_load = dict(zip(CORNERS, (m * g for m in ch.corner_masses)))
    for i, c in enumerate(CORNERS):
        front = c.startswith("f")
        side = 1.0 if c.endswith("r") else -1.0
        gains = {
            "camber": p.camber_gain_front if front else p.camber_gain_rear,
            "toe": p.bump_steer_front if front else p.bump_steer_rear,
            "track": p.track_change_front if front else p.track_change_rear,
        }
        joint = CurveJoint(
            translation=(
                Curve.constant(0.0),
                _linear(side * gains["track"], f"track_change_{c}"),
                _linear(-1.0, f"bump_{c}"),
            ),
            angles=(
                _linear(side * gains["camber"], f"camber_{c}"),
                Curve.constant(0.0),
                _linear(side * gains["toe"], f"bump_steer_{c}"),
            ),
        )
        carrier_mass = unsprung[c] - p.wheel_mass - (KNUCKLE[0] if front else 0.0)
        carriers[c] = tree.add(
            Body(f"carrier_{c}", carrier_mass, inertia=carrier_I),
            joint,
            parent="chassis",
            placement=Transform.from_pose(np.eye(3), positions[c]),
        )
        hub = f"carrier_{c}"
        if front:
            tree.add(Body(f"knuckle_{c}", KNUCKLE[0], inertia=KNUCKLE[1] * np.eye(3)), Revolute((0, 0, 1)), parent=hub)
            hub = f"knuckle_{c}"
        spin_I = wheel_I.copy()
        if not front:  # the engine and driveline turn with the rear wheels (a locked differential): half of
            # their inertia on each, as a disc on the wheel's axis (spin I/2, the other axes I/4 each)
            spin_I = spin_I + np.diag([0.25, 0.5, 0.25]) * p.drivetrain_inertia
        wheels[c] = tree.add(Body(f"wheel_{c}", p.wheel_mass, inertia=spin_I), Revolute((0, 1, 0)), parent=hub)
        preload = k[i] * (setup.X[i] + setup.p[i]) - unsprung[c] * g  # the sprung share of k (X + p) = M_c g
        tree.add_element(JointSpring(f"carrier_{c}", float(k[i]), preload=float(preload)))
        progression = p.spring_progression_front if front else p.spring_progression_rear
        if progression is not None:  # added to the linear spring, nothing at the set-up's zero travel
            travels, forces = zip(*progression)
            tree.add_element(JointSpring(f"carrier_{c}", Curve(travels, forces, monotonic="increasing",
                                                               name=f"spring_progression_{c}")))  # fmt: skip
        curve = p.damper_curve_front if front else p.damper_curve_rear
        damping = p.damper_front if front else p.damper_rear
        if curve is not None:
            speeds, forces = zip(*curve)
            tree.add_element(JointDamper(f"carrier_{c}", Curve(speeds, forces, monotonic="increasing",
                                                               name=f"damper_curve_{c}")))  # fmt: skip
        elif damping > 0:
            tree.add_element(JointDamper(f"carrier_{c}", damping))
        if p.bump_stop_stiffness > 0:  # the travel coordinate is bump positive, zero at the set-up
            gap = p.bump_stop_gap_front if front else p.bump_stop_gap_rear
            tree.add_element(BumpStop(f"carrier_{c}", p.bump_stop_stiffness, upper=gap, lower=-p.rebound_gap,
                                      smooth=1e-4))  # fmt: skip
    tree.add_element(JointCoupling("wheel_rr", "wheel_rl", p.axle_torsional_stiffness, p.axle_torsional_damping))
    for axle, bar in (("f", p.anti_roll_bar_front), ("r", p.anti_roll_bar_rear)):
        if bar > 0:
            tree.add_element(AntiRollBar(f"carrier_{axle}l", f"carrier_{axle}r", bar))
    free_radius = {c: radius[c] + static_load[c] / p.tyre_vertical_stiffness for c in CORNERS}
    return MultibodyCar(tree, car, p, driver, free_radius, wheels, carriers, tuple(float(v) for v in r_cg))
