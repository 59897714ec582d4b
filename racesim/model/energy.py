"""Power balance of the car-on-track model: a diagnostic of eqs. (41)-(49) (and of the slip definitions).

For a car on a plane (a level road or a straight uniform incline: ``omega_x = omega_y = 0`` by (28),
the mass centre at the constant height ``h`` above the plane) the rigid-body equations (47), (48),
(49) give

    d/dt (1/2 M (u^2 + v^2) + 1/2 I_zz omega_z^2) + dV/dt = P_tyre + P_aero

with

=============  ====================================================================  =====
symbol         meaning                                                               units
=============  ====================================================================  =====
E_kin_rate     ``M (u u_dot + v v_dot) + I_zz omega_z omega_z_dot``                  W
P_gravity      ``G_x u + G_y v`` (= -dV/dt, the gravity force's power)                W
P_tyre         ``sum_ij (F_ijx v_ijx + F_ijy v_ijy)``, wheel-frame force dotted with  W
               the wheel-frame contact velocity (MODEL_NOTES §3)
P_drive        ``sum_ij F_ijx omega_ij R_ij = sum_ij T_ij omega_ij``, the power the   W
               wheel torques deliver (wheel inertia neglected, MODEL_NOTES §3)
P_slip         ``P_drive - P_tyre = sum_ij (F_ijx kappa_ij v_ijx - F_ijy v_ijy)`` >= 0  W
               for a tyre whose force opposes its slip: the slip losses
P_aero         ``F_ax u + F_ay v + M_az omega_z`` (A7)-(A12)                          W
=============  ====================================================================  =====

so ``E_kin_rate - P_gravity = P_drive - P_slip + P_aero``. What is neglected (and is exactly zero on
a plane): the roll and pitch kinetic energy ``1/2 (I_xx omega_x^2 + I_yy omega_y^2)`` and the work
of the contact forces of a road whose tangent plane rotates (on a banked turn the loads do work on
the turning, rising mass centre). The normal loads and the aero lift do no work on a plane because
the velocity has no normal component. ``u, v`` are the velocity of the (ground projection of the)
full-car mass centre, the point whose wheel arms the model uses in (44)-(46).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from racesim.chassis import CORNERS


def power_balance(model: Any, x: np.ndarray, xp: np.ndarray, z: np.ndarray, u: np.ndarray, qq: np.ndarray) -> dict:
    """The terms of the planar power balance (W) at one distance-domain point of ``model``.

    ``x`` states, ``xp = dx/ds`` (solved from ``model.dae_fn``), ``z`` loads (N), ``u`` controls,
    ``qq`` the stacked ``(q, q_s)`` column of :meth:`~racesim.model.CarOnTrack.local_data`.
    Returns ``E_kin_rate``, ``P_gravity``, ``P_tyre``, ``P_drive``, ``P_slip`` (total and per corner
    ``P_slip_<ij>``), ``P_aero`` and ``imbalance = E_kin_rate - P_gravity - P_tyre - P_aero``.
    """
    x, xp = np.asarray(x, float).ravel(), np.asarray(xp, float).ravel()
    out = dict(zip(model.output_names, np.asarray(model.outputs_q_fn(x, z, u, qq, model.parameters)).ravel()))
    idx = model.states.index
    ch = model.car.chassis
    s_dot = out["s_dot"]
    uu, vv, wz = x[idx["u"]], x[idx["v"]], x[idx["omega_z"]]
    udot, vdot, wzdot = (xp[idx[k]] * s_dot for k in ("u", "v", "omega_z"))
    res: dict[str, float] = {
        "E_kin_rate": ch.mass * (uu * udot + vv * vdot) + ch.i_zz * wz * wzdot,
        "P_gravity": out["G_x"] * uu + out["G_y"] * vv,
        "P_aero": out["aero_fx"] * uu + out["aero_fy"] * vv + out["aero_mz"] * wz,
    }
    p_tyre = p_drive = 0.0
    for c in CORNERS:
        vx = out[f"contact_vx_{c}"]
        vy = -vx * np.tan(out[f"alpha_{c}"])  # alpha = -atan(v_y / v_x)
        fx, fy = out[f"fx_{c}"], out[f"fy_{c}"]
        contact = fx * vx + fy * vy
        drive = out[f"torque_{c}"] * out[f"omega_wheel_{c}"]
        res[f"P_slip_{c}"] = drive - contact
        p_tyre += contact
        p_drive += drive
    res["P_tyre"] = p_tyre
    res["P_drive"] = p_drive
    res["P_slip"] = p_drive - p_tyre
    res["imbalance"] = res["E_kin_rate"] - res["P_gravity"] - res["P_tyre"] - res["P_aero"]
    return res
