"""``overplot models build``: test-point cards -> one model card per test point and axis.

For each test point: trim the nonlinear model at its flight condition, linearize it by
numerical differentiation about the trim, keep the axis's states, apply any deliberate model
errors, and discretize by zero-order hold at the card's ``dt_s``. The surface-driven form is
the paper's lateral-directional method (its Eqs. 3-4): the bare airframe driven by measured
surface positions, ``y = H x + F u``.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from overplot import __version__
from overplot.aircraft.derivatives import resolve, scale_derivatives
from overplot.aircraft.model import HasSurfaceLimits
from overplot.aircraft.registry import linearize_aircraft, make_aircraft, trim_aircraft
from overplot.bank.testpoints import TestPoint
from overplot.bank.tolerances import DEFAULT_TOLERANCES
from overplot.errors import CardError, OverplotError
from overplot.fcs.demo import flight_control_system
from overplot.fcs.description import FlightControlSystem
from overplot.fcs.laws import surface_rate
from overplot.fcs.linear import augmented_pitch_model, state_sources, stick_driven_outputs
from overplot.lti.card import ModelCard, SurfaceLimits
from overplot.lti.discretize import zoh
from overplot.lti.statespace import StateSpace
from overplot.paths import inside, write_file

INDEX_FORMAT = "overplot-model-bank"
INDEX_VERSION = 1


@dataclass(frozen=True)
class AxisModel:
    """Which states, surfaces and channels make one axis's surface-driven model."""

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


SURFACE_DRIVEN: dict[str, AxisModel] = {
    # The rigid-body short period and phugoid, driven by the elevator (fourth order); in the
    # stick-driven model, by the flight-control system's pitch effectors.
    "longitudinal": AxisModel(
        states=("vt_fps", "alpha_rad", "theta_rad", "q_radps"),
        inputs=("elevator_deg",),
        outputs=("alpha_deg", "q_dps", "theta_deg", "nz_g", "vt_fps"),
    ),
    # Dutch roll, roll and spiral modes, driven by aileron and rudder (fourth order).
    "lateral": AxisModel(
        states=("beta_rad", "phi_rad", "p_radps", "r_radps"),
        inputs=("aileron_deg", "rudder_deg"),
        outputs=("beta_deg", "p_dps", "r_dps", "phi_deg", "ny_g"),
    ),
}


def card_file_name(testpoint: str, axis: str) -> str:
    return f"{testpoint}.{axis}.json"


def build_testpoint(point: TestPoint) -> list[ModelCard]:
    """The model cards of one test point, one per axis. Errors name the test point."""
    try:
        return _build(point)
    except OverplotError as exc:
        raise type(exc)(f"test point {point.name!r}: {exc}") from None


@dataclass(frozen=True)
class _AxisBuild:
    """One axis's discrete model and what the way it is driven adds to its card."""

    model: StateSpace
    drive: str
    trim: dict[str, float]
    deadbands: dict[str, float]
    limits: dict[str, SurfaceLimits]


def _stick_driven(airframe: StateSpace, fcs: FlightControlSystem) -> _AxisBuild:
    """The paper's pitch method: the airframe augmented with the flight-control system,
    driven by the pilot's stick through the deadband (which the engine applies)."""
    return _AxisBuild(
        model=augmented_pitch_model(airframe, fcs),
        drive="stick",
        trim={"stick_pitch_in": 0.0, **{surface_rate(s): 0.0 for s in fcs.pitch_surfaces}},
        deadbands={"stick_pitch_in": fcs.pitch.stick_deadband_in},
        limits={
            surface: SurfaceLimits(min=a.min_deg, max=a.max_deg, rate_dps=a.rate_limit_dps)
            for surface, a in fcs.actuators.items()
        },
    )


def _build(point: TestPoint) -> list[ModelCard]:
    fcs = _flight_control(point) if point.drive == "stick" else None
    condition = point.condition
    aircraft = make_aircraft(point.aircraft, xcg=condition.xcg, weight_lb=condition.weight_lb)
    trim_point = trim_aircraft(aircraft, condition)
    full = linearize_aircraft(aircraft, trim_point)
    _check_fields(point, full.states, full.inputs, fcs)

    tolerances = {**DEFAULT_TOLERANCES, **point.tolerances}
    cards = []
    for axis in point.axes:
        form = SURFACE_DRIVEN[axis]
        stick_driven = fcs is not None and axis == "longitudinal"
        inputs = fcs.pitch_surfaces if fcs is not None and stick_driven else form.inputs
        airframe = full.reduce_states(form.states).select(inputs=inputs, outputs=form.outputs)
        errors = {k: v for k, v in point.model_errors.items() if resolve(k)[0] in form.states}
        airframe = scale_derivatives(airframe, errors)
        if fcs is not None and stick_driven:
            built = _stick_driven(airframe, fcs)
        else:
            built = _AxisBuild(zoh(airframe, point.dt_s), "surfaces", {}, {}, {})
        model = built.model
        if point.outputs is not None:
            model = model.select(outputs=[o for o in model.outputs if o in point.outputs])
        trim = {**trim_point.controls, **trim_point.outputs, **built.trim}
        own = aircraft.limits if isinstance(aircraft, HasSurfaceLimits) else {}
        limits = {**own, **point.limits, **built.limits}
        cards.append(
            ModelCard(
                testpoint=point.name,
                condition=_condition(point, trim_point.outputs),
                axis=axis,
                drive=built.drive,
                model=model,
                trim={name: float(trim[name]) for name in (*model.inputs, *model.outputs)},
                deadbands=built.deadbands,
                limits={k: v for k, v in limits.items() if k in (*model.inputs, *model.outputs)},
                tolerances={ch: tolerances[ch] for ch in model.outputs if ch in tolerances},
                provenance={
                    "aircraft": point.aircraft,
                    "method": "trim, central-difference linearization, ZOH"
                    + (f", augmented with {fcs.name}" if built.drive == "stick" and fcs else ""),
                    "model_errors": json.dumps(point.model_errors, sort_keys=True),
                    "fcs": fcs.name if built.drive == "stick" and fcs else "none (surfaces)",
                    "states": state_sources(model),
                    "tool_version": f"overplot {__version__}",
                },
            )
        )
    return cards


