"""The x29like's card as ``overplot models build`` makes it from the packaged test points:
a stick-driven pitch model near the paper's 48th order, every state named and accounted for,
predicting the three pitch effectors' positions and rates."""

import json
from importlib import resources
from pathlib import Path

from overplot.bank.bank import ModelBank
from overplot.fcs.demo import X29LIKE_FCS
from overplot_command import overplot

EFFECTORS = ("canard_deg", "flap_deg", "strake_deg")


def test_models_build_gives_the_x29like_cards(tmp_path: Path) -> None:
    cards = resources.files("overplot").joinpath("cards/x29like.toml")
    run = overplot("models", "build", str(cards), "--out", str(tmp_path / "bank"))
    assert run.returncode == 0, run.stderr
    index = json.loads((tmp_path / "bank" / "index.json").read_text())
    pitch = [e for e in index["cards"] if e["axis"] == "longitudinal"]
    assert len(pitch) == 3 and all(e["aircraft"] == "x29like" for e in pitch)
    assert {e["order"] for e in pitch} == {43}  # the paper's X-29A model: 48
    bank = ModelBank(tmp_path / "bank")
    for entry in pitch:
        card = bank.card(entry["testpoint"], "longitudinal")
        assert card.drive == "stick" and card.model.inputs == ("stick_pitch_in",)
        assert card.deadbands == {"stick_pitch_in": X29LIKE_FCS.pitch.stick_deadband_in}
        for surface in EFFECTORS:
            rate = surface.replace("_deg", "_rate_dps")
            assert {surface, rate} <= set(card.model.outputs)
            assert card.trim[rate] == 0.0
            actuator = X29LIKE_FCS.actuators[surface]
            assert card.limits[surface].rate_dps == actuator.rate_limit_dps
        assert card.provenance["states"].startswith("43 states: airframe 4 ")
        assert all(s in card.provenance["states"] for s in card.model.states)
