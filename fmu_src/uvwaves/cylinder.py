"""The paper's model check (Section III-B, Figure 3): a fixed cylinder in a wave.

A circular cylinder of radius ``a`` with its axis along ``i2`` is held fixed
with its centre at depth ``h`` in a deep-water plane progressive wave. Two
forces per unit length are compared (docs/theory.rst §8):

* the **exact** potential-flow force: the incident complex potential
  ``f(zeta, t) = -i (A omega/k) exp(i(k zeta - omega t + eps))`` with
  ``zeta = x + i z`` (z down), the Milne-Thomson circle theorem for the
  cylinder, and the full unsteady Bernoulli pressure
  ``p = -rho (Re dW/dt + |dW/dzeta|^2 / 2)`` integrated over the surface;
* the **model** force: eq. (3) for the body held at rest, as evaluated by
  :class:`~uvwaves.dynamics.VehicleModel` with the 2-D mass properties
  ``m = m_a = rho pi a^2`` per unit length.

The oscillating (first-harmonic) forces agree for every ``k a``; the steady
vertical force of the model differs from the exact one by the factor
``k a / I1(2 k a)``.
"""

import dataclasses
import math

import numpy as np
from scipy.special import iv

from .dynamics import STATE_SIZE, VehicleModel
from .validation import require_positive
from .waves import GRAVITY, Seaway

__all__ = ["CylinderInWave"]


@dataclasses.dataclass(frozen=True)
class CylinderInWave:
    """A fixed circular cylinder in a plane progressive wave.

    Parameters
    ----------
    radius : float
        ``a`` [m].
    depth : float
        Depth ``h`` of the cylinder axis [m]; must exceed ``radius``.
    amplitude : float
        Wave amplitude ``A`` [m].
    frequency : float
        Wave frequency ``omega`` [rad/s].
    rho : float
        Density [kg/m^3].
    phase : float
        Wave phase ``eps`` [rad].
    gravity : float
        ``g`` [m/s^2].
    n_points : int
        Quadrature points on the surface (the trapezoidal rule is
        spectrally accurate for this periodic integrand).
    """

    radius: float = 0.1
    depth: float = 2.0
    amplitude: float = 0.5
    frequency: float = 1.0
    rho: float = 1025.0
    phase: float = 0.0
    gravity: float = GRAVITY
    n_points: int = 256

    def __post_init__(self):
        for name in ("radius", "depth", "amplitude", "frequency", "rho", "gravity"):
            require_positive(name, getattr(self, name))
        if self.depth <= self.radius:
            raise ValueError(f"parameter 'depth' = {self.depth!r} is not allowed: "
                             f"must exceed radius = {self.radius!r}")

    @property
    def wavenumber(self):
        """Deep-water ``k = omega^2 / g`` [rad/m]."""
        return self.frequency**2 / self.gravity

    @property
    def seaway(self):
        """The incident wave as a :class:`~uvwaves.waves.Seaway`."""
        return Seaway.regular(self.amplitude, self.frequency, self.phase,
                              gravity=self.gravity)

    def exact_force(self, t):
        """Exact force per unit length ``(F_x, F_z)`` [N/m] at time ``t`` [s]."""
        a, k, omega = self.radius, self.wavenumber, self.frequency
        angle = 2.0 * math.pi * np.arange(self.n_points) / self.n_points
        offset = a * np.exp(1j * angle)                  # zeta' on the surface
        centre = 1j * self.depth
        # On the circle the image point zeta_c + a^2/conj(zeta') is the point itself.
        wave = np.exp(1j * (k * (centre + offset) - omega * t + self.phase))
        slope = self.amplitude * omega * wave            # f'(zeta)
        rate = -self.amplitude * omega**2 / k * wave     # df/dt
        complex_velocity = slope - (a * a / offset**2) * np.conj(slope)
        potential_rate = (rate + np.conj(rate)).real
        pressure = -self.rho * (potential_rate + 0.5 * np.abs(complex_velocity)**2)
        force = -np.sum(pressure * np.exp(1j * angle)) * a * (2.0 * math.pi / self.n_points)
        return np.array((force.real, force.imag))

    def model(self):
        """The 2-D body as a :class:`~uvwaves.dynamics.VehicleModel` (per metre)."""
        mass = self.rho * math.pi * self.radius**2
        # Only the x-z translational terms matter; the others just keep M invertible.
        body = np.diag((mass, mass, mass, 1.0, 1.0, 1.0))
        fluid = np.diag((mass, mass, mass, 0.0, 0.0, 0.0))
        return VehicleModel(mass, body, fluid)

    def model_force(self, t, model=None, seaway=None):
        """Model force per unit length ``(F_x, F_z)`` [N/m] at time ``t`` [s].

        The hydrodynamic force on the body held at rest is ``M nu_dot`` of
        eq. (3) evaluated with ``nu = 0`` and no other forces.
        """
        model = self.model() if model is None else model
        seaway = self.seaway if seaway is None else seaway
        state = np.zeros(STATE_SIZE)
        state[2] = self.depth
        state[3] = 1.0
        acceleration = model.derivative(t, state, seaway)[7:13]
        force = model.mass_matrix @ acceleration
        return np.array((force[0], force[2]))

    def time_series(self, n_periods=2.0, n_samples=200):
        """Times [s] and both forces [N/m], shape (n,), (n, 2), (n, 2)."""
        period = 2.0 * math.pi / self.frequency
        times = np.linspace(0.0, n_periods * period, n_samples)
        model, seaway = self.model(), self.seaway
        exact = np.array([self.exact_force(t) for t in times])
        predicted = np.array([self.model_force(t, model, seaway) for t in times])
        return times, exact, predicted

    def harmonics(self, n_samples=64):
        """Mean and first-harmonic complex amplitude of both forces.

        Returns a dict with keys ``"exact"`` and ``"model"``, each holding
        ``(mean, first)``: ``mean`` (shape (2,)) [N/m] and ``first`` (shape
        (2,), complex) with ``F(t) = mean + Re(first e^{i omega t}) + ...``
        (higher harmonics omitted).
        """
        period = 2.0 * math.pi / self.frequency
        times = period * np.arange(n_samples) / n_samples
        model, seaway = self.model(), self.seaway
        results = {}
        for name, force in (("exact", self.exact_force),
                            ("model", lambda t: self.model_force(t, model, seaway))):
            samples = np.array([force(t) for t in times])
            spectrum = np.fft.fft(samples, axis=0) / n_samples
            results[name] = (spectrum[0].real, 2.0 * spectrum[1])
        return results

    def mean_force_ratio(self):
        """Closed-form ratio of model to exact mean vertical force, ``ka / I1(2ka)``."""
        ka = self.wavenumber * self.radius
        return ka / float(iv(1, 2.0 * ka))

    def exact_mean_vertical_force(self):
        """``-2 rho pi a A^2 omega^2 e^{-2kh} I1(2ka)`` [N/m]."""
        k = self.wavenumber
        return (-2.0 * self.rho * math.pi * self.radius * self.amplitude**2
                * self.frequency**2 * math.exp(-2.0 * k * self.depth)
                * float(iv(1, 2.0 * k * self.radius)))
