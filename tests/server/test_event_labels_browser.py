"""The page's event labels in a real browser: a demand past a limit (issue 16) is labelled on
its surface's panel with its own words, in its own colour; a kind the page does not know is
still labelled as a dropout."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import pytest
from playwright.sync_api import Browser

from overplot import palette

DETAIL = "elevator: the linear model demanded 96 deg/s, the actuator gave 60"

# A panel of the page's own modules for a made-up elevator channel with two events, its
# canvas text calls recorded with the colour each was written in.
LABELS = """async ([detail]) => {
  const { Panel } = await import('/static/js/panel.js');
  const { Store } = await import('/static/js/store.js');
  const { Palette } = await import('/static/js/palette.js');
  const { ChannelCatalog } = await import('/static/js/channels.js');
  const palette = new Palette(document.documentElement);
  const catalog = new ChannelCatalog(await (await fetch('/api/channels')).json());
  const box = document.createElement('div');
  box.style.cssText = 'position: fixed; left: 0; top: 0; width: 900px; height: 300px; display: grid; background: #fff; z-index: 9';
  document.body.appendChild(box);
  const store = new Store();
  store.setSession({
    epoch: 'labels', initialized: true, sources: [], trim: {},
    channels: [{ name: 'elevator_deg', title: 'elevator', unit: 'deg', predicted: [], tolerance: null }],
  });
  const panel = new Panel(98, box, { palette, catalog, onChannel: () => {}, onFixed: () => {} });
  panel.configure(store, 'elevator_deg');
  for (let k = 0; k < 400; k++) store.add({ t: k * 0.025, src: 0, m: 1, flight: [Math.sin(k / 40)], w: [null], pred: {} });
  store.events = [
    { kind: 'demanded_rate', channel: 'elevator_deg', t_start: 6.0, t_end: 6.3, detail },
    { kind: 'made_up_kind', channel: 'elevator_deg', t_start: 2.0, t_end: 2.5, detail: 'x' },
  ];
  const written = [];
  const fillText = CanvasRenderingContext2D.prototype.fillText;
  CanvasRenderingContext2D.prototype.fillText = function (text, ...rest) {
    written.push([String(text), this.fillStyle]);
    return fillText.call(this, text, ...rest);
  };
  panel.update({ window_s: 20, scale: 'fixed', fixed: { elevator_deg: 2 } });
  await new Promise((done) => requestAnimationFrame(() => setTimeout(done, 0)));
  CanvasRenderingContext2D.prototype.fillText = fillText;
  box.remove();
  return written;
}"""


@pytest.fixture(scope="module")
def running(start_display: Callable[..., Any]) -> Iterator[Any]:
    with start_display() as server:
        yield server


def test_a_demand_is_labelled_with_its_words_in_its_colour(
    browser: Browser, running: Any, probe: Any
) -> None:
    context = browser.new_context(viewport={"width": 1200, "height": 800})
    errors: list[str] = []
    try:
        page = context.new_page()
        page.on("pageerror", lambda err: errors.append(str(err)))
        probe.goto(page, running.url)
        page.wait_for_function("() => window.overplot && overplot.stats.draws > 0")
        written = dict(page.evaluate(LABELS, [DETAIL]))
    finally:
        context.close()
    assert errors == []
    assert written[DETAIL] == palette.EVENTS["demanded_rate"].text
    assert written["dropout"] == palette.EVENTS["dropout"].text  # the unknown kind
