"""Benchmark of the control-room display: end-to-end latency, datagram sent to frame drawn in
a page, in process and over the bus, and the display servers' CPU.

In process (issue 7, the baseline): the server runs in a process of its own (this file with
``--serve``): the demo test point's linear and nonlinear models, initialized, the UDP
receiver, the websocket fan-out; so does the telemetry source (``--send``), as a ground
station would be. The sender stamps each frame's source time with the wall clock
(``time.time()``), so the page, on the same machine, measures the latency against its own
wall clock (``performance.timeOrigin + performance.now()``): when a frame message arrives,
and when the first drawing that shows it has been painted (every frame counted, also those a
busy page drew together). The pages are measured with their windows full and rolling (more
than the 20 s window since initialize). Baselines: the websocket echo (page -> server ->
page, no drawing) for latency, and the server with no viewer (telemetry and engine only) for
CPU. The CPU is a process's user + system time from /proc/PID/stat over the measured
seconds; the browser's is that of all its processes (renderers, GPU process, browser), per
viewer. Then 100 headless viewers (bench/ws_viewer.py: they decode and acknowledge every
frame as the page does, and draw nothing) on the same server.

Over the bus (issue 17, a control room: every page on its own workstation): nats-server
(JetStream in a temporary folder), ``overplot engine`` fed by the same sender over UDP at
40 Hz, three ``overplot serve --bus`` display servers, each with 30 headless viewers, and one
browser page on the first: its datagram -> drawn; then 100 headless viewers on the first
display server, and its CPU. All on 127.0.0.1; the ratios are against the in-process
figures of the same run. Targets: the page's p95 <= 50 ms, the bus adds <= 5 ms to the
in-process page's p95, 100 viewers' p95 <= 50 ms. What the bus adds is measured like for
like: the in-process page also with as many headless viewers (90) on its one server as the
bus's three servers carry, and alone against the bus's page alone; the 90 viewers' own CPU
shares the two cores with the servers and the browser either way. The five browsers on one
machine (issue 7's target) are retired: their row is measured last, labelled so.

Run: ``make bench`` (needs /usr/bin/chromium, /usr/sbin/nats-server and ``make uplot``);
``python bench/bench_display.py --quick`` for a short run (a few seconds a row, windows
not yet rolling, no retired row).
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from table import header, row

TESTPOINT = "DEMO-TP1-600FPS-H10K"
PERIOD_S = 0.025
MEASURE_S = 8.0
QUICK_MEASURE_S = 2.0
NATS_SERVER = "/usr/sbin/nats-server"
TOKEN = "bench-operator"
STREAM = "bench"
DISPLAYS = 3  # bus-fed display servers
HEADLESS_EACH = 30  # headless viewers on each of them, beside the page
HEADLESS_ONE = 100  # headless viewers on one display server
VIEWERS_PER_PROCESS = 34
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]  # fmt: skip


# -- the server process ------------------------------------------------------------------
def build(folder: Path) -> Path:
    """The demo test point's models, built once for the in-process server and the engine."""
    from overplot.bank.build import build_bank
    from overplot.bank.testpoints import parse_cards

    text = resources.files("overplot").joinpath("cards/demo.toml").read_text()
    build_bank([p for p in parse_cards(text) if p.name == TESTPOINT], folder / "bank", workers=1)
    return folder / "bank"


def serve(folder: Path) -> None:
    """The display server (child process): prints its URL and UDP port, serves until stdin
    closes."""
    import asyncio

    from overplot.bank.bank import ModelBank
    from overplot.pool import DataPool
    from overplot.server.app import create_app
    from overplot.server.run import DisplayServer
    from overplot.telemetry.sources import TelemetryIn

    app = create_app(
        bank=ModelBank(folder / "bank"),
        frames=DataPool(),
        operator_token=TOKEN,
        report_dir=folder / "reports",
        testpoint=TESTPOINT,
        hard_copies=False,  # the PDFs are the report's cost, not the display's
    )

    async def main() -> None:
        server = DisplayServer(app, host="127.0.0.1", port=0, telemetry=TelemetryIn(udp_port=0))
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


