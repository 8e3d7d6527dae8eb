"""The demo aircraft's model cards, built once for the whole test session: every folder that
needs them (analysis, compare, fcs, sim, server) takes them from here.

``demo_points`` are the test points of the card file the package ships (``cards/demo.toml``);
``demo_bank`` is a model bank of the two the display tests fly (built once, into a session
temporary folder); ``demo_cards`` are DEMO-TP1's cards read from that bank, its lateral
derivatives deliberately wrong as the card file says; ``demo_cards_true`` are DEMO-TP1's
cards built without those errors (the airframe the simulator flies).
"""

from dataclasses import replace
from importlib import resources

import pytest

from overplot.bank.bank import ModelBank
from overplot.bank.build import build_bank, build_testpoint
from overplot.bank.testpoints import TestPoint, parse_cards
from overplot.lti.card import ModelCard

DEMO_TP1 = "DEMO-TP1-600FPS-H10K"
DEMO_TP2 = "DEMO-TP2-500FPS-H05K"


@pytest.fixture(scope="session")
def demo_points() -> dict[str, TestPoint]:
    """The demo card file's test points, by name."""
    text = resources.files("overplot").joinpath("cards/demo.toml").read_text(encoding="utf-8")
    return {p.name: p for p in parse_cards(text, source="demo.toml")}


@pytest.fixture(scope="session")
def demo_bank(
    demo_points: dict[str, TestPoint], tmp_path_factory: pytest.TempPathFactory
) -> ModelBank:
    """A model bank of DEMO-TP1 and DEMO-TP2 (the test points the display tests switch)."""
    folder = tmp_path_factory.mktemp("demo-bank")
    build_bank([demo_points[DEMO_TP1], demo_points[DEMO_TP2]], folder, workers=1)
    return ModelBank(folder)


@pytest.fixture(scope="session")
def demo_cards(demo_bank: ModelBank) -> dict[str, ModelCard]:
    """DEMO-TP1's cards by axis: the pitch model stick-driven, the lateral one wrong
    (L_beta x0.5, N_beta x0.6, N_r x1.6)."""
    return demo_bank.cards(DEMO_TP1)


@pytest.fixture(scope="session")
def demo_cards_true(demo_points: dict[str, TestPoint]) -> dict[str, ModelCard]:
    """DEMO-TP1's cards by axis without its deliberate model errors."""
    point = replace(demo_points[DEMO_TP1], model_errors={})
    return {card.axis: card for card in build_testpoint(point)}
