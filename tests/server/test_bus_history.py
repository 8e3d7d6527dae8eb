"""Issue 17's maneuver history on a bus-fed display, with the real processes (a real
``nats-server``, ``overplot engine --record`` fed by ``overplot sim`` over UDP,
``overplot serve --bus``):

- the display's ``GET /api/maneuvers`` lists the engine's maneuvers (``overplot.NAME.maneuvers``)
  as the engine's recording holds them, and so does a display started after they ended (the
  subject's latest message);
- ``GET /api/maneuvers/{session}/{n}`` on the display is the engine's view of its recording
  (asked as a NATS request), byte for byte what the recording reads back as;
- the hard copy the engine printed is in the stream's Object Store bucket: the display's
  ``GET /api/reports`` lists it and ``/reports/NAME`` (the row's link) serves its bytes.

Every process binds 127.0.0.1 on a free port, every wait is bounded, every process started
is stopped on the way out.
"""

from __future__ import annotations

import contextlib
import json
import urllib.error
import urllib.request
from collections.abc import Iterator
from typing import Any

import pytest

from bus_helpers import (
    TESTPOINT,
    TOKEN,
    get,
    post,
    recording_engine,
    sim,
    start_display,
    until,
)
from bus_helpers import status as status_of
from overplot.bank.bank import ModelBank
from overplot.record import read_recording
from overplot.report.maneuver import from_recording
from overplot.server.maneuver_history import maneuver_view


@pytest.fixture(scope="module")
def ended(bank: ModelBank, tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    """One maneuver flown, initialized and halted through a bus-fed display, its row listed."""
    folder = tmp_path_factory.mktemp("bus-history")
    with contextlib.ExitStack() as stack:
        url, _engine, port = recording_engine(stack, bank, folder)
        display, address = start_display(url, "demo", folder / "display.stderr")
        stack.callback(display.stop)
        flying = sim(port, folder / "sim.stderr")  # x29-fig6: trimmed and quiet until 5 s
        stack.callback(flying.stop)
        until(lambda: status_of(address)["telemetry"]["frames_accepted"] >= 40, timeout_s=60,
              say="frames at the display")  # fmt: skip
        code, body = post(address, "api/initialize", token=TOKEN)
        assert code == 200, body
        until(lambda: status_of(address)["maneuver"]["state"] == "active", timeout_s=30,
              say="a maneuver")  # fmt: skip
        assert post(address, "api/halt", token=TOKEN)[0] == 200
        until(lambda: get(address, "api/maneuvers")[1]["maneuvers"], timeout_s=20,
              say="the maneuver in the display's history")  # fmt: skip
        yield {"url": url, "display": address, "folder": folder}


def first(address: str) -> dict[str, Any]:
    """The display's row of the first maneuver (the flight goes on: more may follow)."""
    rows: list[dict[str, Any]] = get(address, "api/maneuvers")[1]["maneuvers"]
    return rows[0] if rows else {}


def test_a_bus_fed_display_lists_the_engines_maneuvers(ended: dict[str, Any], stream: str) -> None:
    row = first(ended["display"])
    (folder,) = [p for p in (ended["folder"] / "rec").iterdir() if p.is_dir()]
    entry = read_recording(folder).maneuver(1)
    assert row["number"] == 1 and row["session"] == folder.name
    assert row["testpoint"] == TESTPOINT and row["halted_by"] == entry.halted_by
    assert row["t_start_s"] == pytest.approx(entry.t_start)
    assert row["t_end_s"] == pytest.approx(entry.t_end)
    linear = entry.metrics["linear"]
    assert row["verdicts"] and all(v["verdict"] == linear[v["channel"]].verdict
                                   for v in row["verdicts"])  # fmt: skip
    assert row["frames"] == f"/api/maneuvers/{folder.name}/1?stream={stream}"
    # a display started now takes the listing from the stream's latest maneuvers message
    late, address = start_display(ended["url"], stream, ended["folder"] / "late.stderr")
    try:
        same = lambda: {**first(address), "report": None} == {**row, "report": None}  # noqa: E731
        until(same, timeout_s=10,
              say="the listing at a display started late")  # fmt: skip
    finally:
        late.stop()


def test_b_a_maneuvers_traces_come_from_the_engines_recording(ended: dict[str, Any]) -> None:
    row = first(ended["display"])

    def view() -> bytes | None:  # 409 until the recording's next flush holds its frames
        with contextlib.suppress(urllib.error.HTTPError):
            url = ended["display"] + row["frames"].lstrip("/")
            with urllib.request.urlopen(url, timeout=10) as got:
                return bytes(got.read())
        return None

    data = until(view, timeout_s=20, say="the maneuver's frames")
    (folder,) = [p for p in (ended["folder"] / "rec").iterdir() if p.is_dir()]
    recording = read_recording(folder)
    assert data == maneuver_view(from_recording(recording, 1))
    view = json.loads(data)
    entry = recording.maneuver(1)
    times = [f["t"] for f in view["history"]["frames"]]
    assert times == sorted(times) and times[0] <= entry.t_start <= entry.t_end <= times[-1]
    code, body = get(ended["display"], f"api/maneuvers/{folder.name}/7")
    assert code == 404 and "no recorded maneuver 7" in body["error"]


def test_c_the_hard_copies_are_served_from_the_streams_bucket(
    ended: dict[str, Any], stream: str
) -> None:
    address = ended["display"]
    until(lambda: first(address)["report"], timeout_s=90, say="the hard copy printed")
    row = first(address)
    pdf = ended["folder"] / "reports" / row["report"].split("?")[0].removeprefix("/reports/")
    assert row["report"] == f"/reports/{pdf.name}?stream={stream}"

    def bucket_is_folder() -> list[dict[str, Any]] | None:  # every one the engine wrote
        listed: list[dict[str, Any]] = get(address, "api/reports")[1]["reports"]
        printed = {p.name: p.stat().st_size for p in (ended["folder"] / "reports").glob("*.pdf")}
        return listed if {r["name"]: r["size_bytes"] for r in listed} == printed else None

    listed = until(bucket_is_folder, timeout_s=10, say="the hard copies in the bucket")
    assert {r["url"] for r in listed} >= {row["report"]}
    with urllib.request.urlopen(address + row["report"].lstrip("/"), timeout=10) as got:
        assert got.headers["Content-Type"] == "application/pdf"
        assert got.read() == pdf.read_bytes()
    code, _ = get(address, "reports/none.pdf")
    assert code == 404
