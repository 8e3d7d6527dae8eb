"""The printer process ends with its parent, however the parent ends: a real parent (the
smallest: a Python that starts a ``Printer``) SIGKILLed, its printer gone within seconds."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from pathlib import Path

from processes import Process, alive, children, until

PARENT = """
from overplot.server.printer import Printer
printer = Printer()
job = printer.submit(None, None)  # a job that fails in the printer: the process has started
job.exception(timeout=120)
print("started", flush=True)
import time
time.sleep(600)
"""

GONE_S = 5.0


def test_a_printer_ends_with_its_killed_parent(tmp_path: Path) -> None:
    parent = Process(["-c", PARENT], tmp_path / "parent.log", command=[sys.executable])
    printers: list[int] = []
    try:
        parent.wait_line("^started$", timeout_s=120)
        printers += children(parent.process.pid)  # the printer (and multiprocessing's tracker)
        assert printers
        parent.process.send_signal(signal.SIGKILL)
        parent.process.wait(10)
        until(lambda: not any(map(alive, printers)), timeout_s=GONE_S, say="the printer ended")
    finally:
        parent.stop()
        for pid in filter(alive, printers):  # a printer that outlived it: not left running
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