def _flight_control(point: TestPoint) -> FlightControlSystem:
    try:
        fcs = flight_control_system(point.aircraft)
    except KeyError:
        raise CardError(
            f"field 'drive': 'stick' needs the aircraft's flight-control system, and "
            f"{point.aircraft!r} has none in overplot (use drive = 'surfaces')"
        ) from None
    if fcs.dt_s != point.dt_s:
        raise CardError(
            f"field 'dt_s': the flight computer of {point.aircraft!r} runs at {fcs.dt_s} s, "
            f"got {point.dt_s}"
        )
    return fcs


def _check_fields(
    point: TestPoint,
    states: Sequence[str],
    inputs: Sequence[str],
    fcs: FlightControlSystem | None,
) -> None:
    modelled = {o for axis in point.axes for o in SURFACE_DRIVEN[axis].outputs}
    if fcs is not None:
        modelled |= set(stick_driven_outputs(fcs))
    for channel in point.outputs or ():
        if channel not in modelled:
            raise CardError(
                f"field 'outputs': {channel!r} is not an output of the axes {list(point.axes)} "
                f"(they give {sorted(modelled)})"
            )
    kept = {s for axis in point.axes for s in SURFACE_DRIVEN[axis].states}
    for name in point.model_errors:
        row, col = resolve(name)
        if row not in states or (col not in states and col not in inputs):
            raise CardError(f"field 'model_errors.{name}': the aircraft has no such derivative")
        if row not in kept:
            raise CardError(
                f"field 'model_errors.{name}': the {' and '.join(point.axes)} model has no "
                f"{row!r} equation"
            )


def _condition(point: TestPoint, outputs: dict[str, float]) -> dict[str, float]:
    condition = {
        "vt_fps": outputs["vt_fps"],
        "mach": outputs["mach"],
        "alt_ft": point.condition.alt_ft,
    }
    if point.condition.xcg is not None:
        condition["xcg"] = point.condition.xcg
    if point.condition.weight_lb is not None:
        condition["weight_lb"] = point.condition.weight_lb
    return condition


def build_bank(
    points: Sequence[TestPoint],
    out_dir: str | Path,
    *,
    workers: int = 2,
    on_done: Callable[[str], None] | None = None,
) -> Path:
    """Build every test point (in parallel processes) and write the cards and ``index.json``.

    Returns the index path. The first failing test point raises, named; cards of the test
    points that did build are written all the same, and the index keeps every entry the bank
    had that this build did not replace (a failed test point keeps its old card), so nothing
    done, now or before, is lost. Card files are named by the test point (a plain name,
    ``testpoints``), always inside ``out_dir``.
    """
    out = Path(out_dir)
    built: dict[str, list[ModelCard]] = {}
    failure: OverplotError | None = None
    with ProcessPoolExecutor(max_workers=max(1, min(workers, len(points)))) as pool:
        futures = {pool.submit(build_testpoint, p): p.name for p in points}
        for future in as_completed(futures):
            name = futures[future]
            try:
                built[name] = future.result()
            except OverplotError as exc:
                failure = failure or exc
            if on_done:
                on_done(name)
    if failure and not built and not out.exists():
        raise failure  # nothing built: no bank folder made for nothing
    out.mkdir(parents=True, exist_ok=True)
    entries: list[dict[str, Any]] = []
    for point in points:  # the card's order, whatever order the workers finished in
        for card in built.get(point.name, []):
            file_name = card_file_name(card.testpoint, card.axis)
            card.save(inside(out, file_name))
            entries.append({
                "testpoint": card.testpoint, "axis": card.axis, "file": file_name,
                "aircraft": point.aircraft, "drive": card.drive,
                "condition": card.condition, "order": card.model.order,
            })  # fmt: skip
    index = out / "index.json"
    if failure:
        entries = _merged(_old_entries(index), entries, out)
    document = {"format": INDEX_FORMAT, "version": INDEX_VERSION, "cards": entries}
    text = json.dumps(document, indent=1) + "\n"
    write_file(index, lambda partial: partial.write_text(text, encoding="utf-8"), replace=True)
    if failure:
        raise failure
    return index


def _old_entries(index: Path) -> list[dict[str, Any]]:
    """The entries of the index already there (none when there is none or it is not one)."""
    try:
        old = json.loads(index.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    if not isinstance(old, dict) or (old.get("format"), old.get("version")) != (
        INDEX_FORMAT,
        INDEX_VERSION,
    ):
        return []
    cards = old.get("cards")
    return [e for e in cards if isinstance(e, dict)] if isinstance(cards, list) else []


def _merged(
    old: list[dict[str, Any]], new: list[dict[str, Any]], out: Path
) -> list[dict[str, Any]]:
    """The old index's entries in their order, each replaced by the new one of its test point
    and axis, then the new ones it did not have; an old entry whose card file is gone is left
    out."""
    fresh = {(e["testpoint"], e["axis"]): e for e in new}
    merged: list[dict[str, Any]] = []
    for entry in old:
        key = (entry.get("testpoint"), entry.get("axis"))
        if key in fresh:
            merged.append(fresh.pop(key))
        elif isinstance(entry.get("file"), str) and (out / entry["file"]).is_file():
            merged.append(entry)
    return merged + list(fresh.values())
