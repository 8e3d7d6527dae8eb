"""No traceback for any number on the command line or in a card (issue 14, item 9): each
command either succeeds or prints one line starting ``overplot:`` and exits non-zero.

The commands run in this process through ``overplot.cli.main`` (what the ``overplot`` script
calls), with ``sys.argv`` set; an exception that escapes ``main`` fails the example, as it
would print a traceback. Numbers are drawn from everything a float option accepts: NaN, the
infinities, the largest and smallest floats, negatives, and the plausible values.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from overplot.cli import main

settings.register_profile(
    "cli-properties",
    max_examples=50 if os.environ.get("CI") == "true" else 15,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
PROFILE = settings.get_profile("cli-properties")

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
NUMBERS = st.one_of(
    ANY_FLOAT,
    st.sampled_from([0.0, -0.0, 1e-300, -1e308, 1e308, 5e-324]),
    st.floats(-1e6, 1e6),
)


def around(low: float, high: float) -> st.SearchStrategy[float]:
    """Any number, or one in a plausible range (so that some examples go all the way)."""
    return st.one_of(NUMBERS, st.floats(low, high))


def number_text(value: float) -> str:
    return repr(value) if math.isfinite(value) else str(value)  # 'nan', 'inf', '-inf'


def run(*args: str, cwd: Path | None = None) -> tuple[int, str]:
    """The exit status and stderr of ``overplot ARGS``."""
    err, out = io.StringIO(), io.StringIO()
    argv, here = sys.argv, Path.cwd()
    sys.argv = ["overplot", *args]
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                main()
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = argv
        os.chdir(here)
    return code, err.getvalue()


def succeeds_or_one_line(code: int, stderr: str) -> None:
    assert "Traceback" not in stderr, stderr
    if code != 0:
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("overplot: "), stderr


CONDITION_FLAGS = st.fixed_dictionaries(
    {"--alt": around(0.0, 40_000.0)},
    optional={
        "--vt": around(300.0, 900.0),
        "--mach": NUMBERS,
        "--xcg": NUMBERS,
        "--weight": NUMBERS,
        "--turn-rate": NUMBERS,
        "--pull-up": NUMBERS,
    },
)


def flags(options: dict[str, float]) -> list[str]:
    return [a for flag, value in options.items() for a in (flag, number_text(value))]


@PROFILE
@given(command=st.sampled_from(["trim", "linearize"]), options=CONDITION_FLAGS)
def test_trim_and_linearize_take_any_condition(command: str, options: dict[str, float]) -> None:
    succeeds_or_one_line(*run(command, "demo", *flags(options)))


@PROFILE
@given(
    flag=st.sampled_from(["--port", "--udp", "--ch10-udp"]),
    port=st.one_of(st.integers(max_value=-1), st.integers(min_value=65536)),
)
def test_serve_refuses_a_port_that_is_not_one(flag: str, port: int) -> None:
    code, stderr = run("serve", flag, str(port))
    assert code != 0
    succeeds_or_one_line(code, stderr)


@PROFILE
@given(port=st.one_of(st.integers(max_value=0), st.integers(min_value=65536)), ch10=st.booleans())
def test_sim_refuses_a_port_that_is_not_one(port: int, ch10: bool) -> None:
    code, stderr = run("sim", "--ch10-udp" if ch10 else "--udp", f"127.0.0.1:{port}", "--fast")
    assert code != 0
    succeeds_or_one_line(code, stderr)


CARD = """[[testpoint]]
name = "TP"
aircraft = "demo"
drive = "stick"
axes = ["longitudinal"]
"""


@pytest.fixture(scope="module")
def short_flight(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with a bank of TP and a second of flight (short.csv) to replay."""
    folder = tmp_path_factory.mktemp("short")
    code, stderr = run("sim", "--script", "pitch-3211", "--out", "run.csv", "--fast", cwd=folder)
    assert code == 0, stderr
    lines = (folder / "run.csv").read_text().splitlines()
    (folder / "short.csv").write_text("\n".join(lines[:41]) + "\n")
    (folder / "cards.toml").write_text(CARD + "vt_fps = 600\nalt_ft = 10000\n")
    code, stderr = run(
        "models", "build", "cards.toml", "--out", "bank", "--workers", "1", cwd=folder
    )
    assert code == 0, stderr
    return folder


@PROFILE
@given(
    init_at=st.one_of(st.none(), NUMBERS),
    speed=st.one_of(st.none(), NUMBERS),
    max_maneuver=st.one_of(st.none(), NUMBERS),
)
def test_replay_takes_any_init_at_speed_and_maneuver_length(
    short_flight: Path, init_at: float | None, speed: float | None, max_maneuver: float | None
) -> None:
    options = []
    if max_maneuver is not None:
        options += ["--max-maneuver-s", number_text(max_maneuver)]
    if init_at is not None:
        options += ["--init-at", number_text(init_at)]
    if speed is not None:
        if speed > 0 and math.isfinite(speed):  # paced: at a billion times real time
            speed = 1e9
        options += ["--speed", number_text(speed)]
    args = ("replay", "short.csv", "--models", "bank", "--testpoint", "TP", *options)
    succeeds_or_one_line(*run(*args, cwd=short_flight))


CARD_FIELDS = st.fixed_dictionaries(
    {"vt_fps": around(300.0, 900.0), "alt_ft": around(0.0, 40_000.0)},
    optional={
        "mach": NUMBERS,
        "xcg": NUMBERS,
        "weight_lb": NUMBERS,
        "turn_rate_radps": NUMBERS,
        "pull_up_radps": NUMBERS,
        "dt_s": st.one_of(NUMBERS, st.just(0.025)),  # the demo's flight computer's
        "tolerances.q_dps.abs": NUMBERS,
        "tolerances.q_dps.rel": NUMBERS,
        "limits.elevator_deg.min": NUMBERS,
        "limits.elevator_deg.max": NUMBERS,
        "limits.elevator_deg.rate_dps": NUMBERS,
    },
)


def toml_number(value: float) -> str:
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def card_text(fields: dict[str, float]) -> str:
    plain = [f"{k} = {toml_number(v)}" for k, v in fields.items() if "." not in k]
    tables: dict[str, list[str]] = {}
    for key, value in fields.items():
        if "." in key:
            table, name = key.rsplit(".", 1)
            tables.setdefault(table, []).append(f"{name} = {toml_number(value)}")
    if "limits.elevator_deg" in tables:  # a limit needs both ends: give the missing one
        entries = tables["limits.elevator_deg"]
        for end, default in (("min", "-25.0"), ("max", "25.0")):
            if not any(e.startswith(f"{end} ") for e in entries):
                entries.append(f"{end} = {default}")
    inline = [
        f"{t.split('.')[0]}.{t.split('.')[1]} = {{ {', '.join(e)} }}" for t, e in tables.items()
    ]
    return CARD + "\n".join(plain + inline) + "\n"


@settings(PROFILE, max_examples=max(5, PROFILE.max_examples // 2))
@given(fields=CARD_FIELDS)
def test_models_build_takes_any_card_numbers(tmp_path: Path, fields: dict[str, float]) -> None:
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    (folder / "cards.toml").write_text(card_text(fields))
    code, stderr = run(
        "models", "build", "cards.toml", "--out", "bank", "--workers", "1", cwd=folder
    )
    succeeds_or_one_line(code, stderr)
