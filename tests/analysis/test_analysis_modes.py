"""Frequency and damping: closed forms (a second-order response with known wn and zeta, a
decaying cosine), the demo's linear models against their own eigenvalues, and the flight
against the model side by side."""

import math

import numpy as np
import pytest
import scipy.signal as sig

from overplot.analysis.modes import fit_second_order, frequency_and_damping, log_decrement
from overplot.analysis.prediction import predict
from overplot.analysis.quicklook import axis_modes
from overplot.analysis.records import Record
from overplot.errors import ModelError
from overplot.lti.card import ModelCard
from overplot.lti.discretize import zoh
from overplot.lti.simulate import simulate
from overplot.lti.statespace import StateSpace
from overplot.sim.run import Flight

DT_S = 0.025
T = np.arange(0.0, 12.0, DT_S)
DOUBLET = np.where((T >= 1.0) & (T < 2.0), 1.0, np.where((T >= 2.0) & (T < 3.0), -1.0, 0.0))


def second_order(wn: float, zeta: float, *, zero: float = 0.5) -> np.ndarray:
    """The response of ``wn^2 (zero s + 1) / (s^2 + 2 zeta wn s + wn^2)`` to the doublet, by
    scipy (``lsim`` joins the samples linearly, as the fit does)."""
    system = ([zero * wn**2, wn**2], [1.0, 2.0 * zeta * wn, wn**2])
    return sig.lsim(system, DOUBLET, T)[1]


def dutch_roll(model: StateSpace) -> tuple[float, float]:
    pole = next(p for p in model.poles() if p.imag > 0.1)
    return abs(pole), -pole.real / abs(pole)


@pytest.mark.parametrize(("wn", "zeta"), [(2.8, 0.12), (4.0, 0.45), (1.2, 0.8)])
def test_fit_recovers_a_second_order_system(wn: float, zeta: float) -> None:
    result = fit_second_order(T, DOUBLET, second_order(wn, zeta))
    assert result.method == "fit" and result.quality == pytest.approx(1.0, abs=1e-9)
    assert result.wn_radps == pytest.approx(wn, rel=1e-6)
    assert result.zeta == pytest.approx(zeta, rel=1e-6)


def test_fit_with_noise_stays_close() -> None:
    clean = second_order(2.8, 0.12)
    rng = np.random.default_rng(7)
    noisy = clean + rng.normal(0.0, 0.02 * clean.std(), clean.size)
    result = fit_second_order(T, DOUBLET, noisy)
    assert result.wn_radps == pytest.approx(2.8, rel=0.01)
    assert result.zeta == pytest.approx(0.12, rel=0.05)
    assert 0.99 < result.quality < 1.0
    assert result.rms == pytest.approx(0.02 * clean.std(), rel=0.1)


def test_fit_with_a_real_pole_recovers_the_oscillatory_pair() -> None:
    # A roll-rate-like response: the roll mode (s + 3) and a Dutch roll pair.
    wn, zeta, roll = 2.8, 0.12, 3.0
    system = ([1.0, 0.5, 4.0], np.polymul([1.0, roll], [1.0, 2 * zeta * wn, wn**2]))
    y = sig.lsim(system, DOUBLET, T)[1]
    result = fit_second_order(T, DOUBLET, y, real_pole=True)
    assert result.wn_radps == pytest.approx(wn, rel=1e-5)
    assert result.zeta == pytest.approx(zeta, rel=1e-5)


def test_log_decrement_of_a_decaying_cosine_is_the_closed_form() -> None:
    wn, zeta = 2.8, 0.12
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1.7 * np.exp(-zeta * wn * T) * np.cos(wd * T + 0.4)
    result = log_decrement(T, y)
    # delta = ln(x(t) / x(t + Td)) = zeta wn Td; zeta = delta / sqrt(4 pi^2 + delta^2).
    delta = zeta * wn * 2 * math.pi / wd
    assert delta / math.sqrt(4 * math.pi**2 + delta**2) == pytest.approx(zeta, rel=1e-12)
    assert result.method == "log_decrement" and result.overshoots >= 8
    assert result.zeta == pytest.approx(zeta, rel=1e-4)
    assert result.wn_radps == pytest.approx(wn, rel=1e-4)
    assert result.quality == pytest.approx(1.0, abs=1e-6)


