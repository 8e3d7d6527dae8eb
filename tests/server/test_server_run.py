"""``serve`` as ``overplot serve`` runs it (in a thread here, stopped by an event), the operator
token's sources, and the demo bank's cache."""

from __future__ import annotations

import json
import threading
import time
import urllib.request
from pathlib import Path
from typing import Any

import pytest

from overplot.bank.bank import ModelBank
from overplot.pool import DataPool
from overplot.server.app import DisplayConfigError, create_app
from overplot.server.run import demo_bank, resolve_operator_token, serve
from overplot.telemetry.sources import TelemetryIn


def test_serve_announces_opens_both_receivers_and_stops(
    bank: ModelBank, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("OVERPLOT_OPERATOR_TOKEN", "from-the-environment")
    lines: list[str] = []
    stop = threading.Event()
    failure: list[BaseException] = []

    def run() -> None:
        try:
            serve(bank=bank, port=0, telemetry=TelemetryIn(udp_port=0, ch10_udp_port=0),
                  report_dir=tmp_path,
                  announce=lines.append, stop=stop)  # fmt: skip
        except BaseException as exc:
            failure.append(exc)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 10
    while not any(line.startswith("engineer:") for line in lines) and time.monotonic() < deadline:
        time.sleep(0.02)
    try:
        assert not failure, failure
        url = lines[0].split()[2]
        assert lines[0].startswith("overplot display: http://127.0.0.1:")
        assert "operator token: from OVERPLOT_OPERATOR_TOKEN" in lines  # never echoed
        assert not any("from-the-environment" in line for line in lines)
        with urllib.request.urlopen(url + "api/status", timeout=5) as answer:
            status: dict[str, Any] = json.loads(answer.read())
        assert [s["name"] for s in status["telemetry"]["sources"]] == ["udp", "ch10-udp"]
        assert status["testpoint"] is None  # the operator selects one
    finally:
        stop.set()
        thread.join(10)
    assert not thread.is_alive()


def test_the_operator_token_comes_from_the_flag_the_environment_or_is_made(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("OVERPLOT_OPERATOR_TOKEN", raising=False)
    assert resolve_operator_token("given-on-the-line") == ("given-on-the-line", "flag")
    made, origin = resolve_operator_token(None)
    assert origin == "generated" and len(made) >= 16 and made != resolve_operator_token(None)[0]
    monkeypatch.setenv("OVERPLOT_OPERATOR_TOKEN", "env-token-123")
    assert resolve_operator_token(None) == ("env-token-123", "OVERPLOT_OPERATOR_TOKEN")


def test_a_short_token_is_refused(bank: ModelBank, tmp_path: Path) -> None:
    with pytest.raises(DisplayConfigError, match="at least 8 characters"):
        create_app(bank=bank, frames=DataPool(), operator_token="short", report_dir=tmp_path)


def test_the_demo_bank_is_built_once_and_cached(tmp_path: Path) -> None:
    first = demo_bank(tmp_path)
    index = first.folder / "index.json"
    stamp = index.stat().st_mtime_ns
    again = demo_bank(tmp_path)
    assert again.folder == first.folder and index.stat().st_mtime_ns == stamp
    assert "DEMO-TP1-600FPS-H10K" in again.testpoints
    assert [p.name for p in tmp_path.iterdir()] == [first.folder.name]  # no half-built folders
