"""Hard copies: the PDF of every maneuver, with its quick-look page."""
