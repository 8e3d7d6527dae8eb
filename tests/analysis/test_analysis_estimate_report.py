"""What an identification reports: the JSON an engineer's tools read, and the table."""

import json

import pytest

from overplot.analysis.estimate import Estimate


def test_json_carries_every_estimate_with_its_bounds(fig7_identified: Estimate) -> None:
    data = json.loads(fig7_identified.to_json())
    assert data["format"] == "overplot-identification" and data["version"] == 1
    assert list(data["parameters"]) == list(fig7_identified.names)
    assert set(data["moved"]) == {"L_beta", "N_beta", "N_r"}
    l_beta = data["parameters"]["L_beta"]
    assert l_beta["estimate"] == fig7_identified.values["L_beta"]
    assert l_beta["bound_2sigma"] == pytest.approx(2 * l_beta["std"])
    assert l_beta["change"] == pytest.approx(l_beta["estimate"] - l_beta["initial"])
    assert l_beta["std"] >= l_beta["cramer_rao"]  # corrected for colored residuals
    assert data["outputs"] == ["beta_deg", "p_dps", "r_dps"]
    assert data["converged"] is True and data["frames"] == 480 and data["excluded"] == 4
    assert data["correlation"]["L_beta"]["L_beta"] == pytest.approx(1.0)


def test_table_marks_the_derivatives_that_moved(fig7_identified: Estimate) -> None:
    text = fig7_identified.render(width=120)
    assert "converged" in text and "residual rms: beta_deg" in text
    rows = {line.split()[1]: line for line in text.splitlines() if line.startswith("│")}
    for name in fig7_identified.names:
        assert ("<<" in rows[name]) == (name in {"L_beta", "N_beta", "N_r"}), rows[name]


def test_moved_needs_significance_and_size(fig7_identified: Estimate) -> None:
    # Everything significant at a 0 % threshold that cleared its 2-sigma bound; nothing at 200 %.
    significant = {
        n for n in fig7_identified.names
        if abs(fig7_identified.change(n)) > fig7_identified.bound_2sigma(n)
    }  # fmt: skip
    assert set(fig7_identified.moved(relative=0.0)) == significant
    assert fig7_identified.moved(relative=2.0) == ()


def _estimate(
    values: dict[str, float], initial: dict[str, float], std: dict[str, float]
) -> Estimate:
    names = tuple(values)
    return Estimate(
        names=names, values=values, initial=initial, std=std, cramer_rao=std,
        correlation={a: {b: float(a == b) for b in names} for a in names},
        converged=True, iterations=3, cost=1.0, outputs=("p_dps",), residual_rms={"p_dps": 0.1},
        biases=[], initial_states=[], records=("r",), frames=100, excluded=0, stabilized=False,
    )  # fmt: skip


def test_a_poorly_determined_derivative_is_never_called_wrong() -> None:
    # L_p: changed by 0.9 against a 2-sigma bound of 0.4, yet its standard error (0.2) is
    # twice half its estimate (0.1): poorly determined. N_r: a change well determined.
    estimate = _estimate(
        values={"L_p": 0.1, "N_r": -2.0},
        initial={"L_p": 1.0, "N_r": -1.0},
        std={"L_p": 0.2, "N_r": 0.05},
    )
    assert 0.2 > 0.5 * 0.1  # the rule of the note (POORLY_DETERMINED = 0.5)
    assert estimate.poorly_determined() == ("L_p",)
    assert estimate.moved() == ("N_r",)
    assert estimate.verdict() == (
        "derivatives the flight says are wrong: N_r; poorly determined, not judged: L_p"
    )
    data = json.loads(estimate.to_json())
    assert data["moved"] == ["N_r"] and data["poorly_determined"] == ["L_p"]
    assert data["parameters"]["L_p"]["moved"] is False
