"""Vehicle parameters: the paper's Table I and the choices it leaves open.

:class:`VehicleParameters` holds every number that defines the vehicle, with
the paper's values as defaults. Where the paper is silent (PHYSICS.md §9)
the choice is a documented field rather than a hidden constant:

* ``reference_area`` - lift/drag reference area; ``None`` is the frontal
  area ``pi b c`` (PHYSICS.md §6.2, cruise speed 2.34 m/s at 50 N);
* ``coefficient_angle_unit`` - ``"rad"``: ``cd1`` per rad^2 and ``cl_alpha``
  per rad (PHYSICS.md §6.1); ``"deg"`` reads them per degree;
* ``neutral_buoyancy`` - ``True``: buoyancy equals weight, so gravity and
  buoyancy only make the restoring moment (PHYSICS.md §1.4); ``False``:
  buoyancy is ``rho V g`` of the ellipsoid;
* ``inertia_reference`` - ``"cm"``: uniform-ellipsoid inertia about the
  CM, shifted to the CB by the parallel-axis theorem (PHYSICS.md §5);
  ``"cb"``: the uniform values taken about the CB;
* ``heave_fin_sign`` - ``+1``: heave fin force ``+tau_theta/r_sp``, the
  sign consistent with stern planes aft of the CB; ``-1``: the sign as
  printed in eq. (9) (PHYSICS.md §7.2).
"""

import dataclasses
import math

from .validation import (require_choice, require_finite, require_nonnegative,
                         require_positive)

__all__ = ["VehicleParameters"]


@dataclasses.dataclass(frozen=True)
class VehicleParameters:
    """The ellipsoidal, bottom-heavy vehicle of Battista & Woolsey, Table I.

    Parameters
    ----------
    mass : float
        Vehicle mass ``m`` [kg].
    length, beam, draft : float
        Hull length ``L``, beam ``B`` and draft ``D`` [m]; the semi-axes are
        ``(L/2, B/2, D/2)``.
    rho : float
        Water density ``rho`` [kg/m^3] (the paper gives none; sea water).
    g : float
        Gravitational acceleration [m/s^2].
    r_cm : float
        Distance of the CM below the CB along ``b3`` [m] (bottom-heaviness).
    r_sp : float
        Moment arm of the stern planes behind the CB [m].
    cd0, cd1, cl_alpha : float
        Parasite drag, induced drag and lift-curve slope [-] (see
        ``coefficient_angle_unit``).
    roll_damping, pitch_damping, yaw_damping : float
        Linear rotational damping coefficients [N m s].
    fin_moment_limit : float
        Saturation of the commanded stern-plane moments [N m].
    reference_area : float or None
        Lift/drag reference area ``S`` [m^2]; ``None`` is ``pi B D / 4``.
    coefficient_angle_unit : {"rad", "deg"}
        Angle unit in which ``cd1`` and ``cl_alpha`` are given.
    neutral_buoyancy : bool
        Buoyancy equal to weight (``True``) or ``rho V g`` (``False``).
    inertia_reference : {"cm", "cb"}
        Point about which the uniform-ellipsoid inertia is taken.
    heave_fin_sign : {1, -1}
        Sign of the heave fin force ``heave_fin_sign * tau_theta / r_sp``.
    """

    mass: float = 88.7
    length: float = 2.0
    beam: float = 0.27
    draft: float = 0.30
    rho: float = 1025.0
    g: float = 9.81
    r_cm: float = 0.04
    r_sp: float = 0.8
    cd0: float = 0.28
    cd1: float = 0.0056
    cl_alpha: float = 0.15
    roll_damping: float = 0.1
    pitch_damping: float = 0.1
    yaw_damping: float = 0.1
    fin_moment_limit: float = 69.6
    reference_area: float | None = None
    coefficient_angle_unit: str = "rad"
    neutral_buoyancy: bool = True
    inertia_reference: str = "cm"
    heave_fin_sign: int = 1

    def __post_init__(self):
        for name in ("mass", "length", "beam", "draft", "rho", "r_sp"):
            require_positive(name, getattr(self, name))
        for name in ("g", "cd0", "cd1", "roll_damping", "pitch_damping",
                     "yaw_damping", "fin_moment_limit"):
            require_nonnegative(name, getattr(self, name))
        require_finite("r_cm", self.r_cm)
        require_finite("cl_alpha", self.cl_alpha)
        if self.reference_area is not None:
            require_positive("reference_area", self.reference_area)
        require_choice("coefficient_angle_unit", self.coefficient_angle_unit,
                       ("rad", "deg"))
        require_choice("neutral_buoyancy", self.neutral_buoyancy, (True, False))
        require_choice("inertia_reference", self.inertia_reference, ("cm", "cb"))
        require_choice("heave_fin_sign", self.heave_fin_sign, (1, -1))
        if abs(self.r_cm) >= 0.5 * self.draft:
            raise ValueError(f"parameter 'r_cm' = {self.r_cm!r} is not allowed: "
                             f"the CM must lie inside the hull, |r_cm| < draft/2 = "
                             f"{0.5 * self.draft!r}")

    @property
    def semi_axes(self):
        """``(a, b, c) = (L/2, B/2, D/2)`` [m]."""
        return 0.5 * self.length, 0.5 * self.beam, 0.5 * self.draft

    @property
    def volume(self):
        """Displaced volume ``V = 4/3 pi a b c`` [m^3]."""
        a, b, c = self.semi_axes
        return 4.0 / 3.0 * math.pi * a * b * c

    @property
    def lift_drag_area(self):
        """The lift/drag reference area ``S`` in use [m^2]."""
        if self.reference_area is not None:
            return float(self.reference_area)
        _, b, c = self.semi_axes
        return math.pi * b * c

    def replace(self, **changes):
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)
