"""The command line as a user runs it: a subprocess, JSON on stdout, one line on stderr."""

import json
from pathlib import Path

import numpy as np
import pytest

from overplot_command import overplot


def test_trim_json_gives_the_textbook_trim() -> None:
    run = overplot("trim", "f16", "--vt", "502", "--alt", "0", "--xcg", "0.35", "--json")
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert set(result) == {"aircraft", "condition", "state", "controls", "outputs", "residual"}
    # Stevens, Lewis & Johnson, Table 3.6-3, xcg = 0.35: throttle 0.1385, elevator -0.7588 deg,
    # alpha = theta = 0.03691 rad.
    assert result["controls"]["throttle"] == pytest.approx(0.1385, abs=5e-5)
    assert result["controls"]["elevator_deg"] == pytest.approx(-0.7588, abs=5e-5)
    assert result["state"]["alpha_rad"] == pytest.approx(0.03691, abs=5e-6)
    assert result["state"]["theta_rad"] == pytest.approx(0.03691, abs=5e-6)
    assert result["residual"] < 1e-6
    assert result["condition"] == {"alt_ft": 0.0, "vt_fps": 502.0, "xcg": 0.35,
                                   "turn_rate_radps": 0.0, "pull_up_radps": 0.0}  # fmt: skip


def test_linearize_json_has_the_textbook_short_period() -> None:
    run = overplot(
        "linearize", "f16", "--vt", "502", "--alt", "0", "--xcg", "0.3",
        "--states", "vt_fps,alpha_rad,theta_rad,q_radps", "--inputs", "elevator_deg",
        "--outputs", "alpha_deg,q_dps,nz_g", "--json",
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result["states"] == ["vt_fps", "alpha_rad", "theta_rad", "q_radps"]
    assert np.array(result["A"]).shape == (4, 4) and np.array(result["D"]).shape == (3, 1)
    poles = np.linalg.eigvals(np.array(result["A"]))
    short_period = poles[np.argmax(np.abs(poles.imag))]
    # Stevens, Lewis & Johnson (xcg 0.30, 502 ft/s, sea level): short period -1.2039 +- 1.4922j.
    assert short_period.real == pytest.approx(-1.2039, abs=5e-5)
    assert abs(short_period.imag) == pytest.approx(1.4922, abs=5e-5)
    assert result["trim"]["aircraft"] == "f16"


def test_readable_trim_table() -> None:
    run = overplot("trim", "f16", "--mach", "0.6", "--alt", "20000")
    assert run.returncode == 0, run.stderr
    assert "elevator_deg" in run.stdout and "residual" in run.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("trim", "f16", "--vt", "100", "--alt", "0"), "residual"),
        (("trim", "f16", "--alt", "0"), "give exactly one of --vt FPS and --mach M"),
        (("trim", "x29", "--vt", "500", "--alt", "0"), "unknown aircraft 'x29'"),
        (("trim", "jsbsim:nosuchplane", "--vt", "500", "--alt", "0"), "nosuchplane"),
        (("models", "build", "missing.toml", "--out", "bank"), "missing.toml"),
    ],
)
def test_errors_are_one_line_on_stderr_and_a_nonzero_exit(
    args: tuple[str, ...], message: str, tmp_path: Path
) -> None:
    run = overplot(*args, cwd=tmp_path)
    assert run.returncode == 1
    assert message in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert "Traceback" not in run.stderr


def test_models_build_writes_cards_and_index(tmp_path: Path) -> None:
    cards = tmp_path / "cards.toml"
    cards.write_text('[[testpoint]]\nname = "TP1"\naircraft = "f16"\nvt_fps = 502\nalt_ft = 0\n')
    run = overplot("models", "build", str(cards), "--out", str(tmp_path / "bank"))
    assert run.returncode == 0, run.stderr
    index = json.loads((tmp_path / "bank" / "index.json").read_text())
    assert [(c["testpoint"], c["axis"]) for c in index["cards"]] == [
        ("TP1", "longitudinal"),
        ("TP1", "lateral"),
    ]
    assert (tmp_path / "bank" / "TP1.lateral.json").exists()


def test_bad_card_is_refused_naming_the_field(tmp_path: Path) -> None:
    cards = tmp_path / "cards.toml"
    cards.write_text('[[testpoint]]\nname = "TP1"\naircraft = "f16"\nvt_fps = "fast"\nalt_ft = 0\n')
    run = overplot("models", "build", str(cards), "--out", str(tmp_path / "bank"))
    assert run.returncode == 1
    assert "testpoint 'TP1' field 'vt_fps': expected a finite number, got 'fast'" in run.stderr


def test_help_explains_every_flag_with_its_unit() -> None:
    run = overplot("trim", "--help")
    assert run.returncode == 0
    for text in ("ft/s", "Altitude, ft", "rad/s", "lb", "--json"):
        assert text in run.stdout
