"""Issue 17's "Done when", as a control room would see it, in Debian's chromium, headless: a
real nats-server, one ``overplot engine`` fed by ``overplot sim`` over UDP, two ``overplot
serve --bus`` on two ports, a page on each. Both pages take the frames at 40 Hz and hold the
same samples (times and measured values) over the time they share; the operator's initialize
works from either page's server with the token and from neither without it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from bus_helpers import TOKEN, post, sim, start_display, start_engine, start_nats, status, until
from overplot.bank.bank import ModelBank

MIN_RATE_HZ = 36.0  # 40 sent; a page's own clock over 3 s on a shared 2-core machine
SHARED_MIN_S = 2.0  # the span the two pages must share
MIN_SHARED_FRACTION = 0.95  # of the samples either page holds there, both hold


@pytest.fixture(scope="module")
def room(
    bank: ModelBank, stream: str, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[dict[str, Any]]:
    folder: Path = tmp_path_factory.mktemp("two-pages")
    with contextlib.ExitStack() as stack:
        url, server = start_nats(folder)
        stack.callback(server.stop)
        engine, port = start_engine(bank, url, folder, "--no-reports")  # its stop waits for none
        stack.callback(engine.stop)
        displays = []
        for k in range(2):
            display, address = start_display(url, stream, folder / f"display-{k}.stderr")
            stack.callback(display.stop)
            displays.append(address)
        flying = sim(port, folder / "sim.stderr", script="x29-demo")
        stack.callback(flying.stop)
        for address in displays:
            until(lambda a=address: status(a)["telemetry"]["frames_accepted"] >= 80,
                  timeout_s=60, say="frames at each display")  # fmt: skip
        yield {"displays": displays}


def samples(page: Any) -> dict[str, Any]:
    """The page's store: its time column and its measured columns, by channel name."""
    return dict(
        page.evaluate(
            """() => ({t: overplot.store.t.slice(),
                       names: overplot.store.session.channels.map((c) => c.name),
                       flight: overplot.store.flight.map((column) => column.slice())})"""
        )
    )


def held(store: dict[str, Any], k: int) -> bool:
    """Sample ``k`` of the page's store is a frame, not the break a hole leaves (all nulls)."""
    return any(column[k] is not None for column in store["flight"])


def test_two_pages_on_two_display_servers_show_the_same_frames_at_40_hz(
    room: dict[str, Any], open_page: Any, probe: Any
) -> None:
    errors: list[str] = []
    first, second = room["displays"]
    with open_page(first, errors) as a, open_page(second, errors) as b:
        rates = [probe.frame_rate(a), probe.frame_rate(b)]
        assert min(rates) >= MIN_RATE_HZ, rates
        one, two = samples(a), samples(b)
    assert errors == []
    assert one["names"] == two["names"]
    # A page that falls behind skips frames rather than lag (the server's latest-only queue
    # per viewer; the page breaks its traces over the hole, a sample between): what both hold
    # must be equal, and each holds nearly all of what either does.
    # (the break over a hole is a sample of nulls at the hole's middle, which may be the time of
    # a frame the other page holds: not a sample the page holds)
    lo, hi = max(one["t"][0], two["t"][0]), min(one["t"][-1], two["t"][-1])
    assert hi - lo >= SHARED_MIN_S, (lo, hi)
    at_one = {t: k for k, t in enumerate(one["t"]) if lo <= t <= hi and held(one, k)}
    at_two = {t: k for k, t in enumerate(two["t"]) if lo <= t <= hi and held(two, k)}
    both = sorted(at_one.keys() & at_two.keys())
    either = at_one.keys() | at_two.keys()
    assert len(both) >= MIN_SHARED_FRACTION * len(either), (len(both), len(either))
    for column_one, column_two in zip(one["flight"], two["flight"], strict=True):
        assert [column_one[at_one[t]] for t in both] == [column_two[at_two[t]] for t in both]


def test_the_operator_acts_from_either_page_with_the_token_and_from_neither_without(
    room: dict[str, Any],
) -> None:
    first, second = room["displays"]
    for address in (first, second):
        code, body = post(address, "api/initialize")
        assert code == 403 and "operator token" in body["error"], body
        code, body = post(address, "api/halt", token="not-the-token")
        assert code == 403 and "a wrong operator token" in body["error"], body
    code, body = post(first, "api/initialize", token=TOKEN)
    assert code == 200 and body["initialized"] is True, body
    until(lambda: status(second)["initialized"], timeout_s=10, say="the other display sees it")
    code, body = post(second, "api/halt", token=TOKEN)  # done by the engine: its answer
    assert code == 200 and "halted" in body, body
