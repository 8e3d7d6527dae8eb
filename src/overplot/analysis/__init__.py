"""Quick-look analysis: frequency and damping, output-error estimation of derivatives.

Modules, one concept each (docs/identification.md shows them at work):

- ``records``: a maneuver's perturbation time histories (``Record``), from flight data read
  by the telemetry readers (``telemetry.sources``) or from channel histories;
- ``outliers``: spikes found and excluded;
- ``hold``: the triangle hold (inputs joined linearly between samples);
- ``modes``, ``quicklook``: frequency and damping per source, per axis;
- ``airframe``: the continuous surface-driven model of a card's test point and axis;
- ``parameters``, ``response``, ``output_error``, ``estimate``: output-error estimation of
  named derivatives (Klein & Morelli 2006, ch. 6) and its result;
- ``card_update``: the updated model and card;
- ``prediction``: Theil's U of a model on another record;
- ``windows``: where a recording's maneuvers are;
- ``identify``: the one call behind ``overplot identify``.
"""
