"""The 6-DOF hull in Fossen's form: M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau. Pure floats, RK4, no I/O.

The SITL's planar 9-state and heave 3-state stay as they are (every consumer reads them) and a third part,
the tilt `(phi, theta, p, q)`, carries roll and pitch; one step moves all three together.

- M is the full 6x6 of rigid-body plus added mass (u, v, w, p, q, r order), inverted once per plant; any
  symmetric positive-definite M is taken, off-diagonal terms included.
- C(nu) nu is Kirchhoff's form on the momenta P = M11 nu1 + M12 nu2 and H = M21 nu1 + M22 nu2:
  (omega x P, omega x H + nu1 x P) (Fossen 2011, eq. (6.43)-(6.44), rigid body and added mass together).
  With roll, pitch and heave at rest it is the planar plant's C(nu) nu exactly (sitl/dynamics.py).
- D(nu) nu: the planar plant's terms, heave's, and roll and pitch's linear and quadratic damping.
- g(eta), eq. (4.6) with the centre of gravity at the origin and the centre of buoyancy above it: the net
  weight W - B along the earth's z, and a righting moment B * BG sin(angle) in roll and pitch.
- eta_dot = J(eta) nu + the water's velocity, the attitude carried as a unit quaternion
  (q_dot = q (x) (0, omega) / 2, Fossen eq. (2.68)) from step to step: no singularity at 90 degrees of
  pitch, so a hull that goes over is simulated through it. It is read out as zyx Euler angles, the heading
  kept continuous in level flight; the read-out's roll and heading jump by pi where the pitch passes
  +-90 degrees (the quaternion does not).
- The thrust (X, Y, N, Z) acts through the same first-order lag as in the planar plant. ArduSub's MANUAL
  sends no roll or pitch input, so its four vertical thrusters share one output and give no moment.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from auv_npc.sitl.dynamics import Environment, InfanteParams, PlantState, ground_velocity
from auv_npc.sitl.heave import HeaveParams, HeaveState
from auv_npc.vehicles.profile import RollPitch

if TYPE_CHECKING:
    import numpy as np

# phi (roll), theta (pitch) rad; p, q rad/s; after a 6-DOF step also the attitude quaternion (w, x, y, z),
# which the next step goes on from: the Euler angles are its read-out, not its state
TiltState = tuple[float, ...]
LEVEL: TiltState = (0.0, 0.0, 0.0, 0.0)
Command = tuple[float, float, float, float]  # X N, Y N, N N m, Z N (down)


def mass_matrix(p: InfanteParams, heave: HeaveParams, rp: RollPitch) -> np.ndarray:
    """M = M_RB + M_A, diagonal as the profile gives it (von Benzon et al. 2022 list no coupling terms)."""
    import numpy as np  # here, not at the top: `auv-npc --help` reads the SITL's settings and loads no numpy

    m11, m22, m66 = p.inertia
    m44, m55 = rp.roll_inertia - rp.k_pdot, rp.pitch_inertia - rp.m_qdot
    return np.diag([m11, m22, heave.inertia, m44, m55, m66])


class RigidBody:
    """One RK4 step of the 6-DOF hull for one plant, its coefficients bound once (the SITL's inner loop)."""

    __slots__ = ("_c", "_env", "_heave", "_m", "_minv", "_p", "_rp")

    def __init__(
        self,
        p: InfanteParams,
        heave: HeaveParams,
        rp: RollPitch,
        env: Environment,
        m: np.ndarray | None = None,
    ) -> None:
        import numpy as np

        m = mass_matrix(p, heave, rp) if m is None else np.asarray(m, dtype=float)
        if m.shape != (6, 6) or not np.allclose(m, m.T) or np.any(np.linalg.eigvalsh(m) <= 0):
            raise ValueError("the 6-DOF mass matrix must be 6x6, symmetric and positive definite")
        self._m = tuple(tuple(float(x) for x in row) for row in m)
        self._minv = tuple(tuple(float(x) for x in row) for row in np.linalg.inv(m))
        self._p, self._heave, self._rp, self._env = p, heave, rp, env
        self._c = (env.current_north, env.current_east)

    def energy(self, nu: tuple[float, ...]) -> float:
        """0.5 nu^T M nu: with no thrust and no righting it never grows (C is skew, D dissipates)."""
        m = self._m
        return 0.5 * sum(nu[i] * m[i][j] * nu[j] for i in range(6) for j in range(6))

    def rate(
        self,
        s: list[float],
        command: Command,
        current: tuple[float, float],
        external: tuple[float, float] = (0.0, 0.0),
    ) -> list[float]:
        """The derivative of (x, y, q0, q1, q2, q3, u, v, r, X_a, Y_a, N_a, z, w, Z_a, p, q); `external`:
        a body force (X, Y) beside the thrust (a tether's)."""
        p, hv, rp, lag = self._p, self._heave, self._rp, self._env.thruster_lag
        _, _, e0, e1, e2, e3, u, v, r, xa, ya, na, _, w, za, pr, q = s
        if lag > 0.0:
            k = 1.0 / lag
            dxa, dya = k * (command[0] - xa), k * (command[1] - ya)
            dna, dza = k * (command[2] - na), k * (command[3] - za)
            tau = (xa + external[0], ya + external[1], za, 0.0, 0.0, na)
        else:
            dxa = dya = dna = dza = 0.0
            tau = (command[0] + external[0], command[1] + external[1], command[3], 0.0, 0.0, command[2])
        nu = (u, v, w, pr, q, r)
        m = self._m
        mom = [sum(m[i][j] * nu[j] for j in range(6)) for i in range(6)]
        p1, p2, p3, h1, h2, h3 = mom
        coriolis = (
            q * p3 - r * p2,
            r * p1 - pr * p3,
            pr * p2 - q * p1,
            q * h3 - r * h2 + v * p3 - w * p2,
            r * h1 - pr * h3 + w * p1 - u * p3,
            pr * h2 - q * h1 + u * p2 - v * p1,
        )
        big_u = p.u_ref
        damping = (
            -p.x_u * u - p.x_uu * abs(u) * u,
            -p.y_v * big_u * v - p.y_r * big_u * r - p.y_vv * abs(v) * v,
            -hv.z_w * w - hv.z_ww * abs(w) * w,
            -rp.k_p * pr - rp.k_pp * abs(pr) * pr,
            -rp.m_q * q - rp.m_qq * abs(q) * q,
            -p.n_v * big_u * v - p.n_r * big_u * r - p.n_vv * abs(v) * v - p.n_rr * abs(r) * r,
        )
        # body to NED (zyx): its third row is the earth's down axis in the body, which the weight and the
        # buoyancy act along: (-sin theta, cos theta sin phi, cos theta cos phi)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = _body_to_ned(e0, e1, e2, e3)
        net, right = hv.buoyancy_offset, rp.righting_moment  # W - B (down), B * BG
        restoring = (-net * r20, -net * r21, -net * r22, right * r21, -right * r20, 0.0)
        f = [tau[i] - coriolis[i] - damping[i] - restoring[i] for i in range(6)]
        minv = self._minv
        acc = [sum(minv[i][j] * f[j] for j in range(6)) for i in range(6)]
        return [
            r00 * u + r01 * v + r02 * w + current[0], r10 * u + r11 * v + r12 * w + current[1],
            0.5 * (-e1 * pr - e2 * q - e3 * r), 0.5 * (e0 * pr + e2 * r - e3 * q),
            0.5 * (e0 * q + e3 * pr - e1 * r), 0.5 * (e0 * r + e1 * q - e2 * pr),
            acc[0], acc[1], acc[5], dxa, dya, dna,
            r20 * u + r21 * v + r22 * w, acc[2], dza,
            acc[3], acc[4],
        ]  # fmt: skip

    def step(
        self,
        planar: PlantState,
        heave: HeaveState,
        tilt: TiltState,
        command: Command,
        h: float,
        current: tuple[float, float] | None = None,
        external: tuple[float, float] = (0.0, 0.0),
    ) -> tuple[PlantState, HeaveState, TiltState]:
        """One RK4 step with the command held (after the thrusters' own limits, as the planar plant's) and
        an `external` body force (X, Y) held over it."""
        current = self._c if current is None else current
        command = _clip(command, self._env.saturation, self._heave.z_limit)
        x, y, psi, u, v, r, xa, ya, na = planar
        attitude = _attitude(tilt, psi)
        s = [x, y, *attitude, u, v, r, xa, ya, na, *heave, tilt[2], tilt[3]]
        k1 = self.rate(s, command, current, external)
        k2 = self.rate([a + 0.5 * h * b for a, b in zip(s, k1, strict=True)], command, current, external)
        k3 = self.rate([a + 0.5 * h * b for a, b in zip(s, k2, strict=True)], command, current, external)
        k4 = self.rate([a + h * b for a, b in zip(s, k3, strict=True)], command, current, external)
        h6 = h / 6.0
        out = [a + h6 * (b + 2.0 * (c + d) + e) for a, b, c, d, e in zip(s, k1, k2, k3, k4, strict=True)]
        if out[12] < 0.0:
            # at the surface it floats, as the heave model's hull does
            out[12], out[13] = 0.0, max(out[13], 0.0)
        n = math.sqrt(sum(e * e for e in out[2:6]))  # RK4 lets its norm drift
        unit = (out[2] / n, out[3] / n, out[4] / n, out[5] / n)
        phi, theta, yaw = _euler(unit)
        yaw = psi + math.remainder(yaw - psi, 2.0 * math.pi)  # the planar heading stays continuous
        return (
            (out[0], out[1], yaw, *out[6:12]),  # type: ignore[return-value]
            (out[12], out[13], out[14]),
            (phi, theta, out[15], out[16], *unit),
        )


def estimated_velocity(
    env: Environment,
    planar: PlantState,
    heave: HeaveState,
    tilt: TiltState,
    current: tuple[float, float] | None = None,
) -> tuple[tuple[float, float, float], float]:
    """The velocity over ground an autopilot's estimator reports, which knows the attitude: (u, v) the earth's
    horizontal velocity in the heading's frame, the body's yaw rate r, and the depth rate. Level (a planar
    hull), that is the body's (u, v) plus the water's, and the heave model's rate; tilted, the body's
    (u, v, w) turned by the whole attitude first. The water: `current` (north, east), else the
    environment's."""
    if not carries_attitude(tilt) and tilt[:2] == LEVEL[:2]:
        return ground_velocity(env, planar, current), heave[1]
    current = (env.current_north, env.current_east) if current is None else current
    psi, u, v, r = planar[2], planar[3], planar[4], planar[5]
    c, sn = math.cos(psi), math.sin(psi)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _body_to_ned(*_attitude(tilt, psi))
    w = heave[1]
    north = r00 * u + r01 * v + r02 * w + current[0]
    east = r10 * u + r11 * v + r12 * w + current[1]
    return (c * north + sn * east, -sn * north + c * east, r), r20 * u + r21 * v + r22 * w


def _body_to_ned(e0: float, e1: float, e2: float, e3: float) -> tuple[float, ...]:
    """The rotation of a unit quaternion (w, x, y, z), body to NED, row by row."""
    return (
        1.0 - 2.0 * (e2 * e2 + e3 * e3), 2.0 * (e1 * e2 - e0 * e3), 2.0 * (e1 * e3 + e0 * e2),
        2.0 * (e1 * e2 + e0 * e3), 1.0 - 2.0 * (e1 * e1 + e3 * e3), 2.0 * (e2 * e3 - e0 * e1),
        2.0 * (e1 * e3 - e0 * e2), 2.0 * (e2 * e3 + e0 * e1), 1.0 - 2.0 * (e1 * e1 + e2 * e2),
    )  # fmt: skip


def _attitude(tilt: TiltState, psi: float) -> tuple[float, ...]:
    """The attitude's quaternion: the one a 6-DOF step carried, else that of the tilt's angles at `psi`."""
    return tilt[4:8] if carries_attitude(tilt) else quaternion(tilt[0], tilt[1], psi)


def carries_attitude(tilt: TiltState) -> bool:
    """A tilt after a 6-DOF step: it carries the attitude's quaternion besides its read-out."""
    return len(tilt) == 8


def quaternion(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """The unit quaternion (w, x, y, z) of zyx Euler angles: yaw, then pitch, then roll."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def _euler(e: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """zyx roll, pitch and yaw of a unit quaternion (a NaN stays a NaN: the clamp would hide it)."""
    e0, e1, e2, e3 = e
    roll = math.atan2(2.0 * (e0 * e1 + e2 * e3), 1.0 - 2.0 * (e1 * e1 + e2 * e2))
    sine = 2.0 * (e0 * e2 - e3 * e1)
    pitch = math.asin(sine if math.isnan(sine) else max(-1.0, min(1.0, sine)))
    yaw = math.atan2(2.0 * (e0 * e3 + e1 * e2), 1.0 - 2.0 * (e2 * e2 + e3 * e3))
    return roll, pitch, yaw


def _clip(command: Command, planar: tuple[float, float, float] | None, z_limit: float | None) -> Command:
    x, y, n, z = command
    if planar is not None:
        lx, ly, ln = planar
        x, y, n = min(max(x, -lx), lx), min(max(y, -ly), ly), min(max(n, -ln), ln)
    if z_limit is not None:
        z = min(max(z, -z_limit), z_limit)
    return (x, y, n, z)
