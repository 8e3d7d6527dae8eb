"""What the instrumentation makes of the truth: seeded noise, bias, occasional spikes (the
paper's noisy sideslip) and quantization, per telemetered channel."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ChannelNoise:
    """A channel's instrumentation: rms noise, constant bias and quantization step, in the
    channel's unit; spikes of ``spike_size`` with probability ``spike_rate`` per frame."""

    noise: float = 0.0
    bias: float = 0.0
    lsb: float = 0.0
    spike_rate: float = 0.0
    spike_size: float = 0.0


# Typical flight-test instrumentation of a fighter; the sideslip vane spikes (seed paper,
# Fig. 7: "the spikes appearing in the flight data of the sideslip-angle trace are the result
# of noisy aircraft measurements").
FLIGHT_TEST_INSTRUMENTATION: dict[str, ChannelNoise] = {
    "alpha_deg": ChannelNoise(noise=0.03, lsb=0.01),
    "beta_deg": ChannelNoise(noise=0.03, lsb=0.01, spike_rate=0.004, spike_size=2.5),
    "q_dps": ChannelNoise(noise=0.05, lsb=0.01),
    "p_dps": ChannelNoise(noise=0.05, lsb=0.01),
    "r_dps": ChannelNoise(noise=0.05, lsb=0.01),
    "theta_deg": ChannelNoise(noise=0.02, lsb=0.01),
    "phi_deg": ChannelNoise(noise=0.02, lsb=0.01),
    "nz_g": ChannelNoise(noise=0.003, lsb=0.001),
    "ny_g": ChannelNoise(noise=0.002, lsb=0.001),
    "vt_fps": ChannelNoise(noise=0.3, lsb=0.1),
    "alt_ft": ChannelNoise(noise=2.0, lsb=1.0),
    "elevator_deg": ChannelNoise(noise=0.01, lsb=0.01),
    "aileron_deg": ChannelNoise(noise=0.01, lsb=0.01),
    "rudder_deg": ChannelNoise(noise=0.01, lsb=0.01),
    "canard_deg": ChannelNoise(noise=0.01, lsb=0.01),
    "flap_deg": ChannelNoise(noise=0.01, lsb=0.01),
    "strake_deg": ChannelNoise(noise=0.01, lsb=0.01),
    "stick_pitch_in": ChannelNoise(lsb=0.001),
    "stick_roll_in": ChannelNoise(lsb=0.001),
    "pedal_in": ChannelNoise(lsb=0.001),
}


@dataclass
class Instrumentation:
    """Measures the truth frame by frame with a seeded generator (reproducible runs)."""

    channels: Mapping[str, ChannelNoise] = field(
        default_factory=lambda: FLIGHT_TEST_INSTRUMENTATION
    )
    seed: int = 0
    enabled: bool = True

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self.spikes: list[tuple[float, str]] = []

    def measure(self, t_s: float, truth: Mapping[str, float]) -> dict[str, float]:
        out = {}
        for name, value in truth.items():
            model = self.channels.get(name)
            if not self.enabled or model is None:
                out[name] = value
                continue
            measured = value + model.bias + model.noise * float(self._rng.standard_normal())
            if model.spike_rate and float(self._rng.random()) < model.spike_rate:
                measured += model.spike_size * (1.0 if self._rng.random() < 0.5 else -1.0)
                self.spikes.append((t_s, name))
            if model.lsb:
                measured = round(measured / model.lsb) * model.lsb
            out[name] = measured
        return out
