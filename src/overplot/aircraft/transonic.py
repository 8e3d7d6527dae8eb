"""The simulator's transonic truth: how the demo campaign's "real" airframe departs from the
model as Mach grows.

This is an assumption of the simulator, not data. The Stevens & Lewis tables have no Mach
dependence, so a model built from them (the model bank) predicts the same pitch
aerodynamics at every Mach; real aircraft approaching Mach 1 see their aerodynamic centre
move aft (the pitch stiffness ``Cm_alpha`` grows more negative) and their pitch damping
change as shocks form on the wing. The demo campaign's simulator flies the airframe with that
shift so that flight departs from prediction as the envelope is expanded, as it would in a
real campaign; ``overplot models build`` never sees it.

The law, with ``s = max(M - onset_mach, 0) / (full_mach - onset_mach)``::

    aerodynamic centre aft, fraction of the chord:  dx_ac(M) = dx_ac_at_full * s**2
    pitch damping coefficient, per rad:              dCmq(M)  = dcmq_at_full  * s**2

Zero, with zero slope, at and below the onset Mach (the shift starts smoothly), the named
value at ``full_mach``, growing on past it. In the airframe's moment equation (the kernel's
``cm += cz * (xcgr - xcg)`` CG transfer) the centre moving aft by ``dx_ac`` is
``cm += cz * dx_ac``, so ``dCm_alpha = Cz_alpha * dx_ac``; ``Cmq`` enters as
``cm += (cbar q / 2 vt) * Cmq``. Mach is the model's own air-data Mach (``atmosphere.adc``).
"""

from __future__ import annotations

from dataclasses import dataclass

from overplot.errors import AircraftError


@dataclass(frozen=True)
class TransonicLaw:
    """A shift of the pitch aerodynamic centre and ``Cmq``, each as ``s**2`` past
    ``onset_mach`` (the module docstring); the zero law is the textbook airframe."""

    onset_mach: float = 0.6
    full_mach: float = 0.9
    dx_ac_at_full: float = 0.0
    dcmq_at_full: float = 0.0

    def __post_init__(self) -> None:
        if not self.full_mach > self.onset_mach:
            raise AircraftError(
                f"the transonic law's full_mach ({self.full_mach}) must exceed its onset_mach "
                f"({self.onset_mach})"
            )

    @property
    def per_mach(self) -> float:
        """``1 / (full_mach - onset_mach)``: how ``s`` grows per unit Mach."""
        return 1.0 / (self.full_mach - self.onset_mach)

    def shape(self, mach: float) -> float:
        """``s**2`` at ``mach``: 0 below the onset, 1 at ``full_mach``."""
        s = max(mach - self.onset_mach, 0.0) * self.per_mach
        return s * s

    def dx_ac(self, mach: float) -> float:
        """How far aft the pitch aerodynamic centre has moved, fraction of the chord."""
        return self.dx_ac_at_full * self.shape(mach)

    def dcmq(self, mach: float) -> float:
        """The change of the pitch damping coefficient ``Cmq``, per rad."""
        return self.dcmq_at_full * self.shape(mach)


NO_SHIFT = TransonicLaw()
"""The textbook airframe: every model of the bank."""

DEMO_TRANSONIC = TransonicLaw(onset_mach=0.6, full_mach=0.9, dx_ac_at_full=0.06, dcmq_at_full=3.0)
"""The demo campaign's simulator truth: by Mach 0.9 the aerodynamic centre is 6 % of the
chord aft (stiffer in pitch) and ``Cmq`` 3 per rad less negative (less damped): the
short period, flown, grows faster and less damped than the model predicts."""
