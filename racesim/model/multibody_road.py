"""The 3D road under each wheel of the multibody car: a Surface's centre line, frame and camber as CasADi
MX expressions, and the projection of a wheel centre onto it (issue [L]).

For a road surface (:class:`racesim.surfaces.road.RoadSurface`: a flat ribbon or variable camber) with
centre line ``x_C(s)``, Darboux frame ``R(s) = Rz(theta) Ry(mu) Rx(phi)`` (columns ``t, n, m``; inertial
axes, z down) and camber height ``m(s, n) = n^2 (a2 + n (a3 + n a4))`` (eq. 40), a point ``p`` has its own
``s``, where ``g(s) = (p - x_C(s)) . t(s) = 0``. The projection takes one Newton step from a reference
``s_0`` (the car's own ``s``) with the exact slope ``g'(s_0) = -(1 - (p - x_C) . t'(s_0))``, a second with the
same slope from the frame at that ``s_1``, and builds the contact from the frame at ``s_2``: ``n = (p -
x_C(s_2)) . n(s_2)``, the road point ``x_C + delta t + n n + m m`` with the last residual ``delta = (p -
x_C(s_2)) . t(s_2)``. Against a root-finder on the centre line (``tests/model/test_multibody_road.py``: wheel
centres up to 2 m along the road from ``s_0``, anywhere across it) the road point is within 1.1e-6 m on the
curved Darlington and on a 23 m ring banked 10 deg (the corpus' tightest corners). Five points (four wheels
and the chassis origin) share the frame and its ``s``-derivative at ``s_0``: a rate evaluation evaluates the
frame eleven times. The earlier projection, three slope-one Newton steps per point, took twenty (and four
more for the driver's own projection of the chassis) and missed the road point by 3.4 cm on that ring: its
error shrinks only by ``n / R`` a step.

The road there is the tangent plane through ``x_P(s, n) = x_C + n n + m m`` with the downward normal
``e_m`` of ``d_s x_P x d_n x_P`` (the ``s``-derivative of the camber height left out: it changes with ``s``
over tens of metres).

``x_C(s)`` is a cubic B-spline through the centre line sampled every :data:`POSITION_STEP` m (the
surface integrates its tangent numerically; the spline reproduces it to about 1e-6 m).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from racesim.chassis import CORNERS

#: spacing of the centre-line samples of the symbolic ``x_C(s)``, m
POSITION_STEP = 1.0


def _rotation(theta: Any, mu: Any, phi: Any) -> Any:
    ct, st, cm, sm, cp, sp = ca.cos(theta), ca.sin(theta), ca.cos(mu), ca.sin(mu), ca.cos(phi), ca.sin(phi)
    Rz = ca.vertcat(ca.horzcat(ct, -st, 0), ca.horzcat(st, ct, 0), ca.horzcat(0, 0, 1))
    Ry = ca.vertcat(ca.horzcat(cm, 0, sm), ca.horzcat(0, 1, 0), ca.horzcat(-sm, 0, cm))
    Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cp, -sp), ca.horzcat(0, sp, cp))
    return ca.mtimes(Rz, ca.mtimes(Ry, Rx))


class SurfaceRoad:
    """The road of a :class:`~racesim.surfaces.road.RoadSurface` for the multibody car (module docstring)."""

    def __init__(self, surface: Any) -> None:
        if not hasattr(surface, "centre"):
            raise ValueError(f"{type(surface).__name__}: the multibody car needs a road surface with a centre line")
        self.surface = surface
        centre = surface.centre
        self.length = float(centre.length)
        n = max(int(np.ceil(self.length / POSITION_STEP)), 8)
        grid = np.linspace(0.0, self.length, n + 1)
        points = centre.position(grid[:-1])
        points = np.vstack([points, points[0]])  # closed: x_C(L) = x_C(0)
        self._position = ca.interpolant("centre_position", "bspline", [grid], points.T.ravel(order="F"))
        s = ca.MX.sym("s")
        sw = s - self.length * ca.floor(s / self.length)
        E = centre.spline.symbolic(sw)
        theta = E[0] + centre.rate * sw
        R = _rotation(theta, E[1], E[2])
        self._frame = ca.Function("road_frame", [s], [ca.reshape(self._position(sw), 3, 1), R, E[5:8]])
        # t'(s) = d/ds (cos th cos mu, sin th cos mu, -sin mu) from the heading and inclination rates
        E1 = centre.spline.symbolic(sw, 1)
        theta_s, mu_s = E1[0] + centre.rate, E1[1]
        ct, st, cm, sm = ca.cos(theta), ca.sin(theta), ca.cos(E[1]), ca.sin(E[1])
        tangent_rate = theta_s * ca.vertcat(-st * cm, ct * cm, 0) + mu_s * ca.vertcat(-ct * sm, -st * sm, -cm)
        self._reference = ca.Function("road_reference", [s], [ca.reshape(self._position(sw), 3, 1), R[:, 0],
                                                               tangent_rate])  # fmt: skip

    def under(self, p: Any, s_guess: Any) -> dict[str, Any]:
        """The road under the point ``p`` (3, inertial, m) near ``s_guess`` (m, within a few metres): its
        ``s``, ``n`` (m), the road point (3) and the downward unit normal (3), the tangent (3); MX."""
        return self.under_many([p], s_guess)[0]

    def under_many(self, points: list[Any], s_ref: Any, velocities: list[Any] | None = None) -> list[dict[str, Any]]:
        """:meth:`under` for several points near ``s_ref``, sharing the frame there (module docstring). With
        ``velocities`` (m/s, one per point, or None), a point's entry also has ``s_rate``, the rate (m/s) of
        its projection from the frame at ``s_ref``: ``p_dot . t / (1 - (p - x_C) . t')``."""
        x_0, t_0, t_rate = self._reference(s_ref)
        found = []
        for i, p in enumerate(points):
            d = p - x_0
            stretch = 1 - ca.dot(d, t_rate)  # -g'(s_ref): ds of the point's foot per metre along t
            s_1 = s_ref + ca.dot(d, t_0) / stretch
            x_c, R, _ = self._frame(s_1)
            s_2 = s_1 + ca.dot(p - x_c, R[:, 0]) / stretch  # a second step with the first's slope
            x_c, R, a = self._frame(s_2)
            t, nn, m = R[:, 0], R[:, 1], R[:, 2]
            d = p - x_c
            delta, n = ca.dot(d, t), ca.dot(d, nn)
            height = n * n * (a[0] + n * (a[1] + n * a[2]))
            slope = n * (2 * a[0] + n * (3 * a[1] + 4 * n * a[2]))  # dm/dn
            normal = m - slope * nn
            normal = normal / ca.sqrt(ca.dot(normal, normal))
            point = x_c + delta * t + n * nn + height * m
            found.append({"s": s_2 + delta / stretch, "n": n, "point": point, "normal": normal, "tangent": t})
            if velocities is not None and velocities[i] is not None:
                found[-1]["s_rate"] = ca.dot(velocities[i], t_0) / stretch
        return found

    def pose(self, s: float, n: float) -> tuple[np.ndarray, np.ndarray]:
        """The road point (3, m) and frame (3x3, columns t, n, normal) at numeric ``(s, n)``: a start pose."""
        x_c, R, a = (np.asarray(v, dtype=float) for v in self._frame(s))
        a = a.ravel()
        height = n * n * (a[0] + n * (a[1] + n * a[2]))
        slope = n * (2 * a[0] + n * (3 * a[1] + 4 * n * a[2]))
        normal = R[:, 2] - slope * R[:, 1]
        normal /= np.linalg.norm(normal)
        lateral = np.cross(normal, R[:, 0])
        lateral /= np.linalg.norm(lateral)
        return x_c.ravel() + n * R[:, 1] + height * R[:, 2], np.column_stack(
            [np.cross(lateral, normal), lateral, normal]
        )


#: rate (1/s) at which ``s_car`` relaxes onto the chassis origin's projection (it also moves at the
#: projection's own rate, so it only takes out drift)
S_CAR_RELAXATION = 10.0


def car_rate_function(car: Any) -> ca.Function:
    """``(x, u, points, normals) -> dx/dt`` (SX) of the multibody car ``car``
    (:class:`racesim.model.multibody_car.MultibodyCar`) on given road planes: ``points`` and ``normals`` (3 x 5,
    inertial, m and unit) under the four wheels (:data:`~racesim.chassis.CORNERS`) and the chassis origin;
    ``u`` is (steering-wheel angle, throttle, brake)."""
    tree = car.tree
    n_state = tree.nq + tree.nv + car.n_slips
    x = ca.SX.sym("x", n_state)
    u = ca.SX.sym("u", 3)
    P = ca.SX.sym("road_points", 3, 5)
    N = ca.SX.sym("road_normals", 3, 5)
    plane = {c: {"point": P[:, i], "normal": N[:, i]} for i, c in enumerate(CORNERS)}
    plane["chassis"] = {"point": P[:, 4], "normal": N[:, 4]}
    # common subexpressions merged (the tree's kinematics repeat in the force elements): 8774 -> 7085 operations
    rates = ca.cse([car.rates(x, u, plane)])
    return ca.Function("mb_rates", [x, u, P, N], rates, ["x", "u", "points", "normals"], ["dx"])


def contact_function(car: Any, road: SurfaceRoad) -> ca.Function:
    """``x -> (points, normals, s, n, tangent, normal, ds)`` (MX): for the car's state followed by ``s_car``
    (m), the road planes under the four wheels and the chassis origin (3 x 5, as :func:`car_rate_function`
    takes them), the chassis origin's own ``s`` and ``n`` (m), the road's tangent and downward normal there,
    and ``d s_car / dt`` (m/s): the projection's rate plus :data:`S_CAR_RELAXATION` times its lag."""
    tree = car.tree
    n_state = tree.nq + tree.nv + car.n_slips
    q = ca.SX.sym("q", tree.nq)
    v = ca.SX.sym("v", tree.nv)
    centres = car.wheel_centres(q)
    chassis = tree.placements(q)[0]
    chassis_velocity = ca.mtimes(chassis.rotation, tree.velocities(q, v)[0][3:])
    points_fn = ca.Function("wheel_points", [q, v], ca.cse([ca.horzcat(*[centres[c] for c in CORNERS]), chassis.r,
                                                             chassis_velocity]))  # fmt: skip
    X = ca.MX.sym("x", n_state + 1)
    s_car = X[n_state]
    wheels, origin, velocity = points_fn(X[: tree.nq], X[tree.nq : tree.nq + tree.nv])
    under = road.under_many([wheels[:, i] for i in range(4)] + [origin], s_car, [None] * 4 + [velocity])
    below = under[4]
    ds = below["s_rate"] + S_CAR_RELAXATION * (below["s"] - s_car)
    return ca.Function(
        "mb_road_contact", [X],
        [ca.horzcat(*[r["point"] for r in under]), ca.horzcat(*[r["normal"] for r in under]), below["s"],
         below["n"], below["tangent"], below["normal"], ds],
        ["x"], ["points", "normals", "s", "n", "tangent", "normal", "ds"],
    )  # fmt: skip


def rate_function(car: Any, road: SurfaceRoad) -> ca.Function:
    """``(x, u) -> dx/dt`` (MX) of the multibody car ``car`` on ``road``: ``x`` is the car's state followed by
    ``s_car`` (m), the centre-line distance of the chassis origin, from which each wheel's ``s`` is found
    (:func:`contact_function`); ``u`` is (steering-wheel angle, throttle, brake)."""
    n_state = car.tree.nq + car.tree.nv + car.n_slips
    contact = contact_function(car, road)
    rates = car_rate_function(car)
    X = ca.MX.sym("x", n_state + 1)
    U = ca.MX.sym("u", 3)
    c = contact(x=X)
    dx = rates(X[:n_state], U, c["points"], c["normals"])
    return ca.Function("mb_road_rates", [X, U], [ca.vertcat(dx, c["ds"])], ["x", "u"], ["dx"])


def quaternion(R: np.ndarray) -> np.ndarray:
    """The unit quaternion ``(x, y, z, w)`` of a rotation matrix (Shepperd's method: any rotation)."""
    R = np.asarray(R, dtype=float)
    trace = np.trace(R)
    if trace > max(R[0, 0], R[1, 1], R[2, 2]):
        w = np.sqrt(1.0 + trace) / 2
        q = [(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w), w]
    else:
        i = int(np.argmax([R[0, 0], R[1, 1], R[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        r = np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / (2 * r)]
        q[i] = r / 2
        q[j] = (R[j, i] + R[i, j]) / (2 * r)
        q[k] = (R[k, i] + R[i, k]) / (2 * r)
    q = np.asarray(q)
    return q / np.linalg.norm(q)


def state_on_road(car: Any, road: SurfaceRoad, s: float, n: float, speed: float, yaw_rate: float = 0.0) -> np.ndarray:
    """The car's rest posture (:meth:`~racesim.model.multibody_car.MultibodyCar.static_equilibrium`) carried onto
    the road at ``(s, n)``, rolling at ``speed`` (m/s) along the road with ``yaw_rate`` (rad/s, about the
    chassis z), transient slips zero, followed by ``s_car = s``."""
    flat = car.rolling_state(speed)
    tree = car.tree
    q = flat[: tree.nq].copy()
    point, frame = road.pose(s, n)
    rest = tree.placements(q)[0]
    R_rest = np.asarray(ca.DM(rest.rotation))
    q[:3] = point + frame @ np.asarray(ca.DM(rest.r)).ravel()
    q[3:7] = quaternion(frame @ R_rest)
    v = flat[tree.nq : tree.nq + tree.nv].copy()
    v[5] = yaw_rate
    return np.r_[q, v, flat[tree.nq + tree.nv :], s]


def tyre_loads(car: Any, road: SurfaceRoad, x: np.ndarray) -> dict[str, float]:
    """The radial tyre forces (N) at a numeric state ``x`` (the car's state and ``s_car``) on ``road``."""
    tree = car.tree
    q = ca.DM(x[: tree.nq])
    v = ca.DM(x[tree.nq : tree.nq + tree.nv])
    s_car = float(x[tree.nq + tree.nv + car.n_slips])
    s = ca.MX.sym("s")
    p = ca.MX.sym("p", 3)
    under = road.under(p, s)
    under_fn = ca.Function("under", [p, s], [under["point"], under["normal"]])
    plane = {}
    for c, centre in car.wheel_centres(q).items():
        point, normal = under_fn(centre, s_car)
        plane[c] = {"point": point, "normal": normal}
    return {c: float(f) for c, f in car.tyre_normal_forces(q, v, car.tyre_contacts(q, v, plane)).items()}
