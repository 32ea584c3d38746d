"""Linear ocean waves: plane progressive waves, their superposition, spectra.

Conventions (docs/theory.rst §0, §2): inertial axes are NED-like with ``z``
pointing **down**, so ``z`` is depth below the mean free surface. A wave
component ``i`` has amplitude ``A_i`` [m], angular frequency ``omega_i``
[rad/s], wavenumber ``k_i`` [rad/m], phase ``epsilon_i`` [rad] and heading
``beta_i`` [rad] (propagation direction measured from ``i1`` towards ``i2``).
Its phase is

    theta_i = k_i (x cos beta_i + y sin beta_i) - omega_i t + epsilon_i

and, in deep water, its velocity is the paper's eq. (5) turned to the
heading:

    V = A omega e^{-k z} (cos theta cos beta, cos theta sin beta, -sin theta).

The free-surface elevation ``eta = A cos theta`` is positive **up** (the
surface lies at ``z = -eta``). Finite water depth ``h`` (bottom at
``z = +h``) uses the tanh dispersion relation and cosh kinematics
(docs/theory.rst §2.3).

The :class:`Seaway` evaluates the sum over components with one vectorised
pass per call; :meth:`Seaway.kinematics` returns velocity, velocity gradient
and local acceleration together because the equations of motion need all
three at every evaluation.
"""

import dataclasses
import functools
import math

import numpy as np

from .validation import (ANGLES, ParameterSet, one_of, parameter, require_finite,
                         require_integer, require_less, require_nonnegative, require_positive,
                         up_to, whole, within)

__all__ = [
    "GRAVITY", "PM_ALPHA", "PM_BETA", "pierson_moskowitz",
    "pierson_moskowitz_significant_wave_height",
    "pierson_moskowitz_peak_frequency", "jonswap", "spreading_density",
    "wavenumber", "Seaway", "MAX_WAVES", "POSITION_RANGE", "CALM", "REGULAR",
    "PIERSON_MOSKOWITZ", "JONSWAP", "SeawayParameters",
    "MAX_WAVE_FREQUENCY", "WAVE_HEIGHTS", "WAVE_FREQUENCIES", "WIND_SPEEDS", "WAVE_PERIODS",
    "WATER_DEPTHS", "CURRENT_SPEEDS",
]

#: The wave models by number (the plant FMU's ``wave_model``).
CALM, REGULAR, PIERSON_MOSKOWITZ, JONSWAP = 0, 1, 2, 3

#: Standard gravity used throughout [m/s^2] (docs/theory.rst uses 9.81).
GRAVITY = 9.81
#: Phillips constant of the Pierson-Moskowitz spectrum, eq. (6) [-].
PM_ALPHA = 8.1e-3
#: Shape constant of the Pierson-Moskowitz spectrum, eq. (6) [-].
PM_BETA = 0.74
#: Most components a spectral seaway takes. Its cost grows with them (about
#: 20 ns and 200 bytes each per co-simulation step); past some thousands the
#: statistics of a seaway no longer change, and a mistyped count must not take
#: a host's memory or time.
MAX_WAVES = 20_000
#: The highest wave frequency a seaway takes [rad/s]: a wavelength of 15 cm in
#: deep water, far above any wave that moves a vehicle (and a bound that keeps
#: a spectral band's components finite).
MAX_WAVE_FREQUENCY = 20.0
#: Largest horizontal distance from the origin [m] at which the wave phases
#: ``k x - omega t`` keep their precision: at 1e6 m they are about 4e5 rad for
#: the shortest waves of the paper's band, known to 1e-10 rad; far beyond they
#: carry no digit at all (at 1e16 m, one rounding step of x exceeds a wavelength).
POSITION_RANGE = 1.0e6


def pierson_moskowitz(omega, wind_speed, gravity=GRAVITY):
    """Pierson-Moskowitz spectral density, the paper's eq. (6).

    Parameters
    ----------
    omega : array_like
        Angular frequency ``omega`` [rad/s], > 0.
    wind_speed : float
        Wind speed ``U`` at 19.5 m above the sea [m/s], >= 0.
    gravity : float, optional
        Gravitational acceleration ``g`` [m/s^2].

    Returns
    -------
    ndarray
        ``S(omega) = alpha g^2 / omega^5 exp(-beta (g / (U omega))^4)``
        [m^2 s], with ``alpha = 8.1e-3`` and ``beta = 0.74``. Zero for
        ``U = 0`` (no wind, no sea).
    """
    wind_speed = require_nonnegative("wind_speed", wind_speed)
    omega = np.asarray(omega, dtype=float)
    if np.any(omega <= 0.0):
        raise ValueError(f"parameter 'omega' = {omega!r} is not allowed: "
                         "every frequency must be > 0 rad/s")
    if wind_speed == 0.0:
        return np.zeros_like(omega)
    return (PM_ALPHA * gravity**2 / omega**5
            * np.exp(-PM_BETA * (gravity / (wind_speed * omega))**4))