def test_log_decrement_needs_three_overshoots() -> None:
    wn, zeta = 2.8, 0.6
    wd = wn * math.sqrt(1 - zeta**2)
    y = np.exp(-zeta * wn * T) * np.cos(wd * T) + np.random.default_rng(1).normal(0, 0.01, T.size)
    with pytest.raises(ModelError, match="needs 3 overshoots clear of the noise, found [0-2]"):
        log_decrement(T, y)
    # "auto" falls back to the fit where the log decrement cannot be had.
    noisy = second_order(2.8, 0.6) + np.random.default_rng(2).normal(0, 0.01, T.size)
    results = frequency_and_damping(T, DOUBLET, {"flight": noisy}, method="auto")
    assert results["flight"].method == "fit"
    assert results["flight"].zeta == pytest.approx(0.6, rel=0.02)


def test_methods_side_by_side_per_source() -> None:
    responses = {"flight": second_order(2.8, 0.1), "linear": second_order(2.2, 0.2)}
    fits = frequency_and_damping(T, DOUBLET, responses)
    assert {k: round(v.wn_radps, 6) for k, v in fits.items()} == {"flight": 2.8, "linear": 2.2}
    auto = frequency_and_damping(T, DOUBLET, responses, method="auto")
    assert auto["flight"].method == "log_decrement"  # lightly damped: overshoots enough
    assert auto["flight"].zeta == pytest.approx(0.1, rel=0.02)
    with pytest.raises(ModelError, match="method must be one of"):
        frequency_and_damping(T, DOUBLET, responses, method="eyeball")


@pytest.mark.parametrize("which", ["lateral_wrong", "lateral_true"])
def test_dutch_roll_fitted_from_a_simulated_response_is_the_models_eigenvalue(
    which: str, request: pytest.FixtureRequest, fig7_noisy: Flight
) -> None:
    model: StateSpace = request.getfixturevalue(which)
    # The linear model driven by the flight's rudder doublet alone.
    window = [(t, v) for t, v in fig7_noisy.frames if 7.0 <= t < 12.0]
    t = np.array([t for t, _ in window])
    rudder = np.array([v["rudder_deg"] for _, v in window])
    rudder -= rudder[0]
    record = Record(t, ("aileron_deg", "rudder_deg"), (), np.column_stack([0 * rudder, rudder]),
                    np.zeros((t.size, 0)))  # fmt: skip
    beta = predict(model.select(outputs=["beta_deg"]), record)[:, 0]
    result = fit_second_order(t, rudder, beta)
    wn, zeta = dutch_roll(model)
    assert result.wn_radps == pytest.approx(wn, rel=0.01)
    assert result.zeta == pytest.approx(zeta, rel=0.03)


def test_log_decrement_of_the_models_free_dutch_roll(lateral_true: StateSpace) -> None:
    # A short rudder pulse, then 20 s of free response.
    t = np.arange(0.0, 20.0, DT_S)
    u = np.column_stack([0 * t, np.where((t >= 0.5) & (t < 0.8), 2.0, 0.0)])
    beta = simulate(zoh(lateral_true.select(outputs=["beta_deg"]), DT_S), u).outputs[:, 0]
    result = log_decrement(t, beta, start_s=0.8)
    wn, zeta = dutch_roll(lateral_true)
    assert result.overshoots >= 6
    assert result.wn_radps == pytest.approx(wn, rel=0.02)
    assert result.zeta == pytest.approx(zeta, rel=0.05)


def test_flight_and_models_side_by_side_show_the_wrong_dutch_roll(
    fig7_noisy: Flight, lateral_wrong: StateSpace, lateral_true: StateSpace
) -> None:
    frames = fig7_noisy.frames
    t = np.array([t for t, _ in frames])
    channels = {c: np.array([v[c] for _, v in frames]) for c in fig7_noisy.channels}
    inputs = np.column_stack([channels[c] - channels[c][0] for c in ("aileron_deg", "rudder_deg")])
    record = Record(t, ("aileron_deg", "rudder_deg"), (), inputs, np.zeros((t.size, 0)))
    window = (t >= 7.0) & (t < 12.0)  # the rudder doublet and what follows

    def traces(model: StateSpace) -> dict[str, np.ndarray]:
        y = predict(model.select(outputs=["beta_deg", "r_dps"]), record)
        return {"beta_deg": y[window, 0], "r_dps": y[window, 1]}

    result = axis_modes(
        t[window],
        {c: channels[c][window] for c in ("aileron_deg", "rudder_deg")},
        {"flight": {c: channels[c][window] for c in ("beta_deg", "r_dps")},
         "linear": traces(lateral_wrong), "true linear": traces(lateral_true)},
        axis="dutch_roll",
    )  # fmt: skip
    assert (result.input, result.channel) == ("rudder_deg", "beta_deg")
    flight, linear, true = (result.modes[k] for k in ("flight", "linear", "true linear"))
    # The flight's Dutch roll is the true airframe's, within 1 %; the card's is 22 % slow.
    assert flight.wn_radps == pytest.approx(true.wn_radps, rel=0.01)
    assert flight.zeta == pytest.approx(true.zeta, rel=0.05)
    assert linear.wn_radps < 0.8 * flight.wn_radps
    # Each model's fit is near its own eigenvalue, though not on it: the aileron moves
    # during the rudder doublet too, so beta is not the rudder's response alone.
    for mode, model in ((linear, lateral_wrong), (true, lateral_true)):
        wn, zeta = dutch_roll(model)
        assert mode.wn_radps == pytest.approx(wn, rel=0.03)
        assert mode.zeta == pytest.approx(zeta, rel=0.15)


