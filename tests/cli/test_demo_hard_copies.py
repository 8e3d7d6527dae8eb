"""`overplot demo --headless` end to end, and its hard copies read back with pdftotext."""

import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from demo_run import DemoRun, command_env
from overplot_command import overplot as run_overplot


def overplot(*args: str, cwd: Path, env_home: Path) -> subprocess.CompletedProcess[str]:
    return run_overplot(*args, cwd=cwd, env=command_env(env_home), timeout_s=600)


def pdftotext(path: Path) -> str:
    return subprocess.run(
        ["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True
    ).stdout


def pdf_pages(path: Path) -> int:
    info = subprocess.run(["pdfinfo", str(path)], capture_output=True, text=True, check=True).stdout
    return int(next(line.split()[1] for line in info.splitlines() if line.startswith("Pages:")))


@pytest.fixture(scope="module")
def demo(demo_run: DemoRun) -> Path:
    assert (demo_run.home / "cache" / "overplot").is_dir()  # the model bank was built and cached
    return demo_run.out


def recording(demo: Path) -> Path:
    """The run's recording: the one folder named after its session."""
    (folder,) = [p.parent for p in demo.glob("*-DEMO-TP1-600FPS-H10K/log.jsonl")]
    return folder


def metrics_of(demo: Path) -> dict[str, Any]:
    (path,) = demo.glob(f"{recording(demo).name}-metrics.json")
    document: dict[str, Any] = json.loads(path.read_text())
    return document


def test_demo_leaves_recording_metrics_and_a_hard_copy_per_maneuver(demo: Path) -> None:
    metrics = metrics_of(demo)
    assert [m["t_start"] for m in metrics["maneuvers"]] == pytest.approx([5.0, 18.0, 24.5])
    pdfs = sorted(demo.glob(f"{recording(demo).name}-maneuver-*.pdf"))
    assert len(pdfs) == 3
    for pdf in pdfs:
        assert pdf_pages(pdf) == 6  # summary, quick look, 3 of channels, surfaces


def test_the_rap_hard_copy_shows_the_rate_saturation_and_the_nonlinear_trace(demo: Path) -> None:
    text = pdftotext(next(demo.glob("*-maneuver-002.pdf")))
    assert "maneuver 2, 18.00" in text and "DEMO-TP1-600FPS-H10K" in text
    assert "rate_saturation" in text and "elevator_deg" in text and "rate limit 60 deg/s" in text
    for heading in ("Theil", "nonlinear U", "linear U", "Initialization", "q_dps", "nz_g"):
        assert heading in text
    rap = metrics_of(demo)["maneuvers"][1]
    assert (
        rap["sources"]["nonlinear"]["q_dps"]["tic"]
        < 0.05
        < rap["sources"]["linear"]["q_dps"]["tic"]
    )


def test_the_lateral_hard_copy_shows_the_mismatch_of_the_wrong_derivatives(demo: Path) -> None:
    text = pdftotext(next(demo.glob("*-maneuver-003.pdf")))
    assert "divergence" in text and "beta_deg" in text and "p_dps" in text and "r_dps" in text
    sources = metrics_of(demo)["maneuvers"][2]["sources"]
    assert not any(sources["linear"][c]["within_tolerance"] for c in ("beta_deg", "p_dps", "r_dps"))
    # The nonlinear prediction flies the true airframe: it agrees where the wrong model cannot.
    assert all(sources["nonlinear"][c]["within_tolerance"] for c in ("p_dps", "r_dps"))


def test_report_reprints_a_maneuver_from_the_recording(demo: Path, tmp_path: Path) -> None:
    run = overplot(
        "report",
        str(recording(demo)),
        "--maneuver",
        "2",
        "--out",
        "again.pdf",
        cwd=tmp_path,
        env_home=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    text = pdftotext(tmp_path / "again.pdf")
    assert "maneuver 2" in text and "rate_saturation" in text
    missing = overplot(
        "report",
        str(recording(demo)),
        "--maneuver",
        "9",
        "--out",
        "x.pdf",
        cwd=tmp_path,
        env_home=tmp_path,
    )
    assert missing.returncode == 1 and "has no maneuver 9" in missing.stderr


def test_identify_names_the_wrong_derivatives_of_the_demo_card(demo: Path, tmp_path: Path) -> None:
    run = overplot(
        "identify",
        str(recording(demo)),
        "--maneuver",
        "3",
        "--json",
        "--out",
        "updated.json",
        cwd=tmp_path,
        env_home=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    found = json.loads(run.stdout)["parameters"]
    moved = {name for name, p in found.items() if p["moved"]}
    # The card's deliberate errors, and nothing else: fig7 is flown in the phugoid fig6 leaves
    # (off the test point), and identified at the condition flown (issue 15: N_p was flagged).
    assert moved == {"L_beta", "N_beta", "N_r"}
    # The card had them at 0.5, 0.6 and 1.6 times the truth: the estimates undo the scales.
    for name, scale in (("L_beta", 0.5), ("N_beta", 0.6), ("N_r", 1.6)):
        assert found[name]["estimate"] == pytest.approx(found[name]["initial"] / scale, rel=0.1)
    from overplot.lti.card import ModelCard

    updated = ModelCard.load(tmp_path / "updated.json")
    assert updated.axis == "lateral" and "identif" in json.dumps(updated.provenance)


def test_the_hard_copy_carries_the_quick_look(demo: Path) -> None:
    pitch = pdftotext(next(demo.glob("*-maneuver-001.pdf")))
    assert "Quick look: pitch mode" in pitch and "input stick_pitch_in, response q_dps" in pitch
    lateral = pdftotext(next(demo.glob("*-maneuver-003.pdf")))
    assert "Quick look: dutch roll mode" in lateral and "Identification (output error" in lateral
    verdict = lateral.split("derivatives the flight says are wrong:")[1].splitlines()[0]
    wrong = verdict.split(";")[0]  # then the poorly determined, if any
    assert {"L_beta", "N_beta", "N_r"} <= {w.strip() for w in wrong.split(",")}


# -- demo --aircraft x29like: the three pitch effectors on every hard copy -------------------
@pytest.fixture(scope="module")
def x29_demo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    home = tmp_path_factory.mktemp("home-x29")
    out = tmp_path_factory.mktemp("demo-x29")
    run = overplot(
        "demo", "--aircraft", "x29like", "--headless", "--duration", "30", "--out", str(out),
        cwd=out, env_home=home,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    return out


def test_the_x29like_demo_prints_canard_flap_and_strake_with_their_rates(x29_demo: Path) -> None:
    pdfs = sorted(x29_demo.glob("*-X29-TP1-600FPS-H10K-maneuver-*.pdf"))
    assert len(pdfs) == 3  # the doublets, the rap, the lateral maneuvers
    for pdf in pdfs:
        surfaces = pdftotext(pdf).split("Surfaces: measured positions and rates")[1]
        for surface in ("canard_deg", "flap_deg", "strake_deg", "aileron_deg", "rudder_deg"):
            assert surface in surfaces
        assert "elevator_deg" not in surfaces  # the x29like has none
        assert surfaces.count("rate (deg/s)") == 5  # each surface's rate beside its position
    rap = pdftotext(pdfs[1])
    assert "rate_saturation" in rap and "rate limit 15 deg/s" in rap  # the canard's
    assert "canard: the linear model demanded" in rap
