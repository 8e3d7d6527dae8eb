"""The package's test points the benchmarks run: the demo's (its stick-driven pitch model of
21 states) and the x29like's (canard, flaperon and strake flap: 43 states), built as
``overplot models build`` builds them."""

from __future__ import annotations

from importlib import resources

from overplot.bank.build import build_testpoint
from overplot.bank.testpoints import parse_cards
from overplot.lti.card import ModelCard

DEMO = ("cards/demo.toml", "DEMO-TP1-600FPS-H10K")
X29LIKE = ("cards/x29like.toml", "X29-TP1-600FPS-H10K")


def testpoint_cards(card_file: str, testpoint: str) -> dict[str, ModelCard]:
    """The cards of ``testpoint`` in the package's ``card_file``, by axis."""
    text = resources.files("overplot").joinpath(card_file).read_text(encoding="utf-8")
    (point,) = [p for p in parse_cards(text, source=card_file) if p.name == testpoint]
    return {card.axis: card for card in build_testpoint(point)}