def test_pitch_axis_uses_the_stick_and_q(
    pitch_small_noisy: Flight, demo_cards: dict[str, ModelCard]
) -> None:
    card = demo_cards["longitudinal"]
    frames = [(t, v) for t, v in pitch_small_noisy.frames if t < 7.5]  # the two doublets
    t = np.array([t for t, _ in frames])
    stick = np.array([v["stick_pitch_in"] for _, v in frames])
    q_flight = np.array([v["q_dps"] for _, v in frames])
    linear = simulate(card.model, (stick - card.trim["stick_pitch_in"])[:, None],
                      deadbands=card.deadbands).outputs  # fmt: skip
    q_linear = linear[:, card.model.output_index("q_dps")]
    result = axis_modes(
        t, {"stick_pitch_in": stick}, {"flight": {"q_dps": q_flight}, "linear": {"q_dps": q_linear}},
        axis="pitch",
    )  # fmt: skip
    assert (result.input, result.channel) == ("stick_pitch_in", "q_dps")
    flight, predicted = result.modes["flight"], result.modes["linear"]
    # The augmented (closed-loop) short period, the same in flight and in the stick-driven
    # card (the card's pitch axis has no deliberate error).
    assert flight.quality > 0.95
    assert flight.wn_radps == pytest.approx(predicted.wn_radps, rel=0.05)
    assert flight.zeta == pytest.approx(predicted.zeta, rel=0.1)


def test_axis_modes_refuses_what_it_cannot_pick() -> None:
    with pytest.raises(ModelError, match="axis must be one of"):
        axis_modes(T, {"rudder_deg": DOUBLET}, {"flight": {"beta_deg": DOUBLET}}, axis="yaw")
    with pytest.raises(ModelError, match="no input among"):
        axis_modes(T, {"throttle": DOUBLET}, {"flight": {"beta_deg": DOUBLET}}, axis="dutch_roll")
    with pytest.raises(ModelError, match="no channel in every source"):
        axis_modes(T, {"rudder_deg": DOUBLET}, {"a": {"beta_deg": DOUBLET}, "b": {"q_dps": DOUBLET}},
                   axis="dutch_roll")  # fmt: skip


def test_the_fits_uncertainty_is_the_scatter_of_its_estimates_over_noise_seeds() -> None:
    # An independent check of the covariance: the spread of wn and zeta over 40 noisy flights
    # of one system is what each fit says its own standard deviation is.
    clean = second_order(2.8, 0.2)
    rng = np.random.default_rng(11)
    fits = [
        fit_second_order(T, DOUBLET, clean + rng.normal(0.0, 0.05 * clean.std(), clean.size))
        for _ in range(40)
    ]
    wn_sigmas = [f.wn_sigma_radps for f in fits]
    zeta_sigmas = [f.zeta_sigma for f in fits]
    assert all(s is not None and s > 0 for s in wn_sigmas + zeta_sigmas)
    scatter_wn = float(np.std([f.wn_radps for f in fits], ddof=1))
    scatter_zeta = float(np.std([f.zeta for f in fits], ddof=1))
    # 40 samples: the scatter's own standard error is about 11 %.
    assert float(np.mean(wn_sigmas)) == pytest.approx(scatter_wn, rel=0.3)  # type: ignore[arg-type]
    assert float(np.mean(zeta_sigmas)) == pytest.approx(scatter_zeta, rel=0.3)  # type: ignore[arg-type]
