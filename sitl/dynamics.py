"""INFANTE horizontal-plane dynamics, eq. (1), (2), (43), (44): plain floats, RK4, no I/O.

State `(x, y, psi, u_r, v_r, r, X_a, Y_a, N_a)`: pose in NED, body velocity relative to the water, and the
wrench the thrusters actually produce (equal to the command when there is no thruster lag).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

PlantState = tuple[float, float, float, float, float, float, float, float, float]
Wrench = tuple[float, float, float]


@dataclass(frozen=True)
class InfanteParams:
    """INFANTE, eq. (44). Surge damping is not in the paper: X_u, X_u|u| are assumed (docs/controller.md)."""

    m: float = 2234.5
    iz: float = 2000.0
    x_udot: float = -142.0
    y_vdot: float = -1715.0
    n_rdot: float = -1350.0
    x_u: float = -50.0  # assumed, kg/s
    x_uu: float = -100.0  # assumed, kg/m
    y_v: float = -346.0
    y_r: float = 435.0
    n_v: float = -686.0
    n_r: float = -1427.0
    y_vv: float = -667.0
    n_vv: float = 443.0
    u_ref: float = 1.0  # U at which eq. (43)'s linear terms are taken (the paper's u = 1 m/s)
    # N_r|r|, yaw quadratic damping: not in the paper (0 keeps INFANTE as it was); BlueROV2 has it.
    n_rr: float = 0.0

    @functools.cached_property
    def inertia(self) -> tuple[float, float, float]:
        """M = diag(m - X_udot, m - Y_vdot, Iz - N_rdot): centre of gravity at the origin."""
        return (self.m - self.x_udot, self.m - self.y_vdot, self.iz - self.n_rdot)

    def scaled(self, factor: float) -> InfanteParams:
        """Every mass and damping coefficient times `factor`: a mis-specified plant for robustness runs."""
        if not (factor > 0 and math.isfinite(factor)):
            raise ValueError(f"parameter scale must be positive, got {factor}")
        names = [f.name for f in dataclasses.fields(self) if f.name != "u_ref"]
        return dataclasses.replace(self, **{n: getattr(self, n) * factor for n in names})


@dataclass(frozen=True)
class Environment:
    """What the SITL adds beyond the paper; all off by default (the paper scenario)."""

    current_north: float = 0.0  # m/s, constant earth-frame current
    current_east: float = 0.0
    saturation: Wrench | None = None  # |X|, |Y|, |N| the thrusters can give
    thruster_lag: float = 0.0  # s, first-order time constant; 0 = instant

    def __post_init__(self) -> None:
        if self.thruster_lag < 0 or not math.isfinite(self.thruster_lag):
            raise ValueError(f"thruster lag must be >= 0 s, got {self.thruster_lag}")
        if self.saturation is not None and any(not (s > 0) for s in self.saturation):
            raise ValueError(f"thruster saturation must be positive, got {self.saturation}")


def coriolis_matrix(p: InfanteParams, u: float, v: float, r: float) -> list[list[float]]:
    """C(nu), rigid body plus added mass, skew-symmetric (docs/controller.md)."""
    m11, m22, _ = p.inertia
    return [[0.0, 0.0, -m22 * v], [0.0, 0.0, m11 * u], [m22 * v, -m11 * u, 0.0]]


def damping(p: InfanteParams, u: float, v: float, r: float) -> Wrench:
    """D(nu) nu of eq. (43), linear terms at U = u_ref, plus the assumed surge damping and N_r|r|."""
    big_u = p.u_ref
    # N_r|r| is subtracted last: with n_rr = 0 it adds a signed zero, so INFANTE's sums are bit for bit
    # those of eq. (43) alone.
    return (
        -p.x_u * u - p.x_uu * abs(u) * u,
        -p.y_v * big_u * v - p.y_r * big_u * r - p.y_vv * abs(v) * v,
        -p.n_v * big_u * v - p.n_r * big_u * r - p.n_vv * abs(v) * v - p.n_rr * abs(r) * r,
    )


def body_acceleration(p: InfanteParams, u: float, v: float, r: float, X: float, Y: float, N: float) -> Wrench:
    """nu_dot = M^-1 (tau_bar - C(nu) nu - D(nu) nu), eq. (1)."""
    m11, m22, m33 = p.inertia
    # C(nu) nu written out from coriolis_matrix (the hot path avoids building the matrix)
    c1 = -m22 * v * r
    c2 = m11 * u * r
    c3 = (m22 - m11) * u * v
    d1, d2, d3 = damping(p, u, v, r)
    return ((X - c1 - d1) / m11, (Y - c2 - d2) / m22, (N - c3 - d3) / m33)


def derivative(p: InfanteParams, env: Environment, s: PlantState, command: Wrench) -> PlantState:
    _, _, psi, u, v, r, xa, ya, na = s
    c, sn = math.cos(psi), math.sin(psi)
    if env.thruster_lag > 0.0:
        k = 1.0 / env.thruster_lag
        dxa, dya, dna = k * (command[0] - xa), k * (command[1] - ya), k * (command[2] - na)
        applied = (xa, ya, na)
    else:
        dxa = dya = dna = 0.0
        applied = command
    du, dv, dr = body_acceleration(p, u, v, r, *applied)
    # eta_dot = R(psi) nu_r + V_current: a constant irrotational current carries the vehicle.
    return (
        c * u - sn * v + env.current_north,
        sn * u + c * v + env.current_east,
        r,
        du,
        dv,
        dr,
        dxa,
        dya,
        dna,
    )


def clip_wrench(command: Wrench, limits: Wrench | None) -> Wrench:
    if limits is None:
        return command
    return tuple(min(max(v, -lim), lim) for v, lim in zip(command, limits, strict=True))  # type: ignore[return-value]


def rk4(p: InfanteParams, env: Environment, s: PlantState, command: Wrench, h: float) -> PlantState:
    """One RK4 step with the command held (after the thrusters' own saturation)."""
    command = clip_wrench(command, env.saturation)
    k1 = derivative(p, env, s, command)
    k2 = derivative(p, env, _axpy(s, 0.5 * h, k1), command)
    k3 = derivative(p, env, _axpy(s, 0.5 * h, k2), command)
    k4 = derivative(p, env, _axpy(s, h, k3), command)
    h6 = h / 6.0
    k = [a + 2.0 * (b + c) + d for a, b, c, d in zip(k1, k2, k3, k4, strict=True)]
    return _axpy(s, h6, k)  # type: ignore[arg-type]


def _axpy(s: PlantState, h: float, k: PlantState) -> PlantState:
    """s + h k for the 9-state, written out: this is the simulator's inner loop."""
    return (
        s[0] + h * k[0],
        s[1] + h * k[1],
        s[2] + h * k[2],
        s[3] + h * k[3],
        s[4] + h * k[4],
        s[5] + h * k[5],
        s[6] + h * k[6],
        s[7] + h * k[7],
        s[8] + h * k[8],
    )


def initial_state(
    x: float, y: float, psi: float, u: float = 0.0, v: float = 0.0, r: float = 0.0
) -> PlantState:
    return (x, y, psi, u, v, r, 0.0, 0.0, 0.0)


def ground_velocity(env: Environment, s: PlantState, current: tuple[float, float] | None = None) -> Wrench:
    """Body-frame velocity over ground (what a DVL-aided navigator reports): nu_r + R^T V_current, in the
    environment's current or `current` (north, east) when given."""
    cn, ce = (env.current_north, env.current_east) if current is None else current
    c, sn = math.cos(s[2]), math.sin(s[2])
    return (s[3] + c * cn + sn * ce, s[4] - sn * cn + c * ce, s[5])


def kinetic_energy(p: InfanteParams, s: PlantState) -> float:
    """0.5 nu^T M nu: with zero input it never increases, since C is skew and D dissipative."""
    m11, m22, m33 = p.inertia
    return 0.5 * (m11 * s[3] ** 2 + m22 * s[4] ** 2 + m33 * s[5] ** 2)


@dataclass(frozen=True)
class EarthFrameModel:
    """The true plant seen in the controller's coordinates: xi2_dot as a function of xi and tau_bar.

    Handed to the `oracle` predictor (benchmarks only): the best any predictor of xi(t + d) can do. Assumes no
    current and no thruster lag, as the controller's state has no place for them.
    """

    params: InfanteParams = InfanteParams()

    def __call__(
        self, x: float, y: float, p: float, vx: float, vy: float, vp: float, X: float, Y: float, N: float
    ) -> tuple[float, float, float]:
        c, s = math.cos(p), math.sin(p)
        u, v, r = c * vx + s * vy, -s * vx + c * vy, vp
        du, dv, dr = body_acceleration(self.params, u, v, r, X, Y, N)
        # d/dt (R nu) = R nu_dot + r S R nu, with S R nu = (-vy, vx, 0)
        return (c * du - s * dv - r * vy, s * du + c * dv + r * vx, dr)
