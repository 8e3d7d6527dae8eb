"""The channel sets named once in ``channels``: standard names with their units, and what the
flight-control system, the simulator and the pilot use of them."""

from __future__ import annotations

import pytest

from overplot.channels import (
    PILOT_CONTROLS,
    PRIMARY_SURFACES,
    STANDARD_CHANNELS,
    SURFACES,
    validate_name,
)
from overplot.fcs.demo import FLIGHT_CONTROL_SYSTEMS
from overplot.sim.flight import TELEMETRY_CHANNELS
from overplot.sim.pilot import Input
from overplot.units import unit_of


def test_the_sets_are_standard_channels_in_their_units() -> None:
    for name in (*PILOT_CONTROLS, *SURFACES):
        assert name in STANDARD_CHANNELS and validate_name(name) is not None
    assert {unit_of(c) for c in PILOT_CONTROLS} == {unit_of("stick_pitch_in")}
    assert {unit_of(c) for c in SURFACES} == {unit_of("elevator_deg")}
    assert SURFACES[: len(PRIMARY_SURFACES)] == PRIMARY_SURFACES


def test_every_flight_control_system_actuates_standard_surfaces_with_aileron_and_rudder() -> None:
    for fcs in FLIGHT_CONTROL_SYSTEMS.values():
        assert set(fcs.actuators) <= set(SURFACES)
        assert set(fcs.actuators) - set(fcs.pitch_surfaces) == {"aileron_deg", "rudder_deg"}
    assert tuple(FLIGHT_CONTROL_SYSTEMS["demo"].actuators) == PRIMARY_SURFACES


def test_the_simulated_aircraft_sends_every_standard_channel_it_has() -> None:
    lacks = set(SURFACES) - set(PRIMARY_SURFACES)
    assert set(TELEMETRY_CHANNELS) == set(STANDARD_CHANNELS) - lacks
    assert set(PILOT_CONTROLS) <= set(TELEMETRY_CHANNELS)


def test_the_pilot_moves_only_the_pilot_controls() -> None:
    with pytest.raises(ValueError, match="stick_pitch_in"):
        Input("doublet", "throttle", 1.0, 0.5, 1.0)
