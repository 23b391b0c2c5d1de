"""The fast RK4 step is the readable one (sitl.dynamics.rk4) to the bit, on every kind of plant."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from auv_npc.sitl.dynamics import Environment, InfanteParams, rk4
from auv_npc.sitl.integrator import PlanarIntegrator

finite = st.floats(-5.0, 5.0, allow_nan=False)
force = st.floats(-3000.0, 3000.0, allow_nan=False)
PLANTS = [
    (InfanteParams(), Environment()),
    (InfanteParams().scaled(0.7), Environment(0.2, -0.1, (500.0, 400.0, 300.0), 0.2)),
    (InfanteParams(n_rr=-30.0).scaled(1.3), Environment(thruster_lag=0.35)),
    (InfanteParams(), Environment(current_north=0.14, current_east=0.14, saturation=(80.0, 80.0, 20.0))),
]


@settings(max_examples=400, deadline=None)
@given(
    plant=st.sampled_from(PLANTS),
    state=st.tuples(*[finite] * 9),
    command=st.tuples(force, force, force),
    h=st.sampled_from([0.01, 0.005, 0.05]),
)
def test_the_fast_step_is_the_readable_step_bit_for_bit(
    plant: tuple[InfanteParams, Environment],
    state: tuple[float, ...],
    command: tuple[float, float, float],
    h: float,
) -> None:
    params, env = plant
    assert PlanarIntegrator(params, env).step(state, command, h) == rk4(params, env, state, command, h)  # type: ignore[arg-type]


def test_a_long_run_stays_on_the_readable_trajectory() -> None:
    params, env = PLANTS[1]
    fast, slow = PlanarIntegrator(params, env), (0.0, 0.0, 0.3, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0)
    state = slow
    for k in range(5000):
        command = (400.0 * (k % 7 - 3), 100.0 * (k % 5 - 2), 50.0 * (k % 3 - 1))
        state, slow = fast.step(state, command, 0.01), rk4(params, env, slow, command, 0.01)
    assert state == slow
