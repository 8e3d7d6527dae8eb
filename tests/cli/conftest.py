"""One ``overplot demo --headless`` run for the whole session: the command tests that read its
recording and hard copies (test_demo_hard_copies, test_cli_identify, test_fault_recordings)
each flew the same 36 s demo of their own before, three runs of one output. The tests only
read it (those that change a recording change a copy)."""

from __future__ import annotations

import pytest

from demo_run import DemoRun, command_env
from overplot_command import overplot


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> DemoRun:
    """``overplot demo --headless --duration 36`` in a fresh HOME: three maneuvers (1 and 2
    pitch, 3 the lateral x29-fig7), their hard copies and the recording."""
    home = tmp_path_factory.mktemp("home")
    out = tmp_path_factory.mktemp("demo")
    run = overplot("demo", "--headless", "--duration", "36", "--out", str(out), cwd=out,
                   env=command_env(home), timeout_s=600)  # fmt: skip
    assert run.returncode == 0, run.stderr
    (folder,) = [p.parent for p in out.glob("*-DEMO-TP1-600FPS-H10K/log.jsonl")]
    return DemoRun(out, home, folder)
