"""The truth of JSBSim's actuators: the limits read from the f16's FCS XML are the ones written
there, and the intervals ``sim.run.fly`` records are those an independent reading of JSBSim's
own actuator trace, step by step at 120 Hz, finds."""

from __future__ import annotations

import itertools
import math
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import jsbsim
import pytest

from overplot.aircraft.jsbsim.actuators import actuator_limits
from overplot.aircraft.jsbsim.flight import JSBSimFlight
from overplot.aircraft.model import FlightCondition
from overplot.sim import run
from overplot.sim.pilot import Input, Script

F16_XML = Path(jsbsim.get_default_root_dir()) / "aircraft" / "f16" / "f16.xml"
CARDS = Path(__file__).parents[2] / "examples" / "jsbsim-f16" / "cards.toml"
CONDITION = FlightCondition(alt_ft=15000.0, vt_fps=600.0)
RAP = Script("rap", "a nose-down rap", 6.0, (Input("rap", "stick_pitch_in", 2.0, -3.0, 0.15),))
DOUBLET = Script("doublet", "a small pitch doublet", 6.0,
                 (Input("doublet", "stick_pitch_in", 2.0, 0.2, 0.5),))  # fmt: skip
LATERAL = Script("lateral", "a lateral doublet", 8.0,
                 (Input("doublet", "stick_roll_in", 2.0, 0.6, 1.0),))  # fmt: skip


def _component(tag: str, name: str) -> ET.Element:
    found = [c for c in ET.parse(F16_XML).getroot().iter(tag) if c.get("name") == name]
    assert len(found) == 1, (tag, name)
    return found[0]


def _traverse(name: str) -> tuple[float, float, float]:
    """(first position, last position, time between) of a two-setting kinematic."""
    settings = _component("kinematic", name).findall("traverse/setting")
    assert len(settings) == 2
    (p0, _), (p1, t1) = [[float(s.findtext(k, "")) for k in ("position", "time")] for s in settings]
    return p0, p1, t1


def _range_rad(name: str) -> float:
    scale = _component("aerosurface_scale", name).find("range")
    assert scale is not None
    lo, hi = float(scale.findtext("min", "")), float(scale.findtext("max", ""))
    assert lo == -hi  # symmetric
    return hi


def test_the_limits_are_those_written_in_the_f16s_fcs() -> None:
    # f16.xml (jsbsim 1.3.3) lines 629-651: the elevator's kinematic, -1 to 1 in 0.3 s, then
    # scaled to +/-0.436 rad; 738-760 the rudder's, 0.4 s and 0.524 rad; 390-406 the aileron
    # the roll command clipped to +/-1, scaled to 0.375 rad, with no rate limit.
    assert _traverse("fcs/elevator-position-normalized") == (-1.0, 1.0, 0.3)
    assert _traverse("fcs/rudder-position") == (-1.0, 1.0, 0.4)
    assert _range_rad("fcs/elevator-position") == 0.436
    assert _range_rad("fcs/rudder-control") == 0.524
    assert _range_rad("fcs/aileron-control") == 0.375
    clip = _component("summer", "fcs/roll-rate-command").find("clipto")
    assert clip is not None and (clip.findtext("min"), clip.findtext("max")) == ("-1", "1")

    limits = actuator_limits("f16")
    for surface, kinematic, scale in (
        ("elevator_deg", "fcs/elevator-position-normalized", "fcs/elevator-position"),
        ("rudder_deg", "fcs/rudder-position", "fcs/rudder-control"),
    ):
        p0, p1, t1 = _traverse(kinematic)
        travel_deg = math.degrees(_range_rad(scale))
        assert limits[surface].max == pytest.approx(travel_deg, rel=1e-12)
        assert limits[surface].min == pytest.approx(-travel_deg, rel=1e-12)
        assert limits[surface].rate_dps == pytest.approx((p1 - p0) / t1 * travel_deg, rel=1e-12)
    aileron = math.degrees(0.375)  # symmetric: overplot's sign flip leaves the travel alone
    assert (limits["aileron_deg"].min, limits["aileron_deg"].max) == pytest.approx(
        (-aileron, aileron)
    )
    assert limits["aileron_deg"].rate_dps is None
    assert limits["elevator_deg"].rate_dps == pytest.approx(166.54, abs=0.01)  # issue 16: 166


def test_the_example_card_carries_the_xmls_limits() -> None:
    card = tomllib.loads(CARDS.read_text())["testpoint"][0]
    for surface, limit in actuator_limits("f16").items():
        written = card["limits"][surface]
        assert written["min"] == pytest.approx(limit.min, abs=1e-3)
        assert written["max"] == pytest.approx(limit.max, abs=1e-3)
        assert written.get("rate_dps") == pytest.approx(limit.rate_dps, abs=1e-2)


