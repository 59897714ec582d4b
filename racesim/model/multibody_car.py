"""The multibody car (issue [L], in progress): the paper's car as a tree of rigid bodies on a flat road.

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
* dampers, anti-roll bars (when their rates are positive) and a stiff steering servo;
* tyres: the radial force ``k_t delta + c_t d(delta)/dt`` (smoothly zero off the road) at the lowest
  point of the wheel's circle, where ``delta`` is the free radius less the distance from the wheel
  centre to the road along the wheel plane. The free radius is the tyre's rolling radius ``R_c`` plus
  its deflection under the set-up load, so the Table A2 radii are the loaded radii of the set-up.

Not built yet (see the issue's closing note): the tyres' horizontal forces (slips from wheel spin,
relaxation lengths), road contact on a curved or cambered Surface, the drivetrain and brakes, drivers
and the simulate command.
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
from racesim.multibody.forces import AntiRollBar, JointDamper, JointSpring
from racesim.multibody.spatial import rotation
from racesim.multibody.tree import point_force
from racesim.multibody_data import MultibodyCarData

#: stiffness (N m/rad) and damping (N m s/rad) of the servo that holds a front wheel's steer angle
STEER_SERVO = (2e4, 200.0)
#: knuckle mass (kg) taken from a front carrier's, and its inertia (kg m^2)
KNUCKLE = (2.0, 0.05)
#: smoothing of the tyre's lift-off, m of deflection
LIFT_OFF_SMOOTH = 1e-4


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

    # ------------------------------------------------------------------ tyres
    def tyre_contacts(self, q: Any, v: Any) -> dict[str, dict[str, Any]]:
        """Per corner: ``deflection`` (m), its rate (m/s), the contact point (world, m) and the wheel's pose."""
        poses, velocities = self.tree.placements(q), self.tree.velocities(q, v)
        out = {}
        down = ca.DM([0.0, 0.0, 1.0])
        for c in CORNERS:
            X = poses[self.wheels[c]]
            centre = X.r
            axis = X.rotation[:, 1]
            d = down - ca.dot(down, axis) * axis
            d = d / ca.sqrt(ca.dot(d, d))
            reach = -centre[2] / d[2]  # from the centre along d to the road z = 0
            contact = centre + reach * d
            w_world = ca.mtimes(X.rotation, velocities[self.wheels[c]][3:])  # the centre's velocity
            out[c] = {
                "deflection": self.free_radius[c] - reach,
                "deflection_rate": w_world[2] / d[2],
                "contact": contact,
                "pose": X,
            }
        return out

    def tyre_normal_forces(self, q: Any, v: Any) -> dict[str, Any]:
        """Radial tyre force per corner (N, positive pushing the wheel off the road)."""
        p = self.params
        out = {}
        for c, contact in self.tyre_contacts(q, v).items():
            delta = smooth_max(contact["deflection"], 0.0, LIFT_OFF_SMOOTH)
            on = delta / (delta + LIFT_OFF_SMOOTH)
            out[c] = p.tyre_vertical_stiffness * delta + on * p.tyre_vertical_damping * contact["deflection_rate"]
        return out

    def external_forces(self, q: Any, v: Any) -> list[Any]:
        """The tyres' spatial forces on the wheels (body coordinates), one entry per body."""
        f_ext: list[Any] = [None] * len(self.tree.links)
        normal = self.tyre_normal_forces(q, v)
        for c, contact in self.tyre_contacts(q, v).items():
            X = contact["pose"]
            force = ca.vertcat(0, 0, -normal[c])  # up (z down)
            f_ext[self.wheels[c]] = point_force(X, X.point(contact["contact"]), force)
        return f_ext

    def accelerations(self, q: Any, v: Any, tau: Any) -> Any:
        """Forward dynamics with the force elements, gravity and the tyres."""
        return self.tree.dynamics(q, v, tau, self.external_forces(q, v))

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
            tree.add_element(JointSpring(f"knuckle_{c}", STEER_SERVO[0]))
            tree.add_element(JointDamper(f"knuckle_{c}", STEER_SERVO[1]))
            hub = f"knuckle_{c}"
        wheels[c] = tree.add(Body(f"wheel_{c}", p.wheel_mass, inertia=wheel_I), Revolute((0, 1, 0)), parent=hub)
        preload = k[i] * (setup.X[i] + setup.p[i]) - unsprung[c] * g  # the sprung share of k (X + p) = M_c g
        tree.add_element(JointSpring(f"carrier_{c}", float(k[i]), preload=float(preload)))
        damping = p.damper_front if front else p.damper_rear
        if damping > 0:
            tree.add_element(JointDamper(f"carrier_{c}", damping))
    for axle, bar in (("f", p.anti_roll_bar_front), ("r", p.anti_roll_bar_rear)):
        if bar > 0:
            tree.add_element(AntiRollBar(f"carrier_{axle}l", f"carrier_{axle}r", bar))
    free_radius = {c: radius[c] + static_load[c] / p.tyre_vertical_stiffness for c in CORNERS}
    return MultibodyCar(tree, car, p, driver, free_radius, wheels, carriers)