def pierson_moskowitz_significant_wave_height(wind_speed, gravity=GRAVITY):
    """Closed-form ``H_s = 4 sqrt(m0) = 2 sqrt(alpha/beta) U^2/g`` [m]."""
    wind_speed = require_nonnegative("wind_speed", wind_speed)
    return 2.0 * math.sqrt(PM_ALPHA / PM_BETA) * wind_speed**2 / gravity


def pierson_moskowitz_peak_frequency(wind_speed, gravity=GRAVITY):
    """Closed-form peak frequency ``omega_p = (4 beta/5)^(1/4) g/U`` [rad/s]."""
    wind_speed = require_positive("wind_speed", wind_speed)
    return (0.8 * PM_BETA)**0.25 * gravity / wind_speed


def jonswap(omega, significant_wave_height, peak_period, gamma=3.3):
    """JONSWAP spectral density in the DNV-RP-C205 form.

    ``S = A_gamma 5/16 H_s^2 omega_p^4 omega^-5 exp(-5/4 (omega_p/omega)^4)
    gamma^exp(-(omega - omega_p)^2 / (2 sigma^2 omega_p^2))`` with
    ``omega_p = 2 pi / T_p``, ``sigma = 0.07`` below and ``0.09`` above the
    peak and the normalisation ``A_gamma = 1 - 0.287 ln gamma``. For
    ``gamma = 1`` this is exactly the Pierson-Moskowitz spectrum with the
    same ``H_s`` and ``T_p``.

    Parameters
    ----------
    omega : array_like
        Angular frequency [rad/s], > 0.
    significant_wave_height : float
        ``H_s`` [m], >= 0.
    peak_period : float
        ``T_p`` [s], > 0.
    gamma : float, optional
        Peak enhancement factor ``gamma`` [-], in [1, 7].

    Returns
    -------
    ndarray
        ``S(omega)`` [m^2 s].
    """
    significant_wave_height = require_nonnegative("significant_wave_height",
                                                  significant_wave_height)
    peak_period = require_positive("peak_period", peak_period)
    gamma = require_finite("jonswap_gamma", gamma)
    if not 1.0 <= gamma <= 7.0:
        raise ValueError(f"parameter 'jonswap_gamma' = {gamma!r} is not allowed: "
                         "must lie in [1, 7]")
    omega = np.asarray(omega, dtype=float)
    if np.any(omega <= 0.0):
        raise ValueError(f"parameter 'omega' = {omega!r} is not allowed: "
                         "every frequency must be > 0 rad/s")
    omega_p = 2.0 * math.pi / peak_period
    sigma = np.where(omega <= omega_p, 0.07, 0.09)
    peak = gamma ** np.exp(-((omega - omega_p)**2) / (2.0 * sigma**2 * omega_p**2))
    return ((1.0 - 0.287 * math.log(gamma)) * 5.0 / 16.0
            * significant_wave_height**2 * omega_p**4 / omega**5
            * np.exp(-1.25 * (omega_p / omega)**4) * peak)


def spreading_density(angle, spreading_exponent):
    """Cosine-2s directional spreading function ``D(angle)`` [1/rad].

    ``D = G(s) cos^(2s)(angle/2)`` on ``[-pi, pi]`` with
    ``G(s) = 2^(2s-1) Gamma(s+1)^2 / (pi Gamma(2s+1))`` so that it
    integrates to one. ``angle`` is measured from the mean heading.
    """
    s = require_positive("spreading_exponent", spreading_exponent)
    log_norm = ((2.0 * s - 1.0) * math.log(2.0) + 2.0 * math.lgamma(s + 1.0)
                - math.log(math.pi) - math.lgamma(2.0 * s + 1.0))
    angle = np.asarray(angle, dtype=float)
    return math.exp(log_norm) * np.abs(np.cos(0.5 * angle))**(2.0 * s)


def _sample_spreading(uniform, spreading_exponent):
    """Headings relative to the mean, drawn from D by its inverse CDF."""
    grid = np.linspace(-math.pi, math.pi, 8193)
    density = spreading_density(grid, spreading_exponent)
    cdf = np.concatenate(([0.0], np.cumsum(0.5 * (density[1:] + density[:-1])
                                           * np.diff(grid))))
    cdf /= cdf[-1]
    return np.interp(uniform, cdf, grid)


