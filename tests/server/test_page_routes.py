"""What the page reads from the server besides the session, over loopback: the palette as CSS
(``/palette.css``, from ``overplot.palette``) and the channel description (``/api/channels``,
from ``channels``, ``units`` and the display's default scales). The page's use of both (the
traces' pixels, the name rule) is checked in a browser by test_server_browser.py."""

from __future__ import annotations

import re
import urllib.request
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from overplot import palette
from overplot.channels import STANDARD_CHANNELS
from overplot.units import DIMENSIONLESS, UNITS, unit_of

# Okabe and Ito, "Color Universal Design" (2008): the eight colours of their set.
OKABE_ITO = {
    "#000000", "#e69f00", "#56b4e9", "#009e73", "#f0e442", "#0072b2", "#d55e00", "#cc79a7",
}  # fmt: skip
PROPERTY = re.compile(r"^\s*(--[\w-]+):\s*([^;]+);\s*$", re.MULTILINE)
RGBA = re.compile(r"^rgba\((\d+), (\d+), (\d+), ([\d.]+)\)$")


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        yield server


def fetch(running: Any, path: str) -> tuple[str, str]:
    with urllib.request.urlopen(running.url + path.lstrip("/"), timeout=5) as answer:
        return answer.headers["content-type"], answer.read().decode()


def channels_of(colour: str) -> tuple[int, int, int]:
    r, g, b = (int(colour[i : i + 2], 16) for i in (1, 3, 5))
    return r, g, b


def test_the_palette_is_okabe_ito_or_grey() -> None:
    for name, swatch in [*palette.TRACES.items(), *palette.EVENTS.items()]:
        r, g, b = channels_of(swatch.colour)
        assert swatch.colour in OKABE_ITO or r == g == b, name
        assert 0 < swatch.fill_alpha < 1, name
    assert palette.TRACE_COLOURS["linear"] == "#0072b2"  # docs/display.md names these two
    assert palette.TRACE_COLOURS["nonlinear"] == "#e69f00"


def test_the_served_css_has_the_palettes_colours(running: Any) -> None:
    content_type, css = fetch(running, "/palette.css")
    assert content_type.startswith("text/css")
    properties = dict(PROPERTY.findall(css))
    swatches = {f"--{k}": s for k, s in palette.TRACES.items()}
    swatches |= {f"--ev-{k}": s for k, s in palette.EVENTS.items()}
    assert properties.pop("--marker") == palette.MARKER_COLOUR  # a marker's line, no swatch
    assert len(properties) == 3 * len(swatches)
    for prefix, swatch in swatches.items():
        assert properties[prefix] == swatch.colour
        assert properties[f"{prefix}-text"] == swatch.text
        fill = RGBA.match(properties[f"{prefix}-fill"])
        assert fill is not None, properties[f"{prefix}-fill"]
        assert tuple(int(v) for v in fill.groups()[:3]) == channels_of(swatch.colour)
        assert float(fill[4]) == swatch.fill_alpha


def test_the_page_links_the_palette_before_its_own_styles(running: Any) -> None:
    _, html = fetch(running, "/")
    assert 0 < html.index('href="/palette.css"') < html.index('href="/static/display.css"')


def test_the_channel_description_is_the_units_and_the_standard_channels(running: Any) -> None:
    content_type, _ = fetch(running, "/api/channels")
    assert content_type.startswith("application/json")
    code, described = running.get("/api/channels")
    assert code == 200
    assert set(described["dimensionless"]) == DIMENSIONLESS
    assert {u["suffix"]: u["label"] for u in described["units"]} == {
        s: u.label for s, u in UNITS.items()
    }
    assert [c["name"] for c in described["standard"]] == list(STANDARD_CHANNELS)
    for channel in described["standard"]:
        unit = unit_of(channel["name"])
        assert channel["unit"] == (None if unit is None else unit.suffix)
        assert channel["label"] == ("" if unit is None else unit.label)
        assert channel["fixed_half_range"] > 0
    assert all(u["floor_half_range"] > 0 for u in described["units"])
    assert described["floor_half_range_default"] > 0
    assert described["fixed_half_range_default"] > 0
    rule = re.compile(described["name_pattern"])
    assert all(rule.match(name) for name in STANDARD_CHANNELS)
    assert not any(rule.match(name) for name in ("Q_dps", "q__dps", "_q", "q-dps", "1q_dps"))
