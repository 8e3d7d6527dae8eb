"""The roles' NATS credentials (issue 17, point 2): a real ``nats-server`` started with the
project's own configuration, ``tools/nats/overplot.conf`` (users engine, display, viewer, their
passwords from the environment), one ``overplot engine`` as ``engine`` fed by ``overplot sim``,
a display server as ``display`` (credentials in its URL) and one as ``viewer`` (credentials
from ``OVERPLOT_BUS_USER`` / ``OVERPLOT_BUS_PASSWORD``).

- both display servers serve the stream's frames;
- the ``viewer`` display's control requests are refused by the bus itself, not by the engine
  (the engine counts no refusal, and the answer is at once, not a timeout): a 403 saying so;
- the ``display`` display's requests reach the engine, which does them with the token and
  refuses them without it;
- neither display's user can publish on the stream's subjects (a permissions violation from
  the bus, and the stream does not hold the message); a viewer can replay from the bus;
- a wrong password is one line at start.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import nats
import pytest

from bus_helpers import (
    TESTPOINT,
    TOKEN,
    get,
    post,
    sim,
    start_display,
    start_engine,
    start_nats,
    status,
    until,
)
from overplot.bank.bank import ModelBank
from overplot.record import read_recording
from overplot.report.maneuver import from_recording
from overplot.server.maneuver_history import maneuver_view
from overplot_command import overplot

CONFIG = Path(__file__).parents[2] / "tools" / "nats" / "overplot.conf"
PASSWORDS = {"engine": "engine-secret", "display": "display-secret", "viewer": "viewer-secret"}
NATS_ENV = {f"OVERPLOT_{user.upper()}_PASSWORD": pw for user, pw in PASSWORDS.items()}


def as_user(user: str) -> dict[str, str]:
    """The environment of an overplot command run as ``user``."""
    return {"OVERPLOT_BUS_USER": user, "OVERPLOT_BUS_PASSWORD": PASSWORDS[user]}


def engine_log(running: dict[str, Any]) -> str:
    return (running["folder"] / "engine.stderr").read_text()


@pytest.fixture(scope="module")
def running(
    bank: ModelBank, stream: str, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[dict[str, Any]]:
    folder = tmp_path_factory.mktemp("bus-credentials")
    with contextlib.ExitStack() as stack:
        url, server = start_nats(folder, config=CONFIG, env=NATS_ENV)
        stack.callback(server.stop)
        engine, port = start_engine(bank, url, folder, "--record", str(folder / "rec"),
                                    env=as_user("engine"))  # fmt: skip
        stack.callback(engine.stop)
        with_password = url.replace("nats://", f"nats://display:{PASSWORDS['display']}@")
        display, operated = start_display(with_password, stream, folder / "display.stderr")
        stack.callback(display.stop)
        viewer, watched = start_display(
            url, stream, folder / "viewer.stderr", env=as_user("viewer")
        )
        stack.callback(viewer.stop)
        flying = sim(port, folder / "sim.stderr")
        stack.callback(flying.stop)
        for address in (operated, watched):
            until(lambda a=address: status(a)["telemetry"]["frames_accepted"] >= 80,
                  timeout_s=60, say="the engine's frames reach both displays")  # fmt: skip
        yield {"url": url, "operated": operated, "watched": watched, "folder": folder}


def test_a_the_viewers_display_serves_the_stream_and_shows_no_password(
    running: dict[str, Any], stream: str
) -> None:
    for address in (running["operated"], running["watched"]):
        bus = status(address)["bus"]
        assert bus["connected"] and bus["stream"] == stream and bus["missed"] == 0
    shown = status(running["operated"])["bus"]["url"]
    assert PASSWORDS["display"] not in shown and shown.startswith("nats://display:***@127.0.0.1:")


def test_b_the_bus_refuses_a_viewers_control_requests(running: dict[str, Any]) -> None:
    started = time.monotonic()
    code, body = post(running["watched"], "api/initialize", token=TOKEN)
    assert time.monotonic() - started < 3.0  # the bus's refusal, not the request's timeout
    assert code == 403, body
    assert body["error"].startswith("this display server may not send control requests")
    time.sleep(0.5)  # the engine's status of after the request
    assert status(running["watched"])["initialized"] is False
    assert "engine: refused" not in engine_log(running)  # no engine saw it (test_c: it logs)


def test_c_a_display_user_requests_control_and_the_engine_judges_the_token(
    running: dict[str, Any],
) -> None:
    operated = running["operated"]
    code, body = post(operated, "api/initialize")
    assert code == 403 and "needs the operator token" in body["error"]
    until(lambda: "engine: refused" in engine_log(running), timeout_s=5,
          say="the engine logs the refusal")  # fmt: skip
    code, body = post(operated, "api/initialize", token=TOKEN)
    assert code == 200 and body["initialized"] is True, body


def test_c2_a_viewers_display_lists_reopens_and_prints_the_maneuvers(
    running: dict[str, Any], stream: str
) -> None:
    """What a viewer needs of the engine's maneuvers, with the ``viewer`` user: the listing
    (the stream's ``maneuvers``), a maneuver's traces (the ``query.maneuver`` request) and its
    hard copy (the stream's Object Store bucket); its control requests stay refused."""
    operated, watched = running["operated"], running["watched"]
    until(lambda: status(operated)["maneuver"]["state"] == "active", timeout_s=30,
          say="a maneuver (initialized by test_c)")  # fmt: skip
    assert post(operated, "api/halt", token=TOKEN)[0] == 200

    def printed() -> dict[str, Any] | None:
        rows = get(watched, "api/maneuvers")[1]["maneuvers"]
        return rows[0] if rows and rows[0]["report"] else None

    row = until(printed, timeout_s=90, say="the maneuver and its hard copy at the viewer's")
    (folder,) = [p for p in (running["folder"] / "rec").iterdir() if p.is_dir()]
    assert row["frames"] == f"/api/maneuvers/{folder.name}/1?stream={stream}"
    with urllib.request.urlopen(watched + row["frames"].lstrip("/"), timeout=10) as got:
        assert got.read() == maneuver_view(from_recording(read_recording(folder), 1))
    pdf = running["folder"] / "reports" / row["report"].split("?")[0].removeprefix("/reports/")
    with urllib.request.urlopen(watched + row["report"].lstrip("/"), timeout=10) as got:
        assert got.read() == pdf.read_bytes()
    assert {r["name"] for r in get(watched, "api/reports")[1]["reports"]} >= {pdf.name}
    code, body = post(watched, "api/halt", token=TOKEN)
    assert code == 403 and body["error"].startswith("this display server may not send control")


@pytest.mark.parametrize("user", ["viewer", "display"])
def test_d_no_display_user_may_publish_on_the_stream(
    running: dict[str, Any], stream: str, user: str
) -> None:
    errors: list[str] = []
    forged = b'{"type":"frame","forged":true}'

    async def forge() -> bytes | None:
        async def error(exc: Exception) -> None:
            errors.append(str(exc))

        client = await nats.connect(
            running["url"], user=user, password=PASSWORDS[user], error_cb=error
        )
        try:
            await client.publish(f"overplot.{stream}.frames", forged)
            await client.flush(timeout=2)
            for _ in range(40):  # the server's -ERR comes after the flush's PONG, or with it
                if errors:
                    break
                await asyncio.sleep(0.05)
        finally:
            await client.close()
        engine = await nats.connect(running["url"], user="engine", password=PASSWORDS["engine"])
        try:
            last = await engine.jetstream().get_last_msg(
                "OVERPLOT_" + stream.upper(), f"overplot.{stream}.frames"
            )
            return last.data
        finally:
            await engine.close()

    held = asyncio.run(forge())
    assert any(
        "permissions violation for publish" in e.lower() and f"overplot.{stream}.frames" in e
        for e in errors
    ), errors
    assert held != forged


def test_e_a_viewer_replays_from_the_bus(
    bank: ModelBank, running: dict[str, Any], stream: str
) -> None:
    run = overplot("replay", "--bus", running["url"], "--stream", stream, "--since", "-5m",
                   "--models", str(bank.folder), "--testpoint", TESTPOINT,
                   timeout_s=180, env={**os.environ, **as_user("viewer")})  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "input: " in run.stdout


def test_f_a_wrong_password_is_one_line(bank: ModelBank, running: dict[str, Any]) -> None:
    env = {**os.environ, "OVERPLOT_BUS_USER": "engine", "OVERPLOT_BUS_PASSWORD": "not-the-password"}
    run = overplot("engine", "--bus", running["url"], "--udp", "0", "--models",
                   str(bank.folder), "--testpoint", TESTPOINT, timeout_s=120, env=env)  # fmt: skip
    assert run.returncode == 1 and run.stdout == ""
    (line,) = run.stderr.strip().splitlines()
    assert line.startswith(f"overplot: the bus at {running['url']} refused the connection of user")
