"""Two ``score_spans`` results held equal: the same spans, sources and channels in the same
order, every figure within 1e-9 (the batch kernels sum in another order than numpy), every
verdict, flag and count the same."""

import math

from overplot.compare.metrics import Agreement

Scores = list[dict[str, dict[str, Agreement]]]


def assert_same_scores(want: Scores, got: Scores, *, unjudged: tuple[str, ...] = ()) -> None:
    """``unjudged``: fields left out (where the reference's own answer is a tie)."""
    assert [{s: list(per) for s, per in w.items()} for w in want] == [
        {s: list(per) for s, per in g.items()} for g in got
    ]
    for w, g in zip(want, got, strict=True):
        for s in w:
            for c in w[s]:
                a, b = w[s][c].to_dict(), g[s][c].to_dict()
                for key, x in a.items():
                    y = b[key]
                    if key in unjudged:
                        continue
                    if isinstance(x, float):
                        assert (math.isnan(x) and math.isnan(y)) or math.isclose(
                            x, y, rel_tol=1e-9, abs_tol=1e-12
                        ), (s, c, key, x, y)
                    else:
                        assert x == y, (s, c, key, x, y)
