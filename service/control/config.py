"""Controller options and the presets of CONTROLLER.md."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

IdentifierKind = Literal["paper", "series_parallel"]
WeightSignal = Literal["y_tilde", "y_hat"]
PredictorKind = Literal["paper", "anchored", "oracle", "none"]
ReferenceTiming = Literal["t", "preview"]

# M = diag(m - X_udot, m - Y_vdot, Iz - N_rdot) of INFANTE, eq. (44). The controller knows M (the paper's
# assumption); the SITL computes the same numbers from its own parameters, and a test pins that they agree.
INFANTE_INERTIA: tuple[float, float, float] = (2234.5 + 142.0, 2234.5 + 1715.0, 2000.0 + 1350.0)

_DELAY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ControllerConfig:
    """Every knob of the controller; names follow the paper's symbols."""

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
    ts: float = 0.05  # control period, s
    delay: float = 2.0  # input delay d, s
    inertia: tuple[float, float, float] = INFANTE_INERTIA

    def __post_init__(self) -> None:
        for name in ("gamma", "mu", "lambda1", "lambda2", "k_r", "sigmoid_gain", "ts", "delay", "a1", "a2"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"controller option {name} must be finite, got {value}")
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
        for name, allowed in (
            ("identifier", ("paper", "series_parallel")),
            ("weight_signal", ("y_tilde", "y_hat")),
            ("predictor", ("paper", "anchored", "oracle", "none")),
            ("reference_timing", ("t", "preview")),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")

    @property
    def error_lag(self) -> float:
        """Scoring lag (CONTROLLER.md): error against eta_d(t - d) for t_ref = t, eta_d(t) for preview."""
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
_DEFAULT = ControllerConfig()

PRESETS: dict[str, ControllerConfig] = {
    "paper": _PAPER,
    "default": _DEFAULT,
    # Baselines run with the default options otherwise (CONTROLLER.md).
    "none": _DEFAULT.replace(predictor="none"),
    "oracle": _DEFAULT.replace(predictor="oracle"),
}


def preset(name: str, **overrides: object) -> ControllerConfig:
    """A preset by name, with some options overridden (e.g. `delay=1.0`)."""
    try:
        base = PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; choose from {', '.join(PRESETS)}") from None
    return base.replace(**overrides) if overrides else base
