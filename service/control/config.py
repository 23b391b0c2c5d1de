"""Controller options and the presets of docs/controller.md."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

from auv_npc.service.control.reference import CONTROL_PERIOD_S
from auv_npc.service.estimation.config import EstimatorConfig

ModelKind = Literal["nn", "physics"]
IdentifierKind = Literal["paper", "series_parallel"]
WeightSignal = Literal["y_tilde", "y_hat"]
PredictorKind = Literal["paper", "anchored", "oracle", "none"]
ReferenceTiming = Literal["t", "preview"]
StepOrder = Literal["learn_first", "command_first"]

# M = diag(m - X_udot, m - Y_vdot, Iz - N_rdot) of INFANTE, eq. (44). The controller knows M (the paper's
# assumption); the SITL computes the same numbers from its own parameters, and a test pins that they agree.
INFANTE_INERTIA: tuple[float, float, float] = (2234.5 + 142.0, 2234.5 + 1715.0, 2000.0 + 1350.0)

_DELAY_TOLERANCE = 1e-9


def _require_finite(owner: object, names: tuple[str, ...]) -> None:
    for name in names:
        value = getattr(owner, name)
        if not math.isfinite(value):
            raise ValueError(f"controller option {name} must be finite, got {value}")


@dataclass(frozen=True)
class Damping:
    """A vehicle's damping derivatives (SI, Fossen's signs: resisting terms negative), linear ones at the
    reference speed U already: D(nu) nu = -(x_u u + x_uu |u| u, y_v v + y_r r + y_vv |v| v,
    n_v v + n_r r + n_vv |v| v + n_rr |r| r)."""

    x_u: float = 0.0
    x_uu: float = 0.0
    y_v: float = 0.0
    y_r: float = 0.0
    y_vv: float = 0.0
    n_v: float = 0.0
    n_r: float = 0.0
    n_vv: float = 0.0
    n_rr: float = 0.0

    @classmethod
    def from_coefficients(cls, c: dict[str, float]) -> Damping:
        """From a profile's planar coefficients (`VehicleProfile.planar_coefficients()`), U applied."""
        u_ref = c["u_ref"]
        return cls(
            x_u=c["x_u"], x_uu=c["x_uu"], y_v=c["y_v"] * u_ref, y_r=c["y_r"] * u_ref, y_vv=c["y_vv"],
            n_v=c["n_v"] * u_ref, n_r=c["n_r"] * u_ref, n_vv=c["n_vv"], n_rr=c.get("n_rr", 0.0),
        )  # fmt: skip


