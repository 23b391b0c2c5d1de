"""What the `physics` model learns from each observation besides its parameters: the disturbance d_hat and
the water's velocity V_c, and the one compiled call that brings the estimate to the new state.

d_hat is body-fixed and held over the prediction horizon; a current is not body-fixed: its effect turns
with the heading and grows with the speed through the water. The current observer (preset default-current)
moves what of d_hat an earth-fixed water velocity explains into V_c, at L_c = 2 rad/s on the Heavy (four
times d_hat's own bandwidth), which the rollout carries across the horizon (physics.rollout). It also takes
a share of each velocity innovation as a step of the water itself: a gust carries the hull with it at once.
docs/controller.md, "Current model" and "A gust moves the hull at once".
"""

from __future__ import annotations

import math

import numpy as np

from auv_npc.service.control.compiled import compiled
from auv_npc.service.control.physics import rollout, through_water, velocity_jacobian
from auv_npc.service.estimation.kalman import fuse

DAMPING = 0.05  # of the step's damping, relative to the sensitivity's size (trace A_uv' A_uv)
# The step's damping floor, s^-2: a change of V_c by 0.05 m/s is taken as unlikely as a missed acceleration
# of 0.1 m/s^2 ((0.1 / 0.05)^2), so a hull whose drag is small for its mass (INFANTE: |A| ~ 0.1 s^-1, a
# current there barely shows in its accelerations) keeps its body-fixed d_hat. 1 s^-2, measured beside it,
# was the same on the Heavy over 4 seeds and worse on INFANTE in gusts (docs/controller.md, "Current model")
DAMPING_FLOOR = 4.0


@compiled
def observe_disturbance(
    dist: np.ndarray, correction: np.ndarray, h: float, bandwidth: float, bound: float
) -> None:  # pragma: no cover - compiled
    """d_hat += (1 - exp(-L h)) (nu - nu_prior) / h, clipped to +-bound, in place: the prediction error of the
    last interval fed back.

    nu_prior already carries d_hat, so d_hat settles where the model's one-step prediction is unbiased: a
    first-order filter, bandwidth L, of the acceleration the model misses (a disturbance observer).
    """
    gain = (1.0 - math.exp(-bandwidth * h)) / h
    for i in range(3):
        dist[i] = min(max(dist[i] + gain * correction[i], -bound), bound)


