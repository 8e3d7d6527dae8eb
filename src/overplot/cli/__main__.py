"""``python -m overplot.cli``: the same as the ``overplot`` command."""

from overplot.cli import main

main()