@dataclass(frozen=True)
class PhysicsConfig:
    """The `physics` model's identifier, disturbance observer and actuator model (docs/controller.md)."""

    forgetting: float = 0.9995  # lambda of the recursive least squares, per control period
    p0_drift: float = 1.0  # initial covariance of the drift parameters theta
    p0_gain: float = 0.25  # initial covariance of the input gains g (nominal g = 1)
    p_trace_max: float = 50.0  # covariance trace bound per axis: no wind-up in unexcited directions
    gain_bounds: tuple[float, float] = (0.4, 2.5)  # projection of g (plant mass / nominal mass in 1/g)
    theta_bound: float = 5.0  # projection box |theta_j| <= bound, 1/s, m^-1 or s^-1 units
    regressor_filter: float = 1.0  # a of the filtered regressors F(s) = a / (s + a), rad/s
    regressor_highpass: float = 0.2  # b > 0: F(s) s / (s + b) instead, rad/s (slow effects to the observer)
    dead_zone: float = 0.0  # no update while |filtered prediction error| < dead_zone, m/s^2
    coriolis_prior: bool = True  # start theta at -M^-1 C(nu) nu, which the known M fixes
    learn_gain: bool = True  # learn the input gains g (else g = 1: the nominal M)
    bias_feature: bool = True  # a constant among the features (a current's mean effect)
    # after a restart, learn during the rejoin and its saturated catch-up too: off, the model has learnt
    # already and a catch-up is outside the mission's regime (docs/controller.md, "Rejoin"); the first
    # engagement always learns through its rejoin
    learn_in_restart_rejoin: bool = False
    observer_bandwidth: float = 0.5  # L of the disturbance observer, rad/s; 0 = off
    disturbance_bound: float = 0.5  # |d_hat| <= bound per axis, m/s^2 (rad/s^2 in yaw)
    # L_c of the current observer (what of d_hat an earth-fixed water velocity explains moves into V_c,
    # carried across the prediction horizon), rad/s; 0 = no current model (and none without the observer)
    current_bandwidth: float = 0.0
    current_bound: float = 1.5  # |V_c| <= bound, m/s
    # the share of each velocity innovation (surge, sway) taken as a step of V_c, the rest left to d_hat: a
    # gust carries the hull at once, which d_hat would read as an acceleration. Only with current_bandwidth
    # > 0; below 1, since with nothing left to d_hat a force could show only as a drifting V_c
    current_share: float = 0.0
    # learn y - d_hat, what the disturbance observer has not already taken: a gust's acceleration, which the
    # loop answers with the command, otherwise reads as a weak thruster and drives g to its bound
    learn_past_observer: bool = False
    # (extra delay delta, thruster lag T) the identifier's bank weighs, s; the first is where it starts
    timing_candidates: tuple[tuple[float, float], ...] = (
        (0.0, 0.0), (0.0, 0.1), (0.0, 0.2), (0.0, 0.35), (0.0, 0.5),
        (0.1, 0.0), (0.2, 0.0), (0.3, 0.0), (0.5, 0.0),
    )  # fmt: skip
    lag_score_time: float = 20.0  # s, memory of the bank's error scores

    def __post_init__(self) -> None:
        _require_finite(
            self,
            ("forgetting", "p0_drift", "p0_gain", "p_trace_max", "theta_bound", "regressor_filter"),
        )
        _require_finite(
            self,
            ("regressor_highpass", "dead_zone", "observer_bandwidth", "disturbance_bound", "lag_score_time"),
        )
        _require_finite(self, ("current_bandwidth", "current_bound", "current_share"))
        if not 0.0 < self.forgetting <= 1.0:
            raise ValueError(f"forgetting factor must be in (0, 1], got {self.forgetting}")
        if min(self.p0_drift, self.p0_gain, self.p_trace_max, self.theta_bound) <= 0:
            raise ValueError("p0_drift, p0_gain, p_trace_max and theta_bound must be > 0")
        if not (self.regressor_filter > 0 and self.lag_score_time > 0):
            raise ValueError("regressor_filter and lag_score_time must be positive")
        if not self.timing_candidates or any(
            len(pair) != 2 or not (math.isfinite(pair[0]) and 0 <= pair[1] < math.inf)
            for pair in self.timing_candidates
        ):
            raise ValueError(
                "timing candidates must be one or more (extra delay, lag >= 0) pairs in s, "
                f"got {self.timing_candidates}"
            )
        low, high = self.gain_bounds
        if not 0.0 < low <= 1.0 <= high or not math.isfinite(high):
            raise ValueError(f"gain bounds must satisfy 0 < low <= 1 <= high, got {self.gain_bounds}")
        if min(self.regressor_highpass, self.dead_zone, self.observer_bandwidth, self.disturbance_bound) < 0:
            raise ValueError(
                "regressor_highpass, dead_zone, observer_bandwidth, disturbance_bound must be >= 0"
            )
        if self.current_bandwidth < 0 or self.current_bound <= 0:
            raise ValueError(
                f"current_bandwidth must be >= 0 and current_bound > 0, got {self.current_bandwidth} and "
                f"{self.current_bound}"
            )
        if not 0.0 <= self.current_share < 1.0:
            raise ValueError(f"current_share must be in [0, 1), got {self.current_share}")