def wait_for_frames(url: str, frames: int, timeout_s: float = 180.0) -> None:
    """Wait until the server has accepted ``frames`` telemetry frames (the source is up)."""
    import urllib.request

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        with urllib.request.urlopen(url + "api/status", timeout=5) as answer:
            if json.load(answer)["telemetry"]["frames_accepted"] >= frames:
                return
        time.sleep(0.1)
    raise RuntimeError(f"the server received fewer than {frames} frames in {timeout_s:g} s")


# -- the children ------------------------------------------------------------------------
class Child:
    """A child process (this file's, an ``overplot`` command, nats-server, the headless
    viewers): its stdout lines read by a thread so that waiting for one is bounded, its
    stderr in ``log``; stopped by closing its stdin, then Ctrl-C, then killed."""

    def __init__(self, args: list[str], log: Path) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        with log.open("wb") as stderr:
            self.process = subprocess.Popen(
                args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr, text=True,
                env=env,
            )  # fmt: skip
        self.pid = self.process.pid
        self.log = log
        self._lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self._lines.put(line.rstrip("\n"))

    def line(self, pattern: str, timeout_s: float = 90.0) -> re.Match[str]:
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            try:
                found = re.search(pattern, self._lines.get(timeout=left))
            except queue.Empty:
                break
            if found:
                return found
        raise RuntimeError(f"no line {pattern!r} in {timeout_s:g} s: see {self.log}")

    def say(self, text: str) -> None:
        assert self.process.stdin is not None
        self.process.stdin.write(text + "\n")
        self.process.stdin.flush()

    def stop(self) -> None:
        if self.process.stdin is not None:
            with contextlib.suppress(OSError):
                self.process.stdin.close()
        for how in (signal.SIGINT, signal.SIGKILL):
            try:
                self.process.wait(5)
                return
            except subprocess.TimeoutExpired:
                self.process.send_signal(how)
        self.process.wait(5)


def overplot(*args: str) -> list[str]:
    return [sys.executable, "-m", "overplot.cli", *args]


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def initialize(url: str) -> None:
    """The operator's initialize (on a bus-fed server: a request to the engine)."""
    import urllib.request

    request = urllib.request.Request(
        url + "api/initialize", data=b"{}", method="POST",
        headers={"Content-Type": "application/json", "X-Operator-Token": TOKEN},
    )  # fmt: skip
    urllib.request.urlopen(request, timeout=10).read()


def status(url: str) -> dict[str, Any]:
    import urllib.request

    with urllib.request.urlopen(url + "api/status", timeout=5) as answer:
        return dict(json.load(answer))


@dataclass(frozen=True)
class Timing:
    measure_s: float  # each measure's span
    warm_s: float  # after the viewers are up, before measuring
    rolling: bool  # wait for the pages' windows to be full and rolling


def cpu_pct(pids: list[int], seconds: float) -> list[float]:
    """Each process's CPU over the next ``seconds``, % of one core."""
    before, wall0 = [cpu_seconds(pid) for pid in pids], time.monotonic()
    time.sleep(seconds)
    wall = time.monotonic() - wall0
    return [100.0 * (cpu_seconds(pid) - c) / wall for pid, c in zip(pids, before, strict=True)]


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


