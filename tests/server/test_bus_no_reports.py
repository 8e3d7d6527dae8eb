"""``--no-reports`` (issue 17): ``overplot serve`` and ``overplot engine`` take the one option
of ``cli/live.py`` and print no hard copy: a maneuver flown and halted leaves no PDF,
``GET /api/reports`` lists none and says ``printing: false`` (the page's reports list says
the server prints none), and a bus-fed display says what its engine's status tells.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner
from websockets.sync.client import connect

from overplot.bank.bank import ModelBank
from overplot.cli.app import app
from overplot.server import bus_engine, run
from overplot.server.bus_display import BusFollower
from overplot.server.fanout import Broadcaster


def test_a_serve_with_no_reports_writes_no_pdf_and_says_so(
    start_display: Callable[..., Any], wait: Callable[..., None]
) -> None:
    with start_display(hard_copies=False) as running:
        (running.report_dir / "older.pdf").write_bytes(b"%PDF-1.4 an earlier run's")
        running.fly_doublets()
        wait(lambda: running.status()["maneuver"]["state"] == "active", timeout_s=20,
             what="a maneuver")  # fmt: skip
        assert running.post("/api/halt", {}, token=running.token)[0] == 200
        running.feeder.quiet()  # trimmed from now: no maneuver more to draw at the end
        wait(lambda: running.get("/api/maneuvers")[1]["maneuvers"], timeout_s=20,
             what="the halted maneuver listed")  # fmt: skip
        with connect(running.url.replace("http", "ws") + "ws", open_timeout=5) as ws:
            deadline = time.monotonic() + 60  # the quick look is drawn: the printer is done
            while json.loads(ws.recv(timeout=60))["type"] != "quicklook":
                assert time.monotonic() < deadline, "no quick look"
        (row, *_) = running.get("/api/maneuvers")[1]["maneuvers"]
        assert row["report"] is None and row["verdicts"]
        assert [p.name for p in running.report_dir.glob("*.pdf")] == ["older.pdf"]
        assert running.get("/api/reports") == (200, {"reports": [], "printing": False})
    with start_display() as printing:
        assert printing.get("/api/reports") == (200, {"reports": [], "printing": True})


@pytest.mark.parametrize("command", ["serve", "engine"])
def test_b_both_commands_take_the_one_option(
    command: str, monkeypatch: pytest.MonkeyPatch, bank: ModelBank
) -> None:
    given: dict[str, Any] = {}

    async def engine(**options: Any) -> None:
        given.update(options)

    monkeypatch.setattr(run, "serve", lambda **options: given.update(options))
    monkeypatch.setattr(bus_engine, "run_engine", engine)
    bus = ["--bus", "nats://127.0.0.1:4222"] if command == "engine" else []
    for flags, printed in (([], True), (["--no-reports"], False)):
        given.clear()
        result = CliRunner().invoke(
            app, [command, *bus, "--udp", "0", "--models", str(bank.folder), *flags]
        )
        assert result.exit_code == 0, result.output
        assert given["hard_copies"] is printed and given["report_dir"] == Path("out/reports")


def test_c_a_bus_fed_display_says_what_its_engine_does() -> None:
    follower = BusFollower(None, "demo", Broadcaster())  # type: ignore[arg-type]
    assert follower.printing()  # nothing heard yet: as an engine prints by default
    follower._take("status", b'{"bus": {"printing": false}}')
    assert not follower.printing()