@dataclass(frozen=True)
class ControllerConfig:
    """Every knob of the controller; names follow the paper's symbols."""

    model: ModelKind = "nn"  # nn: the paper's sigmoid NN, eq. (9); physics: body-frame features + RLS
    identifier: IdentifierKind = "series_parallel"
    weight_signal: WeightSignal = "y_tilde"
    gamma: float = 0.2  # Gamma of eq. (11)
    mu: float = 0.3  # mu of eq. (11), the sigma-modification leak
    predictor: PredictorKind = "anchored"
    reference_timing: ReferenceTiming = "preview"
    saturation: tuple[float, float, float] | None = (2000.0, 2000.0, 2000.0)  # |X|, |Y| N and |N| N m
    a1: float = -3.0  # A1 = a1 I, eq. (6)
    a2: float = -2.0  # A2 = a2 I
    lambda1: float = 2.0  # filter gain of eq. (24)
    lambda2: float = 2.0  # printed in the paper; with a first-order filter it has no effect (kept for record)
    k_r: float = 8.0  # K_r of eq. (27)
    sigmoid_gain: float = 0.5  # a of the regressor
    ts: float = CONTROL_PERIOD_S
    delay: float = 2.0  # input delay d, s
    inertia: tuple[float, float, float] = INFANTE_INERTIA
    # the vehicle's damping where the physics identifier starts (from its profile); None: from none at all
    damping: Damping | None = None
    order: StepOrder = "learn_first"  # where learning from the last interval sits in a step
    physics: PhysicsConfig = PhysicsConfig()  # used by model = "physics"
    estimator: EstimatorConfig | None = None  # model = "physics" only; None: the raw measurement
    rejoin_s: float = 0.0  # > 0: join the path from the start pose over this long (model = "physics")
    rejoin_shape: Literal["cubic", "quintic"] = "quintic"  # the blend of the rejoin (docs/controller.md)
    # thrust_chain: command through the profile's ArduSub chain and T200 curve, learning and predicting
    # on the wrench it gives (a profile without [actuators]: linear); linear: MANUAL_CONTROL as force
    actuators: Literal["linear", "thrust_chain"] = "linear"

    def __post_init__(self) -> None:
        _require_finite(
            self, ("gamma", "mu", "lambda1", "lambda2", "k_r", "sigmoid_gain", "ts", "delay", "a1", "a2")
        )
        if self.ts <= 0:
            raise ValueError(f"control period ts must be positive, got {self.ts}")
        if self.delay < 0:
            raise ValueError(f"input delay d must be >= 0 s, got {self.delay}")
        steps = self.delay / self.ts
        if abs(steps - round(steps)) > _DELAY_TOLERANCE * max(1.0, steps):
            raise ValueError(
                f"input delay d = {self.delay} s is not a whole number of control periods ts = {self.ts} s"
            )
        if self.a1 >= 0 or self.a2 >= 0:
            raise ValueError(
                f"A = [[0, I], [a1 I, a2 I]] must be Hurwitz: need a1, a2 < 0, got {self.a1}, {self.a2}"
            )
        if self.gamma < 0 or self.mu < 0 or self.k_r <= 0 or self.lambda1 <= 0:
            raise ValueError("gamma and mu must be >= 0, k_r and lambda1 > 0")
        if any(not (m > 0 and math.isfinite(m)) for m in self.inertia):
            raise ValueError(f"inertia must be three positive numbers, got {self.inertia}")
        if self.saturation is not None and any(not (s > 0) for s in self.saturation):
            raise ValueError(f"saturation limits must be positive, got {self.saturation}")
        if not (self.rejoin_s >= 0 and math.isfinite(self.rejoin_s)):
            raise ValueError(f"rejoin time must be >= 0 s, got {self.rejoin_s}")
        for name, allowed in (
            ("model", ("nn", "physics")),
            ("identifier", ("paper", "series_parallel")),
            ("weight_signal", ("y_tilde", "y_hat")),
            ("predictor", ("paper", "anchored", "oracle", "none")),
            ("reference_timing", ("t", "preview")),
            ("order", ("learn_first", "command_first")),
            ("actuators", ("linear", "thrust_chain")),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.model == "physics" and self.predictor == "paper":
            raise ValueError("the physics model runs the anchored, oracle or none predictor, not paper (22)")
        if self.model == "nn" and (self.estimator is not None or self.rejoin_s > 0 or self.damping):
            raise ValueError(
                "the state estimator, the rejoin and a damping prior come with the physics model only"
            )

    @property
    def error_lag(self) -> float:
        """Scoring lag (docs/controller.md): the error against eta_d(t - d) for t_ref = t, eta_d(t) for
        preview."""
        return self.delay if self.reference_timing == "t" else 0.0

    @property
    def delay_steps(self) -> int:
        return round(self.delay / self.ts)

    def replace(self, **changes: object) -> ControllerConfig:
        return dataclasses.replace(self, **changes)


_PAPER = ControllerConfig(
    identifier="paper",
    gamma=6.0,
    mu=0.3,
    predictor="paper",
    reference_timing="t",
    saturation=None,
)
# The engineered preset of the first release, kept bit for bit: the paper's NN, series-parallel, anchored.
_ANCHORED = ControllerConfig()
# The robust design of docs/controller.md: every option below is there for a measured reason.
_DEFAULT = ControllerConfig(
    model="physics",
    order="command_first",
    lambda1=1.0,
    k_r=2.0,
    estimator=EstimatorConfig(),
    rejoin_s=16.0,
    rejoin_shape="cubic",
    actuators="thrust_chain",
)

PRESETS: dict[str, ControllerConfig] = {
    "default": _DEFAULT,
    # The default with the current model, learning past the observer and a share of each innovation taken
    # as the water (issue 22): better on the Heavy in a current and on INFANTE's everything at once, no
    # divergence measured; the Heavy's profile flies it, INFANTE's does not, as its gusts at d = 2 s are
    # worse with it (docs/controller.md, "Which preset flies a vehicle")
    "default-current": _DEFAULT.replace(
        physics=dataclasses.replace(
            _DEFAULT.physics, current_bandwidth=2.0, learn_past_observer=True, current_share=0.3
        )
    ),
    # The default before the thrust chain (issue 22), kept bit for bit: MANUAL_CONTROL taken as force.
    "default-linear": _DEFAULT.replace(actuators="linear"),
    "anchored": _ANCHORED,
    "paper": _PAPER,
    # Baselines run with the anchored options otherwise, exactly as they did beside the first release.
    "none": _ANCHORED.replace(predictor="none"),
    "oracle": _ANCHORED.replace(predictor="oracle"),
}


def preset(name: str, **overrides: object) -> ControllerConfig:
    """A preset by name, with some options overridden (e.g. `delay=1.0`)."""
    try:
        base = PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; choose from {', '.join(PRESETS)}") from None
    return base.replace(**overrides) if overrides else base