def _tanh(values):
    """libm's tanh of each value. numpy's own (SIMD) tanh differs from it in
    the last bit, and by CPU; libm's is what the compiled seaway synthesis
    (uvwaves.kernel.synthesis) calls, so both give the same wavenumbers."""
    return np.array([math.tanh(value) for value in np.ravel(values)]).reshape(np.shape(values))


def wavenumber(omega, water_depth=math.inf, gravity=GRAVITY):
    """Solve the linear dispersion relation ``omega^2 = g k tanh(k h)``.

    Parameters
    ----------
    omega : array_like
        Angular frequency [rad/s], > 0.
    water_depth : float, optional
        ``h`` [m]; ``inf`` (default) gives deep water, ``k = omega^2/g``.
    gravity : float, optional
        ``g`` [m/s^2].

    Returns
    -------
    ndarray
        Wavenumber ``k`` [rad/m], to machine precision.
    """
    omega = np.asarray(omega, dtype=float)
    deep = omega**2 / gravity
    if math.isinf(water_depth):
        return deep
    kh0 = deep * water_depth
    # Fenton's explicit approximation, then Newton on f(kh) = kh tanh(kh) - kh0.
    kh = kh0 / _tanh(kh0**0.75)**(2.0 / 3.0)
    for _ in range(50):
        tanh = _tanh(kh)
        residual = kh * tanh - kh0
        step = residual / (tanh + kh * (1.0 - tanh**2))
        kh = kh - step
        if np.all(np.abs(step) <= 1e-15 * kh):
            break
    return kh / water_depth


