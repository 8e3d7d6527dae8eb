"""Benchmark of the control-room display: end-to-end latency, datagram sent to frame drawn in
the page, with 1 and 5 viewers, and the server's CPU.

The server runs in a process of its own (this file with ``--serve``): the demo test point's
linear and nonlinear models, initialized, the UDP receiver, the websocket fan-out; so does
the telemetry source (``--send``), as a ground station would be. The sender stamps each
frame's source time with the wall clock (``time.time()``), so the page, on the same machine,
measures the latency against its own wall clock (``performance.timeOrigin +
performance.now()``): when a frame message arrives, and when the first drawing that shows it
has been painted (every frame counted, also those a busy page drew together). The pages are
measured with their windows full and rolling (more than the 20 s window since initialize).
Baselines measured in the same run: the websocket echo (page -> server -> page, no drawing)
for latency, and the server with no viewer (telemetry and engine only) for CPU. The CPU is
the server process's user + system time from /proc/PID/stat over the measured seconds; the
browser's is that of all its processes (renderers, GPU process, browser), per viewer.
Targets (issue 7): p95 <= 50 ms with 5 viewers; server CPU under 10 % of one core.
Run: ``make bench`` (needs /usr/bin/chromium and ``make uplot``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

TESTPOINT = "DEMO-TP1-600FPS-H10K"
PERIOD_S = 0.025
MEASURE_S = 8.0
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]  # fmt: skip


# -- the server process ------------------------------------------------------------------
def serve(folder: Path) -> None:
    """The display server (child process): prints its URL and UDP port, serves until stdin
    closes."""
    import asyncio

    from overplot.bank.bank import ModelBank
    from overplot.bank.build import build_bank
    from overplot.bank.testpoints import parse_cards
    from overplot.pool import DataPool
    from overplot.server.app import create_app
    from overplot.server.run import DisplayServer

    text = resources.files("overplot").joinpath("cards/demo.toml").read_text()
    build_bank([p for p in parse_cards(text) if p.name == TESTPOINT], folder / "bank", workers=1)
    app = create_app(
        bank=ModelBank(folder / "bank"),
        frames=DataPool(),
        operator_token="bench-operator",
        report_dir=folder / "reports",
        testpoint=TESTPOINT,
        hard_copies=False,  # the PDFs are the report's cost, not the display's
    )

    async def main() -> None:
        server = DisplayServer(app, host="127.0.0.1", port=0, udp_port=0)
        await server.start()
        print(json.dumps({"url": server.url, "udp": server.udp_address()[1]}), flush=True)
        await asyncio.get_running_loop().run_in_executor(None, sys.stdin.read)
        await server.stop()

    asyncio.run(main())


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def browser_cpu_seconds() -> dict[int, float]:
    """CPU seconds of each Chromium process on the machine (the benchmark's browser)."""
    seconds = {}
    for pid in map(int, filter(str.isdigit, os.listdir("/proc"))):
        try:
            if b"chromium" in Path(f"/proc/{pid}/cmdline").read_bytes():
                seconds[pid] = cpu_seconds(pid)
        except OSError:  # the process ended meanwhile
            continue
    return seconds


def spent(before: dict[int, float], after: dict[int, float]) -> float:
    """CPU seconds the processes spent between two ``browser_cpu_seconds`` (a process that
    started meanwhile counts from zero; one that ended is lost: none should, while measured)."""
    return sum(cpu - before.get(pid, 0.0) for pid, cpu in after.items())


# -- the telemetry source ----------------------------------------------------------------
def send(port: int) -> None:
    """The telemetry source (child process): sends until stdin closes."""
    sender = Sender(port)
    sender.start()
    sys.stdin.read()
    sender.stop.set()
    sender.join(1.0)


class Sender(threading.Thread):
    """The flown x29-fig6 script at 40 Hz, looped, each frame stamped with the wall clock."""

    def __init__(self, port: int) -> None:
        super().__init__(daemon=True)
        from overplot.channels import Schema
        from overplot.sim.pilot import script
        from overplot.sim.run import fly
        from overplot.telemetry.datagram_sender import DatagramSender

        flight = fly(script("x29-fig6"))
        self.schema = Schema.of(flight.channels)
        self.rows = [np.array([v[c] for c in self.schema.names]) for _, v in flight.frames]
        self.sender = DatagramSender(self.schema, "127.0.0.1", port)
        self.stop = threading.Event()

    def run(self) -> None:
        from overplot.telemetry.frame import Frame, float32_exact

        next_at = time.monotonic()
        k = 0
        while not self.stop.is_set():
            row = float32_exact(self.rows[k % len(self.rows)])
            self.sender.send(Frame(time.time(), self.schema, row, seq=k))
            k += 1
            next_at += PERIOD_S
            time.sleep(max(0.0, next_at - time.monotonic()))


def wait_for_frames(url: str, frames: int, timeout_s: float = 60.0) -> None:
    """Wait until the server has accepted ``frames`` telemetry frames (the source is up)."""
    import urllib.request

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        with urllib.request.urlopen(url + "api/status", timeout=5) as answer:
            if json.load(answer)["telemetry"]["frames_accepted"] >= frames:
                return
        time.sleep(0.1)
    raise RuntimeError(f"the server received fewer than {frames} frames in {timeout_s:g} s")


# -- the viewers -------------------------------------------------------------------------
# The page loads its instrumentation (js/bench_probe.js: counters, latencies and pings on
# ``window.overplot``) only when its address asks for it.
PROBE = "?probe"
ROLLING = (
    "() => { const t = overplot.store.t; return t.length > 0 && t[t.length - 1] - t[0] > 21; }"
)
RESET = "() => { const s = overplot.stats; s.receiveLatencyMs.length = 0; s.drawLatencyMs.length = 0; s.pingMs.length = 0; s.frames = 0; }"  # noqa: E501
PINGS = "() => { window.__pinger = setInterval(() => overplot.ping(), 100); }"
COLLECT = "() => { clearInterval(window.__pinger); const s = overplot.stats; return {receive: s.receiveLatencyMs, draw: s.drawLatencyMs, ping: s.pingMs, frames: s.frames}; }"  # noqa: E501


def measure(browser: Any, url: str, pid: int, viewers: int) -> dict[str, Any]:
    viewport = {"width": 1600, "height": 1000}
    contexts = [browser.new_context(viewport=viewport) for _ in range(viewers)]
    pages = [c.new_page() for c in contexts]
    for page in pages:
        page.goto(url + PROBE)
    for page in pages:
        page.wait_for_function("() => window.overplot && overplot.stats.draws > 20")
        page.wait_for_function(ROLLING, timeout=40_000)
    time.sleep(2.0)  # warm up
    for page in pages:
        page.evaluate(RESET)
        page.evaluate(PINGS)
    cpu0, browser0, wall0 = cpu_seconds(pid), browser_cpu_seconds(), time.monotonic()
    time.sleep(MEASURE_S)
    wall = time.monotonic() - wall0
    cpu = (cpu_seconds(pid) - cpu0) / wall
    browser = spent(browser0, browser_cpu_seconds()) / wall
    results = [page.evaluate(COLLECT) for page in pages]
    for context in contexts:
        context.close()
    return {
        "receive": np.concatenate([r["receive"] for r in results]),
        "draw": np.concatenate([r["draw"] for r in results]),
        "ping": np.concatenate([r["ping"] for r in results]),
        "rate": min(r["frames"] for r in results) / MEASURE_S,
        "cpu_pct": 100.0 * cpu,
        "browser_pct": 100.0 * browser / viewers,
    }


def main() -> None:
    from playwright.sync_api import sync_playwright

    from table import header, row

    folder = Path(tempfile.mkdtemp(prefix="overplot-bench-display-"))
    child = subprocess.Popen(
        [sys.executable, __file__, "--serve", str(folder)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout is not None and child.stdin is not None
        where = json.loads(child.stdout.readline())
        url = where["url"]
        source = subprocess.Popen(
            [sys.executable, __file__, "--send", str(where["udp"])], stdin=subprocess.PIPE
        )
        # the operator initializes on the quiet start of the script (its first 1.5 s on the
        # server), then the maneuvers come
        wait_for_frames(url, 60)
        import urllib.request

        request = urllib.request.Request(
            url + "api/initialize", data=b"{}", method="POST",
            headers={"Content-Type": "application/json", "X-Operator-Token": "bench-operator"},
        )  # fmt: skip
        urllib.request.urlopen(request, timeout=5).read()
        cpu0, wall0 = cpu_seconds(child.pid), time.monotonic()
        time.sleep(MEASURE_S)
        idle_cpu = 100.0 * (cpu_seconds(child.pid) - cpu0) / (time.monotonic() - wall0)
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
            one = measure(browser, url, child.pid, 1)
            five = measure(browser, url, child.pid, 5)
            browser.close()
        assert source.stdin is not None
        source.stdin.close()
        source.wait(10)
    finally:
        if child.stdin is not None:
            child.stdin.close()
        child.wait(10)

    def p(x: np.ndarray, q: float) -> float:
        return float(np.percentile(x, q))

    header(
        "baseline",
        f"demo test point {TESTPOINT} (linear 21 + 4 states, nonlinear), 40 Hz telemetry over "
        f"UDP, {MEASURE_S:g} s a measure; latency in ms from the source time stamp (wall "
        "clock); baseline: websocket echo page -> server -> page",
    )
    for n, m in ((1, one), (5, five)):
        draw, receive, echo = m["draw"], m["receive"], m["ping"]
        row(f"datagram -> drawn p50, {n} viewer(s) (ms) vs echo p50", p(draw, 50), p(echo, 50))
        row(f"datagram -> drawn p95, {n} viewer(s) (ms) vs echo p95", p(draw, 95), p(echo, 95))
        row(f"datagram -> in page p95, {n} viewer(s) (ms) vs echo p95", p(receive, 95), p(echo, 95))
        row(
            f"frames/s reaching the slowest page, {n} viewer(s), vs 40 sent",
            m["rate"],
            40.0,
            digits=1,
            higher_is_better=True,
        )
        row(f"server CPU, % of one core, {n} viewer(s), vs none", m["cpu_pct"], idle_cpu, digits=1)
        row(
            f"browser CPU per viewer, % of one core, {n} viewer(s), vs the server's",
            m["browser_pct"],
            m["cpu_pct"],
            digits=1,
        )
    print(f"\ntargets: p95 drawn <= 50 ms with 5 viewers ({p(five['draw'], 95):.1f} ms: "
          f"{'met' if p(five['draw'], 95) <= 50 else 'NOT met'}); server CPU < 10 % "
          f"({five['cpu_pct']:.1f} %: {'met' if five['cpu_pct'] < 10 else 'NOT met'})")  # fmt: skip


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--serve":
        serve(Path(sys.argv[2]))
    elif len(sys.argv) == 3 and sys.argv[1] == "--send":
        send(int(sys.argv[2]))
    else:
        main()