class _Tap:
    """An FGFDMExec that, after each of its own steps, writes down the normalized positions of
    the f16's surface kinematics and JSBSim's own clock."""

    PROPS = ("fcs/elevator-pos-norm", "fcs/rudder-pos-norm", "fcs/roll-rate-command")

    def __init__(self, fdm: jsbsim.FGFDMExec) -> None:
        self.fdm = fdm
        self.trace: list[tuple[float, ...]] = [self._now()]

    def _now(self) -> tuple[float, ...]:
        return (self.fdm.get_sim_time(), *(self.fdm[p] for p in self.PROPS))

    def run(self) -> bool:
        ok = bool(self.fdm.run())
        self.trace.append(self._now())
        return ok

    def __getitem__(self, key: str) -> Any:
        return self.fdm[key]

    def __setitem__(self, key: str, value: float) -> None:
        self.fdm[key] = value


def _flown(plan: Script, monkeypatch: pytest.MonkeyPatch) -> tuple[dict[str, Any], list[Any]]:
    taps: list[_Tap] = []

    class Tapped(JSBSimFlight):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            taps.append(_Tap(self.fdm))
            self.fdm = taps[-1]  # type: ignore[assignment]

    monkeypatch.setattr(run, "JSBSimFlight", Tapped)
    flight = run.fly(plan, aircraft="jsbsim:f16", condition=CONDITION, rate_hz=40.0)
    return flight.truth, taps[0].trace


def _at_rate(trace: list[tuple[float, ...]], column: int, rate_per_s: float) -> list[list[float]]:
    """The intervals (step start to step end, contiguous steps joined) in which the traced
    position moved by rate x step, to 1e-9."""
    spans: list[list[float]] = []
    for (t0, *before), (t1, *after) in itertools.pairwise(trace):
        moved = abs(after[column] - before[column])
        if math.isclose(moved, rate_per_s * (t1 - t0), rel_tol=1e-9):
            if spans and math.isclose(spans[-1][1], t0, abs_tol=1e-9):
                spans[-1][1] = t1
            else:
                spans.append([t0, t1])
    return spans


def _truth(truth: dict[str, Any], surface: str, kind: str) -> list[list[float]]:
    return [
        [s["t_start"], s["t_end"]]
        for s in truth["limits"]
        if (s["surface"], s["kind"]) == (surface, kind)
    ]


def test_the_raps_intervals_are_jsbsims_own_trace_at_its_step(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    truth, trace = _flown(RAP, monkeypatch)
    assert trace[1][0] - trace[0][0] == pytest.approx(1 / 120)  # JSBSim's own step
    p0, p1, t1 = _traverse("fcs/elevator-position-normalized")
    expected = _at_rate(trace, 0, (p1 - p0) / t1)
    assert len(expected) == 2  # the two bursts
    recorded = _truth(truth, "elevator_deg", "rate")
    assert len(recorded) == 2
    for got, want in zip(recorded, expected, strict=True):
        assert got == pytest.approx(want, abs=1e-9)
    # 75 and 92 ms: 9 and 11 steps of 1/120 s, from the rap's start at 2 s
    durations = [round((b - a) * 120) for a, b in expected]
    assert durations == [9, 11]
    assert expected[0][0] == pytest.approx(RAP.inputs[0].start_s)
    # no travel limit reached: the normalized elevator stays inside -1..1
    assert max(abs(row[1]) for row in trace) < 1.0
    assert _truth(truth, "elevator_deg", "position") == []
    assert {s["surface"] for s in truth["limits"]} == {"elevator_deg"}
    assert truth["actuator_limits"]["elevator_deg"]["rate_dps"] == pytest.approx(
        (p1 - p0) / t1 * math.degrees(_range_rad("fcs/elevator-position"))
    )


@pytest.mark.parametrize("plan", [DOUBLET, LATERAL], ids=lambda p: p.name)
def test_small_maneuvers_reach_no_limit(plan: Script, monkeypatch: pytest.MonkeyPatch) -> None:
    truth, trace = _flown(plan, monkeypatch)
    for column, kinematic in ((0, "fcs/elevator-position-normalized"), (1, "fcs/rudder-position")):
        p0, p1, t1 = _traverse(kinematic)
        assert _at_rate(trace, column, (p1 - p0) / t1) == []
    assert all(abs(value) < 1.0 for row in trace for value in row[1:])  # no stop reached
    assert truth["limits"] == []