class Seaway:
    """A sum of linear plane progressive waves (paper eqs. 5 and 7).

    Parameters
    ----------
    amplitude, frequency, phase, heading : array_like
        Per-component amplitude ``A_i`` [m] (>= 0), angular frequency
        ``omega_i`` [rad/s] (> 0), phase ``epsilon_i`` [rad] and heading
        ``beta_i`` [rad]; all of one length ``N`` (``N = 0`` is calm water).
    water_depth : float, optional
        Depth of the flat bottom ``h`` [m]; ``inf`` (default) is deep water.
    gravity : float, optional
        ``g`` [m/s^2].
    current_speed, current_direction : float, optional
        A uniform ocean current ``U`` [m/s] (>= 0) flowing towards
        ``current_direction`` [rad] (from ``i1`` towards ``i2``, as the wave
        headings). The waves are those of the current's frame: each
        component's ``frequency`` is its intrinsic one (the dispersion
        relation's), and it is seen at the absolute frequency
        ``omega_i + k_i . U`` (:attr:`absolute_frequency`; docs/theory.rst §13).

    Notes
    -----
    Use the constructors :meth:`calm`, :meth:`regular`,
    :meth:`pierson_moskowitz`, :meth:`jonswap` or :meth:`from_spectrum`, and
    :meth:`with_current`. Positions ``X = (x, y, z)`` are inertial NED [m]
    with ``z`` down; all returned vectors are in inertial components.
    """

    def __init__(self, amplitude, frequency, phase, heading,
                 water_depth=math.inf, gravity=GRAVITY, current_speed=0.0, current_direction=0.0,
                 current_bottom_speed=None, current_shear_depth=0.0):
        self.amplitude = np.array(amplitude, dtype=float).reshape(-1)
        self.frequency = np.array(frequency, dtype=float).reshape(-1)
        self.phase = np.array(phase, dtype=float).reshape(-1)
        self.heading = np.array(heading, dtype=float).reshape(-1)
        n = self.amplitude.size
        for name in ("frequency", "phase", "heading"):
            if getattr(self, name).size != n:
                raise ValueError(f"parameter '{name}' has {getattr(self, name).size} "
                                 f"components, but 'amplitude' has {n}: lengths must agree")
        for name in ("amplitude", "frequency", "phase", "heading"):
            values = getattr(self, name)
            if not np.all(np.isfinite(values)):
                raise ValueError(f"parameter '{name}' = {values!r} is not allowed: "
                                 "every component must be finite")
        if np.any(self.amplitude < 0.0):
            raise ValueError(f"parameter 'amplitude' = {self.amplitude!r} is not allowed: "
                             "every component must be >= 0 m")
        if np.any(self.frequency <= 0.0):
            raise ValueError(f"parameter 'frequency' = {self.frequency!r} is not allowed: "
                             "every component must be > 0 rad/s")
        self.water_depth = float(water_depth)
        if not (math.isinf(self.water_depth) and self.water_depth > 0.0):
            self.water_depth = require_positive("water_depth", water_depth)
        self.gravity = require_positive("g", gravity)
        self.wavenumber = wavenumber(self.frequency, self.water_depth, self.gravity)
        self.current_speed = require_nonnegative("current_speed", current_speed)
        self.current_direction = require_finite("current_direction", current_direction)
        bottom = (self.current_speed if current_bottom_speed is None else
                  require_nonnegative("current_bottom_speed", current_bottom_speed))
        self.current_shear_depth = require_nonnegative("current_shear_depth", current_shear_depth)
        cosine, sine = math.cos(self.current_direction), math.sin(self.current_direction)
        #: the current's velocity at the surface [m/s], inertial (horizontal)
        self.current = np.array((self.current_speed * cosine, self.current_speed * sine, 0.0))
        #: its change from the surface to current_shear_depth [m/s] (a linear shear)
        self.current_change = np.array(((bottom - self.current_speed) * cosine,
                                        (bottom - self.current_speed) * sine, 0.0))
        self._precompute()
        for array in (self.amplitude, self.frequency, self.phase, self.heading,
                      self.wavenumber, self.current, self.current_change,
                      self.absolute_frequency):
            array.flags.writeable = False
        #: The :class:`SeawayParameters` this seaway was made from (by their
        #: :meth:`~SeawayParameters.seaway`), or None: a plant of parameters
        #: then makes its arrays from them, as the plant FMU does.
        self.parameters = None

    def with_current(self, speed, direction, bottom_speed=None, shear_depth=0.0):
        """The same waves in a current of ``speed`` [m/s] at the surface flowing
        towards ``direction`` [rad], uniform, or (``shear_depth`` > 0 [m])
        changing linearly to ``bottom_speed`` [m/s] at that depth and uniform
        below (see the class's parameters)."""
        return type(self)(self.amplitude, self.frequency, self.phase, self.heading,
                          self.water_depth, self.gravity, speed, direction, bottom_speed,
                          shear_depth)

    def current_at(self, z):
        """The current at depth ``z`` [m]: its velocity (3,) [m/s] and its rate
        with depth ``(dV_x/dz, dV_y/dz)`` [1/s] (docs/theory.rst §13)."""
        depth = self.current_shear_depth
        if depth > 0.0 and z > 0.0:
            if z < depth:
                return (self.current + self.current_change * (z / depth),
                        self.current_change[:2] / depth)
            return self.current + self.current_change, np.zeros(2)
        return self.current, np.zeros(2)

    def _precompute(self):
        a, w, k = self.amplitude, self.frequency, self.wavenumber
        cb, sb = np.cos(self.heading), np.sin(self.heading)
        self._kx, self._ky = k * cb, k * sb
        #: each component's frequency seen from the ground, omega + k . U [rad/s]
        self.absolute_frequency = w + self._kx * self.current[0] + self._ky * self.current[1]
        # the velocity goes as the intrinsic frequency, its rate at a fixed
        # point as the absolute one
        a_omega, a_omega2, a_omega_k = a * w, a * w * self.absolute_frequency, a * w * k
        # Each output is a weighted sum over components of one of four
        # depth-phase products; one matrix per product keeps a call at four
        # matrix-vector products however many components there are.
        #   (horizontal decay) * cos theta -> V_x, V_y
        self._coef_hc = np.vstack((a_omega * cb, a_omega * sb))
        #   (vertical decay) * sin theta -> V_z
        self._coef_vs = -a_omega[None, :]
        #   (horizontal decay) * sin theta -> dV_x/dt, dV_y/dt, G_xx, G_xy, G_yy, G_zz
        self._coef_hs = np.vstack((a_omega2 * cb, a_omega2 * sb,
                                   -a_omega_k * cb * cb, -a_omega_k * cb * sb,
                                   -a_omega_k * sb * sb, a_omega_k))
        #   (vertical decay) * cos theta -> dV_z/dt, G_xz, G_yz
        self._coef_vc = np.vstack((a_omega2, -a_omega_k * cb, -a_omega_k * sb))
        if not math.isinf(self.water_depth):
            self._bottom_reflection = np.exp(-2.0 * k * self.water_depth)
            self._finite_norm = 1.0 / (1.0 - self._bottom_reflection)

    # ------------------------------------------------------------------
    # constructors
    @classmethod
    def calm(cls, water_depth=math.inf, gravity=GRAVITY):
        """Still water: no components."""
        return cls([], [], [], [], water_depth, gravity)

    @classmethod
    def regular(cls, amplitude, frequency, phase=0.0, heading=0.0,
                water_depth=math.inf, gravity=GRAVITY):
        """One plane progressive wave (the paper's Figure 7 case).

        Parameters
        ----------
        amplitude : float
            ``A`` [m], >= 0.
        frequency : float
            ``omega`` [rad/s], > 0.
        phase : float, optional
            ``epsilon`` [rad].
        heading : float, optional
            Propagation direction ``beta`` [rad] from ``i1`` towards ``i2``.
        """
        amplitude = require_nonnegative("wave_amplitude", amplitude)
        frequency = require_positive("wave_frequency", frequency)
        phase = require_finite("wave_phase", phase)
        heading = require_finite("wave_heading", heading)
        return cls([amplitude], [frequency], [phase], [heading], water_depth, gravity)

    @classmethod
    def from_spectrum(cls, spectrum, n_waves=15, omega_min=0.6, omega_max=2.0,
                      seed=0, heading=0.0, spreading_exponent=0.0,
                      water_depth=math.inf, gravity=GRAVITY):
        """Discretise a spectrum into ``n_waves`` components (paper eq. 7).

        The frequencies are ``linspace(omega_min, omega_max, n_waves)`` with
        the uniform rectangle width ``delta = (omega_max - omega_min) /
        (n_waves - 1)``, so ``A_i = sqrt(2 S(omega_i) delta)``. A single wave
        (``n_waves = 1``) sits at the band centre with the whole band as its
        width. Phases ``epsilon_i`` are uniform on ``[0, 2 pi)`` from
        ``numpy.random.default_rng(seed)``. With ``spreading_exponent = s > 0``
        each component's heading is drawn (after the phases, from the same
        generator) from the cos-2s distribution about ``heading``; ``s = 0``
        keeps every component at ``heading`` (unidirectional sea).

        Parameters
        ----------
        spectrum : callable
            ``S(omega)`` [m^2 s] for an array of frequencies [rad/s].
        n_waves : int
            Number of components ``N``, 1 to :data:`MAX_WAVES`.
        omega_min, omega_max : float
            Band edges [rad/s], ``0 < omega_min < omega_max``.
        seed : int
            Seed of the random phases (and headings), >= 0.
        heading : float
            Mean propagation direction [rad].
        spreading_exponent : float
            ``s`` of the cos-2s spreading [-], >= 0.
        """
        n_waves = require_integer("n_waves", n_waves, 1, MAX_WAVES)
        gravity = require_positive("g", gravity)
        omega_min = require_positive("omega_min", omega_min)
        omega_max = require_positive("omega_max", omega_max)
        require_less("omega_min", omega_min, "omega_max", omega_max)
        seed = require_integer("seed", seed, 0)
        heading = require_finite("wave_heading", heading)
        spreading_exponent = require_nonnegative("spreading_exponent",
                                                 spreading_exponent)
        if n_waves == 1:
            omega = np.array([0.5 * (omega_min + omega_max)])
            width = omega_max - omega_min
        else:
            omega = np.linspace(omega_min, omega_max, n_waves)
            width = (omega_max - omega_min) / (n_waves - 1)
        with np.errstate(all="ignore"):
            try:
                density = np.asarray(spectrum(omega), dtype=float)
            except OverflowError:
                density = np.full(n_waves, math.inf)
            amplitude = np.sqrt(2.0 * density * width)
        if not np.all(np.isfinite(amplitude)):
            where = float(omega[np.flatnonzero(~np.isfinite(amplitude))[0]])
            raise ValueError(f"parameter 'omega_min' = {omega_min!r} is not allowed with "
                             f"omega_max = {omega_max!r} and g = {gravity!r}: the spectrum or its "
                             f"components are not finite at omega = {where:.6g} rad/s")
        rng = np.random.default_rng(seed)
        phase = rng.uniform(0.0, 2.0 * math.pi, n_waves)
        if spreading_exponent > 0.0:
            headings = heading + _sample_spreading(rng.uniform(size=n_waves),
                                                   spreading_exponent)
        else:
            headings = np.full(n_waves, heading)
        return cls(amplitude, omega, phase, headings, water_depth, gravity)

    @classmethod
    def pierson_moskowitz(cls, wind_speed, n_waves=15, omega_min=0.6, omega_max=2.0,
                          seed=0, heading=0.0, spreading_exponent=0.0,
                          water_depth=math.inf, gravity=GRAVITY):
        """A natural seaway from the Pierson-Moskowitz spectrum (eqs. 6-7).

        The defaults are the paper's Figure 5/8 sea except for the phases,
        which the paper does not give: ``wind_speed = 10`` m/s gives
        ``H_s = 2.092`` m. See :meth:`from_spectrum` for the other parameters.
        """
        wind_speed = require_nonnegative("wind_speed", wind_speed)
        return cls.from_spectrum(
            lambda omega: pierson_moskowitz(omega, wind_speed, gravity),
            n_waves, omega_min, omega_max, seed, heading, spreading_exponent,
            water_depth, gravity)

    @classmethod
    def jonswap(cls, significant_wave_height, peak_period, gamma=3.3, n_waves=15,
                omega_min=0.6, omega_max=2.0, seed=0, heading=0.0,
                spreading_exponent=0.0, water_depth=math.inf, gravity=GRAVITY):
        """A seaway from the JONSWAP spectrum (see :func:`jonswap`)."""
        require_nonnegative("significant_wave_height", significant_wave_height)
        require_positive("peak_period", peak_period)
        return cls.from_spectrum(
            lambda omega: jonswap(omega, significant_wave_height, peak_period, gamma),
            n_waves, omega_min, omega_max, seed, heading, spreading_exponent,
            water_depth, gravity)

    # ------------------------------------------------------------------
    @property
    def n_waves(self):
        """Number of components ``N``."""
        return self.amplitude.size

    @property
    def significant_wave_height(self):
        """``H_s = 4 sqrt(sum A_i^2 / 2)`` of the discrete sea [m]."""
        return 4.0 * math.sqrt(0.5 * float(np.sum(self.amplitude**2)))

    def _phase(self, x, y, t):
        """Every component's phase at (x, y) [m] and t [s] (as arrays broadcast)."""
        return self._kx * x + self._ky * y - self.absolute_frequency * t + self.phase

    def _phase_and_decay(self, X, t):
        x, y, z = X
        theta = self._phase(x, y, t)
        if math.isinf(self.water_depth):
            horizontal = vertical = np.exp(-self.wavenumber * z)
        else:
            # cosh(k(h-z))/sinh(kh) and sinh(k(h-z))/sinh(kh), in a form that
            # cannot overflow for short waves in deep water.
            direct = np.exp(-self.wavenumber * z)
            image = self._bottom_reflection / direct
            horizontal = (direct + image) * self._finite_norm
            vertical = (direct - image) * self._finite_norm
        return np.cos(theta), np.sin(theta), horizontal, vertical

    def kinematics(self, X, t):
        """Velocity, velocity gradient and local acceleration at one point.

        Parameters
        ----------
        X : array_like, shape (3,)
            Inertial position (x, y, z) [m], z down.
        t : float
            Time [s].

        Returns
        -------
        velocity : ndarray, shape (3,)
            ``V_f`` [m/s].
        gradient : ndarray, shape (3, 3)
            ``G_ij = dV_i/dX_j`` [1/s]; symmetric and traceless.
        acceleration : ndarray, shape (3,)
            ``dV_f/dt`` at fixed X [m/s^2].
        """
        cos, sin, horizontal, vertical = self._phase_and_decay(X, t)
        v_xy = self._coef_hc @ (horizontal * cos)
        v_z = self._coef_vs @ (vertical * sin)
        hs = self._coef_hs @ (horizontal * sin)
        vc = self._coef_vc @ (vertical * cos)
        current, shear = self.current_at(X[2])
        velocity = np.array((v_xy[0] + current[0], v_xy[1] + current[1], v_z[0]))
        acceleration = np.array((hs[0], hs[1], vc[0]))
        # a sheared current is rotational: dV_x/dz gains its shear, dV_z/dx not
        gradient = np.array(((hs[2], hs[3], vc[1] + shear[0]),
                             (hs[3], hs[4], vc[2] + shear[1]),
                             (vc[1], vc[2], hs[5])))
        return velocity, gradient, acceleration

    def velocity(self, X, t):
        """Background flow velocity ``V_f(X, t)`` [m/s], inertial axes."""
        cos, sin, horizontal, vertical = self._phase_and_decay(X, t)
        v_xy = self._coef_hc @ (horizontal * cos)
        current, _ = self.current_at(X[2])
        return np.array((v_xy[0] + current[0], v_xy[1] + current[1],
                         (self._coef_vs @ (vertical * sin))[0]))

    def velocity_gradient(self, X, t):
        """Velocity gradient ``G = dV_f/dX`` [1/s], shape (3, 3)."""
        return self.kinematics(X, t)[1]

    def acceleration(self, X, t):
        """Local acceleration ``dV_f/dt`` at fixed ``X`` [m/s^2]."""
        return self.kinematics(X, t)[2]

    def potential(self, X, t):
        """Velocity potential ``phi`` with ``V_f = grad phi`` [m^2/s]."""
        # (A g/omega) cosh(k(h-z))/cosh(kh) equals (A omega/k) times the
        # horizontal decay by the dispersion relation, in any depth.
        if self.current_shear_depth > 0.0 and np.any(self.current_change != 0.0):
            raise ValueError("a sheared current is rotational: its flow has no potential")
        _, sin, horizontal, _ = self._phase_and_decay(X, t)
        return float(np.sum(self.amplitude * self.frequency / self.wavenumber
                            * horizontal * sin) + self.current[0] * X[0] + self.current[1] * X[1])

    def elevation(self, x, y, t):
        """Free-surface elevation ``eta`` [m], positive up.

        ``x`` and ``y`` [m] may be arrays of any broadcastable shapes; the
        result has their broadcast shape.
        """
        x = np.asarray(x, dtype=float)[..., None]
        y = np.asarray(y, dtype=float)[..., None]
        theta = self._phase(x, y, t)
        return np.sum(self.amplitude * np.cos(theta), axis=-1)

    def surface(self, x, y, t):
        """The free surface over one point: its elevation ``eta`` [m] and its
        slopes ``(d eta/dx, d eta/dy)`` [-] (for the hydrostatics of a hull
        at the surface, :mod:`uvwaves.hydrostatics`): the first three of
        :meth:`surface_motion`, as the kernel's ``surface``."""
        return self.surface_motion(x, y, t)[:3]

    def surface_motion(self, x, y, t):
        """:meth:`surface` and ``d eta/dt`` [m/s], how fast the surface rises
        there, from one evaluation of the phases (the near-surface added mass's
        rate, :meth:`~uvwaves.dynamics.VehicleModel.near_surface`)."""
        theta = self._phase(x, y, t)
        rise, fall = self.amplitude * np.cos(theta), self.amplitude * np.sin(theta)
        return (float(np.sum(rise)), -float(np.sum(self._kx * fall)),
                -float(np.sum(self._ky * fall)), float(np.sum(self.absolute_frequency * fall)))

    @functools.cached_property
    def highest_crest(self):
        """``sum(A)`` [m]: no crest rises higher."""
        return float(np.sum(self.amplitude))

    @functools.cached_property
    def steepest_slope(self):
        """``sum(A k)`` [-]: no slope of the surface is steeper."""
        return float(np.sum(self.amplitude * self.wavenumber))

    def __repr__(self):
        depth = "deep" if math.isinf(self.water_depth) else f"{self.water_depth} m"
        return (f"Seaway(n_waves={self.n_waves}, significant_wave_height="
                f"{self.significant_wave_height:.4g} m, water_depth={depth})")


