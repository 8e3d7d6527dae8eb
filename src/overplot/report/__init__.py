"""Hard copies: the PDF of every maneuver, with its quick-look page.

``maneuver`` (the record a hard copy shows, from a live maneuver or a recording),
``summary_page``, ``quicklook_page`` (with ``quick_look``, the quick look as data, and
``quicklook_plots``, its pictures), ``time_history``, ``events`` (the pages), ``hard_copy``
(writing the PDF), ``style`` (colours and page size).
"""

from overplot.report.hard_copy import (
    hard_copy_name,
    session_name,
    write_hard_copies,
    write_hard_copy,
)
from overplot.report.maneuver import ManeuverRecord, from_recording, from_result, verdicts
from overplot.report.quicklook_page import quick_look, quick_look_lines

__all__ = [
    "ManeuverRecord",
    "from_recording",
    "from_result",
    "hard_copy_name",
    "quick_look",
    "quick_look_lines",
    "session_name",
    "verdicts",
    "write_hard_copies",
    "write_hard_copy",
]