@compiled
def move_water(
    water: np.ndarray, north: float, east: float, bound: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    """V_c = (north, east) within |V_c| <= bound, in place; returns how far it moved."""
    speed = math.hypot(north, east)
    if speed > bound:
        north, east = north * bound / speed, east * bound / speed
    moved = (north - water[0], east - water[1])
    water[0], water[1] = north, east
    return moved


@compiled
def observe_current(
    theta: np.ndarray,
    dist: np.ndarray,
    water: np.ndarray,
    s: np.ndarray,
    h: float,
    bandwidth: float,
    bound: float,
    dist_bound: float,
) -> None:  # pragma: no cover - compiled
    """Move the share 1 - exp(-L_c h) of d_hat's surge and sway into V_c, in place, leaving the model's
    acceleration at s as it was (to first order):

        A = d nu_dot / d V_c = -J(nu_r)[:, :2] R^T + r (R^T row 2, -R^T row 1, 0),
        A_uv dV = (1 - exp(-L_c h)) d_uv (damped least squares),   V_c += dV,   d_hat -= A dV

    with J the model's velocity Jacobian at nu_r = nu - R^T V_c (the second term: nu_c = R^T V_c turns with
    the vehicle). A body-fixed bias moved into V_c comes back into d_hat as the heading changes; a current
    stays, so d_hat tends to what no current explains. |V_c| <= bound; where A_uv is singular little moves
    (a model without damping cannot tell a current from a force).
    """
    c, sn = math.cos(s[2]), math.sin(s[2])
    cn, ce = water[0], water[1]
    rel = s[:6].copy()
    rel[3], rel[4] = through_water(s[2], s[3], s[4], water)
    jac = np.empty((3, 3))
    velocity_jacobian(theta, rel, jac)
    # only a hull the model says the water drags (J_uv's symmetric part negative semidefinite, and not
    # zero) is carried by a current; a model that has learnt otherwise (from a state no vehicle reaches)
    # moves nothing
    j01 = 0.5 * (jac[0, 1] + jac[1, 0])
    if not (jac[0, 0] <= 0.0 and jac[1, 1] <= 0.0 and jac[0, 0] * jac[1, 1] >= j01 * j01):
        return
    if jac[0, 0] + jac[1, 1] == 0.0:
        return
    a = np.empty((3, 2))
    for i in range(3):
        a[i, 0] = -(jac[i, 0] * c - jac[i, 1] * sn)
        a[i, 1] = -(jac[i, 0] * sn + jac[i, 1] * c)
    r = s[5]
    a[0, 0] -= r * sn
    a[0, 1] += r * c
    a[1, 0] -= r * c
    a[1, 1] -= r * sn
    # a damped least-squares step (Levenberg-Marquardt): where A_uv is nearly singular, as the sway of a
    # hull with only quadratic damping is at v_r = 0, V_c moves along what the data can tell
    g00 = a[0, 0] * a[0, 0] + a[1, 0] * a[1, 0]
    g01 = a[0, 0] * a[0, 1] + a[1, 0] * a[1, 1]
    g11 = a[0, 1] * a[0, 1] + a[1, 1] * a[1, 1]
    damping = DAMPING * (g00 + g11) + DAMPING_FLOOR
    g00, g11 = g00 + damping, g11 + damping
    det = g00 * g11 - g01 * g01
    k = 1.0 - math.exp(-bandwidth * h)
    bu, bv = k * dist[0], k * dist[1]
    qn, qe = a[0, 0] * bu + a[1, 0] * bv, a[0, 1] * bu + a[1, 1] * bv  # A_uv^T b
    dn, de = move_water(water, cn + (g11 * qn - g01 * qe) / det, ce + (g00 * qe - g01 * qn) / det, bound)
    for i in range(3):
        dist[i] = min(max(dist[i] - (a[i, 0] * dn + a[i, 1] * de), -dist_bound), dist_bound)


@compiled
def observe_water_step(
    water: np.ndarray, correction: np.ndarray, heading: float, share: float, bound: float
) -> None:  # pragma: no cover - compiled
    """Take the share of the velocity innovation's surge and sway as a step of V_c, in place:

        V_c += share R(psi) (du, dv),   |V_c| <= bound,   correction -= R(psi)^T (what V_c moved)

    A gust carries a neutrally buoyant hull with it at once: its velocity over the ground steps while nu_r
    does not, so the innovation is the water's velocity step, not an acceleration. Fed whole to d_hat, a
    step reads as an acceleration held across the horizon, on top of the step the state already carries.
    Unlike the drag channel (observe_current) it is not gated on the model's drag: gated, INFANTE's
    everything at once flew worse (docs/controller.md, "A gust moves the hull at once").
    """
    c, sn = math.cos(heading), math.sin(heading)
    du, dv = share * correction[0], share * correction[1]
    dn, de = move_water(water, water[0] + c * du - sn * dv, water[1] + sn * du + c * dv, bound)
    correction[0] -= c * dn + sn * de
    correction[1] -= -sn * dn + c * de


# The same arguments as `rollout`, deliberately: kernels take plain arrays and floats, positionally.
@compiled
def observe(
    theta: np.ndarray,
    gim: np.ndarray,
    dist: np.ndarray,
    lag: float,
    water: np.ndarray,
    state: np.ndarray,
    commands: np.ndarray,
    durations: np.ndarray,
    z: np.ndarray,
    filtered: bool,
    est_x: np.ndarray,
    est_p: np.ndarray,
    qc: np.ndarray,
    r: np.ndarray,
    est_out: np.ndarray,
    bandwidth: float,
    bound: float,
    current_bandwidth: float,
    current_bound: float,
    current_share: float,
    innovation: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """One observation, in place and in one call (the critical path's bookkeeping, fused):

    prior = the model rolled out from `state` (at t0) through the commands acting until t; the estimate at t
    = the Kalman update of prior with z (`filtered`; the estimator's `fuse` on its buffers), else z itself;
    innovation = z - prior (heading wrapped). With L_c > 0 the share `current_share` of the estimate's
    one-step velocity error is taken as a step of V_c, d_hat is fed the rest, and then some of d_hat moves
    into V_c. `state` becomes the estimate at t (and the modelled thruster wrench then).
    """
    prior = np.empty(9)
    rollout(theta, gim, dist, lag, water, state, commands, durations, prior)
    h = 0.0
    for k in range(durations.shape[0]):
        h += durations[k]
    if filtered:
        jac = np.empty((3, 3))
        rel = prior.copy()  # f acts on nu_r: its Jacobian is taken there
        rel[3], rel[4] = through_water(prior[2], prior[3], prior[4], water)
        velocity_jacobian(theta, rel, jac)
        fuse(est_x, est_p, jac, qc, r, h, prior[:6].copy(), z, est_out)
        for i in range(6):
            state[i] = est_out[0, i]
    else:
        for i in range(6):
            state[i] = z[i]
    for i in range(3):
        state[6 + i] = prior[6 + i]
    for i in range(6):
        innovation[i] = z[i] - prior[i]
    innovation[2] = -((-innovation[2] + math.pi) % (2.0 * math.pi) - math.pi)
    if bandwidth > 0.0 and h > 0.0:
        correction = np.empty(3)
        for i in range(3):
            correction[i] = state[3 + i] - prior[3 + i]
        if current_bandwidth > 0.0 and current_share > 0.0:
            observe_water_step(water, correction, state[2], current_share, current_bound)
        observe_disturbance(dist, correction, h, bandwidth, bound)
        if current_bandwidth > 0.0:
            observe_current(theta, dist, water, state, h, current_bandwidth, current_bound, bound)
