"""Issue 17's maneuver history on a bus-fed display, with the real processes (a real
``nats-server``, ``overplot engine --record --no-reports`` fed by ``overplot sim`` over UDP,
``overplot serve --bus``):

- the display's ``GET /api/maneuvers`` lists the engine's maneuvers (``overplot.NAME.maneuvers``)
  as the engine's recording holds them, and so does a display started after they ended (the
  subject's latest message);
- ``GET /api/maneuvers/{session}/{n}`` on the display is the engine's view of its recording
  (asked as a NATS request), byte for byte what the recording reads back as;
- ``--no-reports``: the maneuver's quick look is published, no hard copy is written.

Every process binds 127.0.0.1 on a free port, every wait is bounded, every process started
is stopped on the way out.
"""

from __future__ import annotations

import contextlib
import json
import urllib.request
from collections.abc import Iterator
from typing import Any

import pytest

from bus_helpers import (
    TESTPOINT,
    TOKEN,
    get,
    post,
    published,
    sim,
    start_display,
    start_engine,
    start_nats,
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
        url, server = start_nats(folder)
        stack.callback(server.stop)
        engine, port = start_engine(bank, url, folder, "--record", str(folder / "rec"),
                                    "--no-reports")  # fmt: skip
        stack.callback(engine.stop)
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


def test_a_bus_fed_display_lists_the_engines_maneuvers(ended: dict[str, Any], stream: str) -> None:
    ((row,),) = [get(ended["display"], "api/maneuvers")[1]["maneuvers"]]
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
        until(lambda: get(address, "api/maneuvers")[1]["maneuvers"] == [row], timeout_s=10,
              say="the listing at a display started late")  # fmt: skip
    finally:
        late.stop()


def test_b_a_maneuvers_traces_come_from_the_engines_recording(ended: dict[str, Any]) -> None:
    (row,) = get(ended["display"], "api/maneuvers")[1]["maneuvers"]
    with urllib.request.urlopen(ended["display"] + row["frames"].lstrip("/"), timeout=10) as got:
        data = got.read()
    (folder,) = [p for p in (ended["folder"] / "rec").iterdir() if p.is_dir()]
    recording = read_recording(folder)
    assert data == maneuver_view(from_recording(recording, 1))
    view = json.loads(data)
    entry = recording.maneuver(1)
    times = [f["t"] for f in view["history"]["frames"]]
    assert times[0] >= entry.t_start - 1e-6 and times[-1] <= entry.t_end + 1e-6
    code, body = get(ended["display"], f"api/maneuvers/{folder.name}/7")
    assert code == 404 and "no recorded maneuver 7" in body["error"]


def test_c_no_reports_publishes_the_quick_look_and_writes_no_hard_copy(
    ended: dict[str, Any], stream: str
) -> None:
    until(lambda: [k for k, _ in published(ended["url"], stream) if k == "hardcopies"],
          timeout_s=60, say="the quick look on the bus")  # fmt: skip
    (row,) = get(ended["display"], "api/maneuvers")[1]["maneuvers"]
    assert row["report"] is None
    assert not list((ended["folder"] / "reports").glob("*.pdf"))
