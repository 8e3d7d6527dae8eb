"""A small campaign, made once for the folder: three demo test points (stick-driven cards),
two of them flown with ``overplot sim`` (the x29-demo script: a pitch doublet, a rap and a
lateral maneuver, 34 s), the third the planned next point; and ``overplot campaign`` over it
on a local Dask cluster."""

from pathlib import Path

import pytest

from overplot_command import overplot

CARDS = """
[[testpoint]]
name = "TP-500"
aircraft = "demo"
vt_fps = 500
alt_ft = 10000
drive = "stick"

[[testpoint]]
name = "TP-600"
aircraft = "demo"
vt_fps = 600
alt_ft = 10000
drive = "stick"

[[testpoint]]
name = "TP-700"
aircraft = "demo"
vt_fps = 700
alt_ft = 10000
drive = "stick"
"""

CAMPAIGN = """
[campaign]
name = "test-campaign"
cards = "cards.toml"
trend_against = "mach"

[[flight]]
name = "flight-500"
file = "flights/tp500.parquet"
testpoint = "TP-500"

[[flight]]
name = "flight-600"
file = "flights/tp600.parquet"
testpoint = "TP-600"

[[next]]
testpoint = "TP-700"
"""

FLOWN = {"TP-500": "tp500.parquet", "TP-600": "tp600.parquet"}


@pytest.fixture(scope="package")
def campaign_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("campaign")
    (folder / "cards.toml").write_text(CARDS)
    (folder / "campaign.toml").write_text(CAMPAIGN)
    (folder / "flights").mkdir()
    run = overplot("models", "build", "cards.toml", "--out", "bank", cwd=folder)
    assert run.returncode == 0, run.stderr
    for testpoint, name in FLOWN.items():
        run = overplot("sim", "--script", "x29-demo", "--models", "bank", "--testpoint",
                       testpoint, "--out", f"flights/{name}", "--fast", cwd=folder)  # fmt: skip
        assert run.returncode == 0, run.stderr
    return folder


@pytest.fixture(scope="package")
def local_run(campaign_folder: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``overplot campaign`` on its default local cluster: the results folder."""
    out = tmp_path_factory.mktemp("campaign-local")
    env_cache = tmp_path_factory.mktemp("cache")
    run = overplot("campaign", str(campaign_folder / "campaign.toml"), "--out", str(out),
                   "--json", env=_env(env_cache))  # fmt: skip
    assert run.returncode == 0, run.stderr
    (out / "summary.json").write_text(run.stdout)
    return out


def _env(cache: Path) -> dict[str, str]:
    import os

    return {**os.environ, "XDG_CACHE_HOME": str(cache)}
