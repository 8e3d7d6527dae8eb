"""``--no-reports`` (issue 17): ``overplot serve`` and ``overplot engine`` take the one option
of ``cli/live.py`` and hand ``hard_copies=False`` on (the live session then has no report
folder: its printer draws the quick looks and writes no PDF); ``GET /api/reports`` lists
none and says ``printing: false`` (the page's reports list says the server prints none:
test_bus_no_reports_browser.py), and a bus-fed display says what its engine's status tells.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from overplot.bank.bank import ModelBank
from overplot.cli.app import app
from overplot.server import bus_engine, run
from overplot.server.bus_display import BusFollower
from overplot.server.fanout import Broadcaster


def test_a_serve_with_no_reports_lists_none_and_says_so(
    start_display: Callable[..., Any],
) -> None:
    """The server prints none (``create_app(hard_copies=False)``: the live session has no
    report folder, its printer draws the quick looks only) and lists none, not even the
    PDFs of an earlier run in the folder; one that prints lists them."""
    with start_display(hard_copies=False) as running:
        (running.report_dir / "older.pdf").write_bytes(b"%PDF-1.4 an earlier run's")
        assert running.get("/api/reports") == (200, {"reports": [], "printing": False})
    with start_display() as printing:
        (printing.report_dir / "older.pdf").write_bytes(b"%PDF-1.4 an earlier run's")
        code, body = printing.get("/api/reports")
        assert code == 200 and body["printing"] is True
        assert [r["name"] for r in body["reports"]] == ["older.pdf"]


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