def measure(browser: Any, url: str, pid: int, viewers: int, timing: Timing) -> dict[str, Any]:
    """``viewers`` browser pages on the server at ``url`` (its process ``pid``)."""
    viewport = {"width": 1600, "height": 1000}
    contexts = [browser.new_context(viewport=viewport) for _ in range(viewers)]
    pages = [c.new_page() for c in contexts]
    for page in pages:
        page.goto(url + PROBE)
    for page in pages:
        page.wait_for_function("() => window.overplot && overplot.stats.draws > 20")
        if timing.rolling:
            page.wait_for_function(ROLLING, timeout=40_000)
    time.sleep(timing.warm_s)
    for page in pages:
        page.evaluate(RESET)
        page.evaluate(PINGS)
    cpu0, browser0, wall0 = cpu_seconds(pid), browser_cpu_seconds(), time.monotonic()
    time.sleep(timing.measure_s)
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
        "rate": min(r["frames"] for r in results) / timing.measure_s,
        "cpu_pct": 100.0 * cpu,
        "browser_pct": 100.0 * browser / viewers,
    }


def headless(url: str, count: int, log: Path) -> list[Child]:
    """``count`` headless viewers of ``url``, every one taking frames, in processes of their
    own (at most ``VIEWERS_PER_PROCESS`` each: one is one core at most)."""
    script = str(Path(__file__).with_name("ws_viewer.py"))
    parts = np.array_split(np.arange(count), -(-count // VIEWERS_PER_PROCESS))
    children = [Child([sys.executable, script, url, str(len(part))],
                      log.with_suffix(f".{k}.log")) for k, part in enumerate(parts)]  # fmt: skip
    for child in children:
        child.line(r'^\{"connected"', timeout_s=180)
    return children


def collect(viewers: list[Child], seconds: float) -> dict[str, Any]:
    """What ``viewers`` recorded since their ``reset``, ``seconds`` ago."""
    latency, frames, reconnects = [], [], 0
    for child in viewers:
        child.say("collect")
        got = json.loads(child.line(r"^\{").string)
        latency.append(np.asarray(got["latency_ms"]))
        frames.extend(got["frames"])
        reconnects += got["reconnects"]
    return {"latency": np.concatenate(latency), "rate": min(frames) / seconds,
            "reconnects": reconnects}  # fmt: skip


def measure_headless(url: str, pid: int, count: int, log: Path, timing: Timing) -> dict[str, Any]:
    """``count`` headless viewers on the server at ``url`` (its process ``pid``); also the
    viewers' own CPU (all their processes, % of one core)."""
    viewers = headless(url, count, log)
    try:
        time.sleep(timing.warm_s)
        for child in viewers:
            child.say("reset")
        cpu, *theirs = cpu_pct([pid, *(v.pid for v in viewers)], timing.measure_s)
        return {**collect(viewers, timing.measure_s), "cpu_pct": cpu, "viewers_cpu": sum(theirs)}
    finally:
        for child in viewers:
            child.stop()


def kinds_per_s(bus: str, seconds: float) -> dict[str, float]:
    """Messages a second on each of the stream's subjects, as a display receives them."""
    import asyncio

    import nats

    from overplot.bus.subjects import every_kind, kind_of

    async def count() -> dict[str, float]:
        client = await nats.connect(bus)
        counts: dict[str, int] = {}

        async def take(msg: Any) -> None:
            counts[kind_of(msg.subject)] = counts.get(kind_of(msg.subject), 0) + 1

        await client.subscribe(every_kind(STREAM), cb=take)
        await asyncio.sleep(seconds)
        await client.close()
        return {kind: n / seconds for kind, n in sorted(counts.items())}

    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as thread:  # Playwright's sync API holds this thread's loop
        return thread.submit(asyncio.run, count()).result()


# -- the two set-ups ---------------------------------------------------------------------
def measure_crowded(
    browser: Any, url: str, pid: int, count: int, log: Path, timing: Timing
) -> dict[str, Any]:
    """One page on the server at ``url`` while ``count`` headless viewers also take its
    frames: the in-process twin of the bus's page with its 3x30 (the same viewers' CPU on
    the machine, all on the one server)."""
    crowd = headless(url, count, log)
    try:
        for viewers in crowd:
            viewers.say("reset")
        return measure(browser, url, pid, 1, timing)
    finally:
        for viewers in crowd:
            viewers.stop()


def in_process(folder: Path, browser: Any, timing: Timing, *, retired: bool) -> dict[str, Any]:
    """The server with its engine in one process (``--serve``), fed by the sender: no viewer,
    one page, the headless viewers, and (``retired``) five pages."""
    server = Child([sys.executable, __file__, "--serve", str(folder)], folder / "serve.log")
    source = None
    try:
        where = json.loads(server.line(r"^\{").string)
        url = where["url"]
        source = Child([sys.executable, __file__, "--send", str(where["udp"])],
                       folder / "send.log")  # fmt: skip
        # the operator initializes on the quiet start of the script (its first 1.5 s on the
        # server), then the maneuvers come
        wait_for_frames(url, 60)
        initialize(url)
        out: dict[str, Any] = {"idle_cpu": cpu_pct([server.pid], timing.measure_s)[0]}
        out["one"] = measure(browser, url, server.pid, 1, timing)
        out["loaded"] = measure_crowded(browser, url, server.pid, DISPLAYS * HEADLESS_EACH,
                                        folder / "crowd-in-process", timing)  # fmt: skip
        out["many"] = measure_headless(url, server.pid, HEADLESS_ONE,
                                       folder / "viewers-in-process", timing)  # fmt: skip
        if retired:
            out["five"] = measure(browser, url, server.pid, 5, timing)
        return out
    finally:
        for child in (source, server):
            if child is not None:
                child.stop()


def over_bus(folder: Path, bank: Path, browser: Any, timing: Timing) -> dict[str, Any]:
    """nats-server, the engine fed by the sender, ``DISPLAYS`` display servers: none viewed,
    then a page on the first alone, then with ``HEADLESS_EACH`` headless viewers on each,
    then ``HEADLESS_ONE`` on the first."""
    children: list[Child] = []

    def start(args: list[str], name: str) -> Child:
        children.append(Child(args, folder / f"{name}.log"))
        return children[-1]

    try:
        port = free_port()
        (folder / "jetstream").mkdir()
        start([NATS_SERVER, "-a", "127.0.0.1", "-p", str(port), "-js", "-sd",
               str(folder / "jetstream")], "nats")  # fmt: skip
        wait_for_port(port)
        bus = f"nats://127.0.0.1:{port}"
        engine = start(overplot("engine", "--bus", bus, "--stream", STREAM, "--udp", "0",
                                "--models", str(bank), "--testpoint", TESTPOINT, "--token", TOKEN,
                                "--reports", str(folder / "reports-bus")), "engine")  # fmt: skip
        udp = engine.line(r"^telemetry udp: listening on 127\.0\.0\.1:(\d+)$")[1]
        displays = [start(overplot("serve", "--bus", bus, "--stream", STREAM, "--port", "0"),
                          f"display-{k}") for k in range(DISPLAYS)]  # fmt: skip
        urls = [d.line(r"^overplot display: (http://127\.0\.0\.1:\d+/) ")[1] for d in displays]
        start([sys.executable, __file__, "--send", udp], "send-bus")
        for url in urls:
            wait_for_frames(url, 60)
        initialize(urls[0])
        messages0, wall0 = status(urls[0])["bus"]["messages"], time.monotonic()
        engine_cpu, idle_cpu = cpu_pct([engine.pid, displays[0].pid], timing.measure_s)
        messages_per_s = (status(urls[0])["bus"]["messages"] - messages0) / (
            time.monotonic() - wall0
        )
        out: dict[str, Any] = {"engine_cpu": engine_cpu, "idle_cpu": idle_cpu,
                               "messages_per_s": messages_per_s,
                               "kinds": kinds_per_s(bus, timing.measure_s)}  # fmt: skip
        out["alone"] = measure(browser, urls[0], displays[0].pid, 1, timing)
        crowd = [viewers for k, url in enumerate(urls)
                 for viewers in headless(url, HEADLESS_EACH, folder / f"viewers-{k}")]  # fmt: skip
        children.extend(crowd)
        for viewers in crowd:
            viewers.say("reset")
        wall0 = time.monotonic()
        out["loaded"] = measure(browser, urls[0], displays[0].pid, 1, timing)
        out["crowd"] = collect(crowd, time.monotonic() - wall0)
        out["lag_s"] = status(urls[0])["bus"]["lag_s"]
        for viewers in crowd:
            viewers.stop()
        out["many"] = measure_headless(urls[0], displays[0].pid, HEADLESS_ONE,
                                       folder / "viewers-bus", timing)  # fmt: skip
        out["missed"] = status(urls[0])["bus"]["missed"]
        return out
    finally:
        for child in reversed(children):
            child.stop()


def wait_for_port(port: int, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.5):
            return
        time.sleep(0.05)
    raise RuntimeError(f"nothing answers on port {port} in {timeout_s:g} s")


# -- the table ---------------------------------------------------------------------------
def p(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q))


def page_rows(name: str, m: dict[str, Any], base: dict[str, Any], against: str) -> None:
    """A page's rows: drawn and in-page latency, its rate, its server's CPU, against
    ``base`` (``against`` says what that is)."""
    for q in (50, 95):
        row(f"datagram -> drawn p{q}, {name} (ms) vs {against}", p(m["draw"], q),
            p(base["draw"], q))  # fmt: skip
    row(f"datagram -> in page p95, {name} (ms) vs {against}", p(m["receive"], 95),
        p(base["receive"], 95))  # fmt: skip
    row(f"websocket echo p95, {name} (ms) vs {against}", p(m["ping"], 95), p(base["ping"], 95))
    row(f"frames/s reaching the page, {name}, vs 40 sent", m["rate"], 40.0, digits=1,
        higher_is_better=True)  # fmt: skip
    row(f"server CPU, % of one core, {name}, vs {against}", m["cpu_pct"], base["cpu_pct"],
        digits=1)  # fmt: skip


def report(local: dict[str, Any], bus: dict[str, Any], timing: Timing) -> None:
    one = local["one"]
    header(
        "in process",
        f"demo test point {TESTPOINT} (linear 21 + 4 states, nonlinear), 40 Hz telemetry over "
        f"UDP, {timing.measure_s:g} s a measure; latency in ms from the source time stamp "
        "(wall clock); in process: one server with its engine, the same run; bus: nats-server, "
        f"overplot engine, {DISPLAYS} serve --bus, all on 127.0.0.1; load average "
        + " ".join(f"{x:.2f}" for x in os.getloadavg()),
    )
    page_rows("in process, 1 page", one, one, "itself")
    row("server CPU, % of one core, in process, no viewer, vs itself", local["idle_cpu"],
        local["idle_cpu"], digits=1)  # fmt: skip
    row("engine CPU, % of one core, bus, vs in-process server, no viewer", bus["engine_cpu"],
        local["idle_cpu"], digits=1)  # fmt: skip
    row("display server CPU, bus, no viewer, vs in process", bus["idle_cpu"], local["idle_cpu"],
        digits=1)  # fmt: skip
    row("messages/s a display server takes from the bus, vs 40 frames", bus["messages_per_s"],
        40.0, digits=1)  # fmt: skip
    page_rows("bus, 1 page alone", bus["alone"], one, "in process")
    loaded = f"bus, 1 page, {DISPLAYS}x{HEADLESS_EACH} headless"
    page_rows(f"in process, 1 page, {DISPLAYS * HEADLESS_EACH} headless", local["loaded"], one,
              "1 page")  # fmt: skip
    page_rows(loaded, bus["loaded"], local["loaded"], "in process with as many")
    crowd = bus["crowd"]
    row(f"sent -> decoded p95, {DISPLAYS}x{HEADLESS_EACH} headless on the bus (ms) vs the "
        "in-process page in page", p(crowd["latency"], 95), p(one["receive"], 95))  # fmt: skip
    row(f"frames/s reaching the slowest of the {DISPLAYS * HEADLESS_EACH}, vs 40 sent",
        crowd["rate"], 40.0, digits=1, higher_is_better=True)  # fmt: skip
    for where, m in (("in process", local["many"]), ("bus", bus["many"])):
        base = local["many"]
        row(f"sent -> decoded p50, {HEADLESS_ONE} headless, {where} (ms) vs in process",
            p(m["latency"], 50), p(base["latency"], 50))  # fmt: skip
        row(f"sent -> decoded p95, {HEADLESS_ONE} headless, {where} (ms) vs in process",
            p(m["latency"], 95), p(base["latency"], 95))  # fmt: skip
        row(f"frames/s reaching the slowest of {HEADLESS_ONE}, {where}, vs 40 sent", m["rate"],
            40.0, digits=1, higher_is_better=True)  # fmt: skip
        row(f"server CPU, % of one core, {HEADLESS_ONE} headless, {where}, vs in process",
            m["cpu_pct"], base["cpu_pct"], digits=1)  # fmt: skip
        row(f"the {HEADLESS_ONE} headless viewers' own CPU, % of one core, {where}",
            m["viewers_cpu"], base["viewers_cpu"], digits=1)  # fmt: skip
    if "five" in local:
        page_rows("RETIRED target (issue 7): 5 pages in process", local["five"], one, "1 page")
    # what the bus adds, like for like: the same page, the same viewers on the machine
    page95 = p(bus["loaded"]["draw"], 95)
    added = page95 - p(local["loaded"]["draw"], 95)
    added_alone = p(bus["alone"]["draw"], 95) - p(one["draw"], 95)
    many95 = p(bus["many"]["latency"], 95)

    def met(ok: bool) -> str:
        return "met" if ok else "NOT met"

    kinds = ", ".join(f"{kind} {rate:.1f}" for kind, rate in bus["kinds"].items())
    print(f"\nmessages/s on the stream's subjects: {kinds}")
    print(f"the first display's bus lag after the page's measure: {bus['lag_s']:.3f} s")
    print(
        "headless links the servers closed (the viewer connected again, as a page does): "
        f"in process {local['many']['reconnects']}, bus {bus['crowd']['reconnects']} (the "
        f"{DISPLAYS}x{HEADLESS_EACH}), {bus['many']['reconnects']} (the {HEADLESS_ONE})"
    )
    print(f"bus missed (stream sequences never delivered to the first display): {bus['missed']}")
    print(f"targets: page p95 drawn <= 50 ms over the bus with {DISPLAYS}x{HEADLESS_EACH} headless "
          f"({page95:.1f} ms: {met(page95 <= 50)}); the bus adds <= 5 ms to the in-process "
          f"page's p95 (with {DISPLAYS * HEADLESS_EACH} headless either way {added:+.1f} ms: "
          f"{met(added <= 5)}; the page alone either way {added_alone:+.1f} ms: "
          f"{met(added_alone <= 5)}); {HEADLESS_ONE} headless on one "
          f"display server p95 <= 50 ms ({many95:.1f} ms: {met(many95 <= 50)}), its CPU "
          f"{bus['many']['cpu_pct']:.1f} % of one core")  # fmt: skip


def main(quick: bool) -> None:
    from playwright.sync_api import sync_playwright

    timing = Timing(QUICK_MEASURE_S, 0.5, False) if quick else Timing(MEASURE_S, 2.0, True)
    folder = Path(tempfile.mkdtemp(prefix="overplot-bench-display-"))
    bank = build(folder)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
        local = in_process(folder, browser, timing, retired=not quick)
        bus = over_bus(folder, bank, browser, timing)
        browser.close()
    report(local, bus, timing)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--serve":
        serve(Path(sys.argv[2]))
    elif len(sys.argv) == 3 and sys.argv[1] == "--send":
        send(int(sys.argv[2]))
    else:
        main(quick="--quick" in sys.argv[1:])