#: The ranges of a seaway's quantities (the plant's parameters): the heights
#: and winds of the oceans' storms, the periods of their swells, their depths
#: and the fastest tidal streams.
WAVE_HEIGHTS = within(0.0, 30.0, "m")
WAVE_FREQUENCIES = up_to(MAX_WAVE_FREQUENCY, "rad/s")
WIND_SPEEDS = within(0.0, 40.0, "m/s")
WAVE_PERIODS = up_to(40.0, "s")
WATER_DEPTHS = within(0.0, 11000.0, "m")
CURRENT_SPEEDS = within(0.0, 10.0, "m/s")
# what each wave model reads (the others are not checked)
_REGULAR = ("wave_model", REGULAR)
_SPECTRAL = ("wave_model", PIERSON_MOSKOWITZ, JONSWAP)
_WAVY = ("wave_model", REGULAR, PIERSON_MOSKOWITZ, JONSWAP)


@dataclasses.dataclass(frozen=True)
class SeawayParameters(ParameterSet):
    """A seaway by the plant FMU's parameters (their names and ranges): the
    wave model and its numbers, the water depth and the current. The defaults
    are the paper's natural seaway (Pierson-Moskowitz at 10 m/s, 15 waves on
    [0.6, 2] rad/s); :meth:`seaway` makes it."""

    wave_model: int = parameter(
        PIERSON_MOSKOWITZ, "1", "Seaway: 0 calm, 1 regular wave, 2 Pierson-Moskowitz, 3 JONSWAP",
        one_of(CALM, REGULAR, PIERSON_MOSKOWITZ, JONSWAP), integer=True)
    wave_amplitude: float = parameter(0.7396, "m", "Regular wave: amplitude A",
                                      WAVE_HEIGHTS.only_when(*_REGULAR))
    wave_frequency: float = parameter(0.8603, "rad/s", "Regular wave: angular frequency omega",
                                      WAVE_FREQUENCIES.only_when(*_REGULAR))
    wave_phase: float = parameter(0.0, "rad", "Regular wave: phase epsilon",
                                  ANGLES.only_when(*_REGULAR))
    wave_heading: float = parameter(
        0.0, "rad", "Propagation direction of the waves (mean direction for a spread sea), from "
        "North towards East", ANGLES.only_when(*_WAVY))
    wind_speed: float = parameter(10.0, "m/s", "Pierson-Moskowitz: wind speed at 19.5 m",
                                  WIND_SPEEDS.only_when("wave_model", PIERSON_MOSKOWITZ))
    n_waves: int = parameter(15, "1", "Spectral seaways: number of wave components",
                             whole(1, MAX_WAVES).only_when(*_SPECTRAL), integer=True)
    omega_min: float = parameter(0.6, "rad/s", "Spectral seaways: lowest component frequency",
                                 WAVE_FREQUENCIES.only_when(*_SPECTRAL))
    omega_max: float = parameter(2.0, "rad/s", "Spectral seaways: highest component frequency",
                                 WAVE_FREQUENCIES.only_when(*_SPECTRAL))
    seed: int = parameter(0, "1", "Spectral seaways: seed of the random phases (and headings)",
                          whole(0, 2**31 - 1).only_when(*_SPECTRAL), integer=True)
    significant_wave_height: float = parameter(
        pierson_moskowitz_significant_wave_height(10.0), "m",
        "JONSWAP: significant wave height Hs", WAVE_HEIGHTS.only_when("wave_model", JONSWAP))
    peak_period: float = parameter(
        2.0 * math.pi / pierson_moskowitz_peak_frequency(10.0), "s", "JONSWAP: peak period Tp",
        WAVE_PERIODS.only_when("wave_model", JONSWAP))
    jonswap_gamma: float = parameter(
        3.3, "1", "JONSWAP: peak enhancement factor gamma (1 = PM)",
        within(1.0, 7.0, "", "must lie in [1, 7]").only_when("wave_model", JONSWAP))
    spreading_exponent: float = parameter(
        0.0, "1", "Spectral seaways: cos-2s spreading exponent s (0 = unidirectional)",
        within(0.0, 100.0, "").only_when(*_SPECTRAL))
    water_depth: float = parameter(0.0, "m", "Water depth (0 = deep water)", WATER_DEPTHS)
    current_speed: float = parameter(0.0, "m/s", "Ocean current: its speed (at the surface)",
                                     CURRENT_SPEEDS)
    current_direction: float = parameter(
        0.0, "rad", "Ocean current: the direction it flows towards, from North towards East",
        ANGLES)
    current_bottom_speed: float = parameter(
        0.0, "m/s", "Sheared current: its speed at current_shear_depth (uniform below)",
        CURRENT_SPEEDS)
    current_shear_depth: float = parameter(
        0.0, "m", "Sheared current: the depth over which its speed goes linearly from "
        "current_speed to current_bottom_speed (0 = a uniform current)", WATER_DEPTHS)

    def seaway(self, gravity=GRAVITY):
        """The :class:`Seaway` these parameters make under ``gravity`` [m/s^2]
        (``water_depth`` 0: deep water), checked as its constructors check it.
        ``kernel.synthesis`` makes the same seaway's arrays without Python."""
        require_positive("g", gravity)   # before the seaway, which needs it
        common = dict(water_depth=math.inf if self.water_depth == 0.0 else self.water_depth,
                      gravity=gravity)
        model = int(self.wave_model)
        if model == CALM:
            waves = Seaway.calm(**common)
        elif model == REGULAR:
            waves = Seaway.regular(self.wave_amplitude, self.wave_frequency, self.wave_phase,
                                   self.wave_heading, **common)
        else:
            spectral = dict(n_waves=self.n_waves, omega_min=self.omega_min,
                            omega_max=self.omega_max, seed=self.seed, heading=self.wave_heading,
                            spreading_exponent=self.spreading_exponent, **common)
            waves = (Seaway.pierson_moskowitz(self.wind_speed, **spectral)
                     if model == PIERSON_MOSKOWITZ else
                     Seaway.jonswap(self.significant_wave_height, self.peak_period,
                                    self.jonswap_gamma, **spectral))
        waves = waves.with_current(self.current_speed, self.current_direction,
                                   self.current_bottom_speed, self.current_shear_depth)
        waves.parameters = self
        return waves
