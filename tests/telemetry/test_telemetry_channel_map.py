"""Channel maps: conversions by closed form, and errors that name the line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from overplot.errors import ChannelMapError, DecodeError
from overplot.telemetry.channel_map import DEFAULT_TIME, ChannelMap, TimeParameter

MAP = """\
# ground station names to overplot channels
[parameters.AOA1]
channel = "alpha_deg"
from_unit = "rad"

[parameters."Q-RATE"]
channel = "q_dps"
from_unit = "radps"
scale = 2.0
offset = 0.5

[parameters]
VT = { channel = "vt_fps", from_unit = "kt" }
"""


def test_entries_fold_scale_offset_and_unit() -> None:
    cmap = ChannelMap.from_toml(MAP, source="map.toml")
    assert cmap.schema.names == ("alpha_deg", "q_dps", "vt_fps")
    aoa, q, vt = cmap.entries
    assert (aoa.gain, aoa.bias, aoa.line) == (180.0 / math.pi, 0.0, 2)
    assert (q.gain, q.bias, q.line) == (2.0 * 180.0 / math.pi, 0.5 * 180.0 / math.pi, 6)
    assert vt.gain == pytest.approx(1852.0 / 3600.0 / 0.3048, rel=1e-15) and vt.line == 13
    binding = cmap.bind(["VT", "junk", "AOA1", "Q-RATE"], what="export")
    out = binding.apply(np.array([[100.0, 9.0, 0.1, 1.0]]))
    np.testing.assert_allclose(
        out[0],
        [math.degrees(0.1), math.degrees(2.0 * 1.0 + 0.5), 100.0 * 1852 / 3600 / 0.3048],
        rtol=1e-15,
    )


def test_identity_maps_keep_exact_values() -> None:
    cmap = ChannelMap.from_toml('[parameters.A]\nchannel = "alpha_deg"\n')
    binding = cmap.bind(["A"], what="x")
    assert binding.gain is None
    assert np.signbit(binding.apply(np.array([[-0.0]]))[0, 0])  # x * 1 + 0 would lose the sign


def _error(text: str) -> str:
    with pytest.raises(ChannelMapError) as info:
        ChannelMap.from_toml(text, source="m.toml")
    return str(info.value)


ERRORS = [
    (
        '[parameters.A]\nchannel = "alpha_deg"\nfrom_unit = "furlong"\n',
        "m.toml:3: parameter 'A': unknown unit 'furlong'",
    ),
    (
        '[parameters.A]\nchannel = "alpah_deg"\n',
        "m.toml:2: parameter 'A': 'alpah_deg' is not a standard channel",
    ),
    (
        '[parameters.A]\nchannel = "alpha"\n',
        "m.toml:2: parameter 'A': 'alpha' carries no known unit suffix",
    ),
    (
        '[parameters.A]\nchannel = "mach"\nfrom_unit = "kt"\n',
        "m.toml:3: parameter 'A': channel 'mach' is dimensionless",
    ),
    (
        '[parameters.A]\nchannel = "alpha_deg"\nfrom_unit = "ft"\n',
        "m.toml:3: parameter 'A': cannot convert length (ft) to angle (deg)",
    ),
    (
        '\n[parameters.A]\nchannel = "alpha_deg"\n[parameters.B]\nchannel = "alpha_deg"\n',
        "m.toml:4: parameter 'B' maps to channel 'alpha_deg', as parameter 'A' does (line 2)",
    ),
    ('[parameters.A]\nchanel = "alpha_deg"\n', "m.toml:2: parameter 'A': unknown field 'chanel'"),
    (
        '[parameters.A]\nchannel = "alpha_deg"\nscale = "2"\n',
        "m.toml:3: parameter 'A': scale is '2', expected a finite number",
    ),
    ('[parameters.A]\nchannel = "alpha_deg"\noffset = nan\n', "offset is nan"),
    ('[parameters.A]\nchannel = "alpha_deg"\nscale = true\n', "scale is True"),
    ("[parameters.A]\nchannel = 3\n", "channel is 3"),
    ('[parameters.A]\nchannel = "my_deg"\ncustom = "yes"\n', "custom is 'yes'"),
    ("[parameters]\nA = 3\n", "m.toml:2: parameter 'A': expected a table"),
    ("[other]\n", "unknown top-level key 'other'"),
    (
        '[time]\nparam = "T"\n[parameters.A]\nchannel = "alpha_deg"\n',
        "m.toml:2: [time]: unknown field 'param' (fields: parameter, unit)",
    ),
    (
        '[time]\nparameter = "T"\nunit = "kt"\n[parameters.A]\nchannel = "alpha_deg"\n',
        "m.toml:3: [time]: unit is 'kt', expected a unit of time (ms, s)",
    ),
    (
        '[parameters.A]\nchannel = "alpha_deg"\n[time]\nparameter = 3\n',
        "m.toml:4: [time]: parameter is 3, expected the name of the source's time parameter",
    ),
    ('time = 3\n[parameters.A]\nchannel = "alpha_deg"\n', "m.toml:1: [time]: expected a table"),
    (
        '[time]\nparameter = "T"\n[parameters.T]\nchannel = "alpha_deg"\n',
        "m.toml:3: parameter 'T' is the time parameter ([time] line 2)",
    ),
    ("", "no [parameters.NAME] tables"),
    ("[parameters.A\n", "m.toml: not valid TOML"),
]


@pytest.mark.parametrize(("text", "message"), ERRORS)
def test_errors_name_the_line_and_the_field(text: str, message: str) -> None:
    assert message in _error(text)


def test_custom_channels_are_allowed_when_asked() -> None:
    cmap = ChannelMap.from_toml('[parameters.T]\nchannel = "egt_deg"\ncustom = true\n')
    assert cmap.schema.names == ("egt_deg",)


def test_missing_parameters_and_files(tmp_path: Path) -> None:
    cmap = ChannelMap.from_toml('[parameters.A]\nchannel = "alpha_deg"\n', source="m.toml")
    with pytest.raises(
        DecodeError,
        match="export has no parameter 'A' that the channel map m.toml maps to 'alpha_deg'",
    ):
        cmap.bind(["B"], what="export")
    with pytest.raises(ChannelMapError, match="cannot read"):
        ChannelMap.load(tmp_path / "none.toml")
    (tmp_path / "ok.toml").write_text(MAP)
    assert ChannelMap.load(tmp_path / "ok.toml").source == str(tmp_path / "ok.toml")


def test_the_example_of_the_documentation_is_valid() -> None:
    doc = (Path(__file__).parents[2] / "docs" / "channel-maps.md").read_text()
    example = doc.split("```toml\n", 1)[1].split("```", 1)[0]
    cmap = ChannelMap.from_toml(example, source="channel-maps.md")
    assert cmap.schema.names == (
        "alpha_deg", "beta_deg", "q_dps", "nz_g", "vt_fps", "egt2_deg", "alt_ft", "qbar_psf",
    )  # fmt: skip
    beta = cmap.entries[1]
    assert beta.bias == pytest.approx(math.degrees(-0.0035)) and beta.line == 11
    assert cmap.time == TimeParameter("IRIG_MS", "ms")


def test_the_time_parameter_and_its_unit() -> None:
    assert ChannelMap.from_toml('[parameters.A]\nchannel = "alpha_deg"\n').time == DEFAULT_TIME
    assert (DEFAULT_TIME.parameter, DEFAULT_TIME.unit) == ("t", "s")
    text = '[time]\nparameter = "TIME"\nunit = "ms"\n\n[parameters.A]\nchannel = "alpha_deg"\n'
    time = ChannelMap.from_toml(text).time
    assert time == TimeParameter("TIME", "ms") and time.units_per_s == 1000.0
    k = np.arange(4000.0)
    np.testing.assert_array_equal(time.to_s(25.0 * k), k / 40.0)  # 40 Hz in whole ms, exactly
    inline = ChannelMap.from_toml('time = { parameter = "T" }\n[parameters.A]\nchannel = "q_dps"\n')
    assert inline.time == TimeParameter("T", "s")
    seconds = np.array([0.1, 0.2])
    assert DEFAULT_TIME.to_s(seconds) is seconds  # in seconds already: the very values
