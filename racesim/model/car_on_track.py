"""One car on one road surface: equations (41)–(52), the kinematic constraints (23), (28),
(15), the gravity projections of Section 4 and the fourth equation (A14), in implicit form.

Symbols and units (body axes x forward, y right, z down; corner order fr, fl, rr, rl):

=================  =================================================  ========
symbol             meaning                                            units
=================  =================================================  ========
u, v               body-frame velocity of the mass centre (ground)    m/s
n, chi             lateral position, heading relative to d_s x_P      m, rad
omega_x,y,z        body angular velocity                              rad/s
delta              front steer angle                                  rad
kappa_ij           longitudinal slip of wheel ij (state)              -
F_ijz              normal load of wheel ij (algebraic, negative)      N
F_ijx, F_ijy       tyre forces in the wheel frame                     N
G_x, G_y, G_z      gravity in body axes (M g times the projection)    N
F_a*, M_a*         aero forces and moments (A7)–(A12)                 N, N m
M, I_xx, I_yy, I_zz, a, b, h, w_f, w_r: Table A2                      SI
=================  =================================================  ========

The core is written with **time** derivatives ``xdot``::

    R(x, xdot, z, u, q, q_s) = 0

(``q`` the local track data at ``s`` and ``q_s = dq/ds``). The roll and pitch rates come from
(28) as functions ``omega_x,y(q, n, chi, u, v)``; their time derivatives, needed by (47), (48),
(51), (52), follow by the chain rule ``d/dt = s_dot q_s d/dq + sum_i xdot_i d/dx_i``, which makes
the equations implicit in ``xdot`` (linear in it). The distance domain substitutes
``xdot = x' s_dot`` (MODEL_NOTES §4): one set of equations serves both.

Mass centre and driver: Table A2's ``a, b`` locate the mass centre. The set-up corner masses
(driver-less) put it at ``(c, d)`` of Appendix 5 from the reference point; the driver's mass
``M - sum(M_ij)`` sits at ``(driver_x, driver_y)`` (chassis parameters). The moment equations
(44)–(46) use the wheel positions relative to the resulting full-car mass centre, which reduces
to the paper's arms when both offsets vanish. ``u, v, n, chi`` describe the motion of that mass
centre's ground point (the point the translational equations (47), (48) are written for), so the
wheel contact velocities and the wheels' track-limit offsets use the same mass-centre arms: with
one point for both, the power balance of :mod:`racesim.model.energy` holds exactly.

Departures from the paper, each documented where it is coded: eq. (46) with the bracket
fixed (MODEL_NOTES §1); cost integrand divided by ``s_dot`` (the paper writes ``ds`` but calls
``J`` "predominantly the lap time", which is ``∮ ds / s_dot``); track limits derived from
``n``, ``chi`` and the wheel positions (MODEL_NOTES §1).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from racesim.car import Car
from racesim.chassis import CORNERS
from racesim.core.variables import VariableSet
from racesim.model import layout
from racesim.ocp.problem import LapProblem

#: the rows ``dx/dt = y`` of the lap problem, in the order a guess fills them (``LapProblem.rate_chains``)
RATE_CHAINS = (
    ("delta", "delta_rate"),
    ("delta_rate", "delta_acc"),
    *((f"kappa_{c}", f"kappa_rate_{c}") for c in CORNERS),
)


class CarOnTrack:
    """The assembled model. ``car`` supplies the components, ``surface`` the road."""

    def __init__(self, car: Car, surface: Any, *, regularisation: dict[str, float] | None = None) -> None:
        if car.aero is None:
            raise ValueError("the car-on-track model needs an aero map")
        self.car = car
        self.surface = surface
        self.states = layout.ocp_states()
        self.sim_states = layout.sim_states()
        self.controls = layout.control_set()
        self.algebraics = layout.algebraic_set()
        #: the named outputs with units (:func:`racesim.model.layout.outputs`); ``output_names`` their names
        self.outputs = layout.output_set()
        self.regularisation = {
            "delta_acc": 1e-3,
            "kappa_rate": 1e-3,
            "rear_slip_power": 1e-11,
            **(regularisation or {}),
        }
        self.local_names = list(surface.local_data_names)
        self.nq = len(self.local_names)
        #: the parameter vector by name (:meth:`racesim.car.Car.parameters`); ``parameters`` its values
        self.parameter_layout = car.parameters()
        self.parameters = self.parameter_layout.values
        self._build()

    # ------------------------------------------------------------------ parameters
    def _symbolic_components(self, p: Any) -> tuple[Any, dict[str, Any], Any, Any, Any]:
        car = self.car.symbolic(p)
        return car.chassis, car.tyres, car.aero, car.suspension, car.powertrain

    # ------------------------------------------------------------------ equations
    def equations(
        self, x: dict[str, Any], xdot: dict[str, Any], z: dict[str, Any], u: dict[str, Any], q: Any, q_s: Any, p: Any
    ) -> dict[str, Any]:
        """All model quantities for named states ``x`` (with time derivatives ``xdot``),
        loads ``z``, controls ``u``, track data ``q``, ``q_s`` and parameters ``p`` (symbols).

        Returns a dict with the residual rows under ``residual_*`` and every named output.
        """
        chassis, tyres, aero, suspension, powertrain = self._symbolic_components(p)
        surface = self.surface
        g, M = chassis.g, chassis.mass
        a, b, h, w_f, w_r = chassis.a, chassis.b, chassis.h, chassis.w_f, chassis.w_r
        Ixx, Iyy, Izz = chassis.i_xx, chassis.i_yy, chassis.i_zz
        uu, vv, n, chi, wz = x["u"], x["v"], x["n"], x["chi"], x["omega_z"]
        delta = x["delta"]

        # --- kinematics on the surface: (23), (28), (15)
        kin = surface.kinematics(q, n, chi, uu, vv)
        s_dot = kin.s_dot
        wx, wy = kin.omega_x, kin.omega_y
        grav = surface.gravity(q, n, chi, g)

        # time derivatives of omega_x, omega_y by the chain rule (implicit in xdot)
        def rate(expr: Any) -> Any:
            terms = s_dot * ca.dot(ca.gradient(expr, q), q_s)
            for name in ("n", "chi", "u", "v"):
                terms = terms + ca.gradient(expr, x[name]) * xdot[name]
            return terms

        wx_dot = rate(wx)
        wy_dot = rate(wy)

        # --- mass centre offset (driver), arms relative to the full-car mass centre
        x_cg, y_cg = chassis.mass_centre()
        # wheel positions relative to the full-car mass centre (the point u, v, n, chi describe)
        pos = {"fr": (a - x_cg, w_f - y_cg), "fl": (a - x_cg, -w_f - y_cg), "rr": (-b - x_cg, w_r - y_cg)}
        pos["rl"] = (-b - x_cg, -w_r - y_cg)

        # --- wheel velocities and slips (MODEL_NOTES §3)
        fz = {c: z[f"fz_{c}"] for c in CORNERS}
        out: dict[str, Any] = {}
        fx_w, fy_w = {}, {}
        for c in CORNERS:
            xw, yw = pos[c]
            vx = uu - wz * yw
            vy = vv + wz * xw
            if c.startswith("f"):
                vx, vy = vx * ca.cos(delta) + vy * ca.sin(delta), -vx * ca.sin(delta) + vy * ca.cos(delta)
            alpha = -ca.atan(vy / vx)
            kappa = x[f"kappa_{c}"]
            forces = tyres[c].forces(kappa, alpha, fz[c])
            fx_w[c], fy_w[c] = forces.fx, forces.fy
            radius = tyres[c].radius
            out[f"alpha_{c}"] = alpha
            out[f"fx_{c}"] = forces.fx
            out[f"fy_{c}"] = forces.fy
            out[f"fz_{c}"] = fz[c]
            out[f"omega_wheel_{c}"] = (1 + kappa) * vx / radius
            out[f"torque_{c}"] = forces.fx * radius
            out[f"contact_vx_{c}"] = vx

        # --- posture and aero (Appendices 3-4)
        posture = suspension.posture([fz[c] for c in CORNERS], chassis)
        sideslip = ca.atan(vv / uu)
        loads = aero.loads(uu, posture.front_ride_height, posture.rear_ride_height, posture.roll, sideslip)

        cd, sd = ca.cos(delta), ca.sin(delta)
        G_x, G_y, G_z = M * grav.G_x, M * grav.G_y, M * grav.G_z
        # eqs. (41)-(43)
        F_x = (
            (fx_w["fr"] + fx_w["fl"]) * cd - (fy_w["fr"] + fy_w["fl"]) * sd + fx_w["rr"] + fx_w["rl"] + G_x + loads.f_ax
        )
        F_y = (
            (fy_w["fr"] + fy_w["fl"]) * cd + (fx_w["fr"] + fx_w["fl"]) * sd + fy_w["rr"] + fy_w["rl"] + G_y + loads.f_ay
        )
        F_z = fz["rr"] + fz["rl"] + fz["fr"] + fz["fl"] + G_z - loads.f_az
        # arms relative to the mass centre
        a_c, b_c = a - x_cg, b + x_cg
        wf_r, wf_l = w_f - y_cg, w_f + y_cg
        wr_r, wr_l = w_r - y_cg, w_r + y_cg
        # eq. (44): loads (negative) on the left (y < 0) roll the car ... as the paper, with arms split per side
        M_x = (wr_l * fz["rl"] - wr_r * fz["rr"]) + (wf_l * fz["fl"] - wf_r * fz["fr"]) + h * (F_y - G_y) + loads.m_ax
        # eq. (45)
        M_y = a_c * (fz["fr"] + fz["fl"]) - b_c * (fz["rr"] + fz["rl"]) - h * (F_x - G_x) + loads.m_ay
        # eq. (46), bracket fixed: sin(delta) multiplies (F_fry - F_fly) only
        M_z = (
            a_c * ((fy_w["fr"] + fy_w["fl"]) * cd + (fx_w["fr"] + fx_w["fl"]) * sd)
            - b_c * (fy_w["rr"] + fy_w["rl"])
            + (wf_l * fx_w["fl"] - wf_r * fx_w["fr"]) * cd
            + (wf_r * fy_w["fr"] - wf_l * fy_w["fl"]) * sd
            + (wr_l * fx_w["rl"] - wr_r * fx_w["rr"])
            + loads.m_az
        )

        # --- residual rows (time domain)
        res: dict[str, Any] = {}
        res["u"] = xdot["u"] - ((vv + h * wx) * wz + h * wy_dot + F_x / M)  # (47)
        res["v"] = xdot["v"] - ((h * wy - uu) * wz - h * wx_dot + F_y / M)  # (48)
        res["n"] = xdot["n"] - kin.n_dot  # (23)
        res["chi"] = xdot["chi"] - (wz + kin.chi_dot_minus_omega_z)  # (15)
        res["omega_z"] = Izz * xdot["omega_z"] - (M_z + (Ixx - Iyy) * wx * wy)  # (49)
        res["delta"] = xdot["delta"] - x["delta_rate"]
        res["delta_rate"] = xdot["delta_rate"] - u["delta_acc"]
        for c in CORNERS:
            res[f"kappa_{c}"] = xdot[f"kappa_{c}"] - u[f"kappa_rate_{c}"]
        res["t"] = xdot["t"] - 1.0
        res["vertical"] = uu * wy - vv * wx - h * (wy * wy + wx * wx) + F_z / M  # (50)
        res["roll"] = Ixx * wx_dot - (M_x + (Iyy - Izz) * wz * wy)  # (51)
        res["pitch"] = Iyy * wy_dot - (M_y + (Izz - Ixx) * wz * wx)  # (52)
        res["fourth"] = suspension.fourth_equation([fz[c] for c in CORNERS], chassis)  # (A14)

        power = powertrain.engine_power(uu, fx_w["rr"], fx_w["rl"])
        wheels = {"speed": uu}
        for c in CORNERS:
            wheels[f"fx_{c}"] = fx_w[c]
            wheels[f"torque_{c}"] = out[f"torque_{c}"]
            wheels[f"omega_{c}"] = out[f"omega_wheel_{c}"]
        constraints = powertrain.constraints(wheels)
        constraints += aero.constraints(posture.front_ride_height, posture.rear_ride_height, posture.roll, sideslip)

        # track limits: lateral offset of each wheel from the centre line (MODEL_NOTES §1)
        hw_left = q[self.local_names.index("half_width_left")]
        hw_right = q[self.local_names.index("half_width_right")]
        for c in CORNERS:
            xw, yw = pos[c]
            out[f"wheel_n_{c}"] = n + xw * ca.sin(chi) + yw * ca.cos(chi)
        out.update(
            s_dot=s_dot,
            n_dot=kin.n_dot,
            omega_x=wx,
            omega_y=wy,
            sideslip=sideslip,
            front_ride_height=posture.front_ride_height,
            rear_ride_height=posture.rear_ride_height,
            roll=posture.roll,
            pitch=posture.pitch,
            heave=posture.heave,
            cd_x=loads.coefficients.cd_x,
            cd_y=loads.coefficients.cd_y,
            cd_z=loads.coefficients.cd_z,
            cm_x=loads.coefficients.cm_x,
            cm_y=loads.coefficients.cm_y,
            cm_z=loads.coefficients.cm_z,
            drag=-loads.f_ax,
            downforce=-loads.f_az,
            side_force=loads.f_ay,
            aero_fx=loads.f_ax,
            aero_fy=loads.f_ay,
            aero_fz=loads.f_az,
            aero_mx=loads.m_ax,
            aero_my=loads.m_ay,
            aero_mz=loads.m_az,
            engine_power=power,
            G_x=G_x,
            G_y=G_y,
            G_z=G_z,
            F_x=F_x,
            F_y=F_y,
            F_z=F_z,
            M_x=M_x,
            M_y=M_y,
            M_z=M_z,
            speed=ca.sqrt(uu * uu + vv * vv),
            half_width_left=hw_left,
            half_width_right=hw_right,
            rear_slip_power=(vv + pos["rr"][0] * wz) * (fy_w["rr"] + fy_w["rl"]),
        )
        return {"residual": res, "outputs": out, "constraints": constraints}

    # ------------------------------------------------------------------ functions
    def _symbols(self) -> dict[str, Any]:
        X = ca.SX.sym("x", len(self.states))
        XP = ca.SX.sym("xp", len(self.states))
        Z = ca.SX.sym("z", len(self.algebraics))
        U = ca.SX.sym("u", len(self.controls))
        Q = ca.SX.sym("q", self.nq)
        QS = ca.SX.sym("q_s", self.nq)
        P = ca.SX.sym("p", self.parameter_layout.size)
        return {"x": X, "xp": XP, "z": Z, "u": U, "q": Q, "q_s": QS, "p": P}

    def _build(self) -> None:
        sym = self._symbols()
        X, XP, Z, U, Q, QS, P = (sym[k] for k in ("x", "xp", "z", "u", "q", "q_s", "p"))
        xd = self.states.unpack(X)
        zd = self.algebraics.unpack(Z)
        ud = self.controls.unpack(U)
        # s_dot depends on x only: evaluate once with a dummy xdot, then form xdot = x' s_dot
        kin = self.surface.kinematics(Q, xd["n"], xd["chi"], xd["u"], xd["v"])
        s_dot = kin.s_dot
        xdot = {name: XP[i] * s_dot for i, name in enumerate(self.states.names)}
        eq = self.equations(xd, xdot, zd, ud, Q, QS, P)
        res = eq["residual"]
        self.residual_names = layout.residual_names()
        _check_declared("residual rows", res, self.residual_names)
        residual = ca.vertcat(*[res[k] for k in self.residual_names])
        out = eq["outputs"]
        _check_declared("outputs", out, self.outputs.names)
        self.output_names = tuple(self.outputs.names)
        self.outputs_fn = ca.Function(
            "outputs", [X, Z, U, Q, QS, P], [ca.vertcat(*[out[k] for k in self.output_names])]
        )
        self.dae_fn = ca.Function(
            "dae", [X, XP, Z, U, ca.vertcat(Q, QS), P], [residual], ["x", "xp", "z", "u", "q", "p"], ["r"]
        )
        # path constraints
        cons = eq["constraints"]
        names, exprs, lo, hi, nom = [], [], [], [], []
        for pc in cons:
            names.append(pc.name)
            exprs.append(pc.expr)
            lo.append(pc.lower)
            hi.append(pc.upper)
            nom.append(pc.nominal)
        for c in CORNERS:
            names += [f"track_left_{c}", f"track_right_{c}"]
            exprs += [out[f"wheel_n_{c}"] + out["half_width_left"], out["half_width_right"] - out[f"wheel_n_{c}"]]
            lo += [0.0, 0.0]
            hi += [np.inf, np.inf]
            nom += [1.0, 1.0]
        self.path_names = tuple(names)
        self.path_fn = ca.Function(
            "path", [X, Z, U, ca.vertcat(Q, QS), P], [ca.vertcat(*exprs)], ["x", "z", "u", "q", "p"], ["g"]
        )
        self.path_lower = np.array(lo)
        self.path_upper = np.array(hi)
        self.path_nominal = np.array(nom)
        # cost: (1 + sum R u^2 + R_rt P_rt^2) / s_dot  (time integral written in s)
        R = self.regularisation
        reg = R["delta_acc"] * ud["delta_acc"] ** 2
        for c in CORNERS:
            reg = reg + R["kappa_rate"] * ud[f"kappa_rate_{c}"] ** 2
        reg = reg + R["rear_slip_power"] * out["rear_slip_power"] ** 2
        self.cost_fn = ca.Function(
            "cost", [X, Z, U, ca.vertcat(Q, QS), P], [(1 + reg) / s_dot], ["x", "z", "u", "q", "p"], ["L"]
        )
        self.outputs_q_fn = ca.Function(
            "outputs_q", [X, Z, U, ca.vertcat(Q, QS), P], [self.outputs_fn(X, Z, U, Q, QS, P)]
        )
        self.residual_nominal = self._residual_nominal()

    def _residual_nominal(self) -> np.ndarray:
        """Scale of each residual row: state rows carry x' (nominal / reference length)."""
        ref_len = 10.0
        rows = [v.nominal / ref_len for v in self.states]
        rows[self.states.index["u"]] = 10.0
        rows[self.states.index["v"]] = 10.0
        rows[self.states.index["omega_z"]] = self.car.chassis.i_zz * 1.0
        M = self.car.chassis.mass
        rows += [10.0, M * 0.1 * 10.0 * 0.3, M * 0.1 * 10.0 * 0.3, 1e-3]
        return np.array(rows)

    # ------------------------------------------------------------------ track data
    def local_data(self, s: np.ndarray) -> np.ndarray:
        """Local track data and its s-derivative stacked, shape (2 nq, len(s))."""
        s = np.asarray(s, dtype=float)
        if hasattr(self.surface, "local_data_rate_grid"):
            q = self.surface.local_data_grid(s)
            qs = self.surface.local_data_rate_grid(s)
        else:
            step = 1e-2
            q = self.surface.local_data_grid(s)
            qs = (self.surface.local_data_grid(s + step) - self.surface.local_data_grid(s - step)) / (2 * step)
        return np.vstack([q, qs])

    def lap_problem(self) -> LapProblem:
        """The distance-domain lap problem for an optimal-control backend."""
        return LapProblem(
            states=self.states,
            controls=self.controls,
            algebraics=self.algebraics,
            dae=self.dae_fn,
            path=self.path_fn,
            path_names=self.path_names,
            path_lower=self.path_lower,
            path_upper=self.path_upper,
            path_nominal=self.path_nominal,
            cost=self.cost_fn,
            local_data=self.local_data,
            length=float(self.surface.length),
            parameters=self.parameters,
            residual_nominal=self.residual_nominal,
            non_periodic={"t": 0.0},
            rate_chains=RATE_CHAINS,
            time_state="t",
            outputs=self.outputs_q_fn,
            output_names=self.output_names,
        )

    def variables(self) -> dict[str, VariableSet]:
        return {"states": self.states, "controls": self.controls, "algebraics": self.algebraics}


def _check_declared(what: str, produced: dict[str, Any], declared: Any) -> None:
    """The equations produce exactly the declared names (a subclass adding one declares it in the layout)."""
    extra = sorted(set(produced) - set(declared))
    missing = sorted(set(declared) - set(produced))
    if extra or missing:
        raise ValueError(f"the model's {what} differ from racesim.model.layout: undeclared {extra}, missing {missing}")
