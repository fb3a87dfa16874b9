"""ISO 8608 road roughness as a sum of cosines with random phases.

The displacement PSD is Gd(n) = Gd(n0) (n / n0)^-2 with n0 = 0.1 cycles/m.
A profile is r(x) = sum_i A_i cos(2 pi n_i x + phi_i) over n_i = n_lo + i dn
(i = 0, 1, ... while n_i <= n_hi), A_i = sqrt(2 Gd(n_i) dn), phi_i uniform in
[0, 2 pi). For ``k`` this is the seed's Eq. 29, whose amplitude
sqrt(dn) 2^k 1e-3 n0 / n_i corresponds to Gd(n0) = 2^(2k - 1) 1e-6 m^3 (k = 3:
32e-6 m^3, the A/B class boundary). The frequency step dn is 1 / (profile
length), so the profile does not repeat over the road it covers.

Profiles are evaluated exactly (not interpolated) on regular grids with a
chirp-z transform, which is O((N + M) log(N + M)) instead of O(N M) cosines.

References
----------
.. [1] ISO 8608:2016, *Mechanical vibration - Road surface profiles - Reporting of measured
   data*.
.. [2] M. Shinozuka and C.-M. Jan, "Digital simulation of random processes and its
   applications", *J. Sound Vib.* 25(1), 111-128, 1972.
.. [3] L. R. Rabiner, R. W. Schafer and C. M. Rader, "The chirp z-transform algorithm",
   *IEEE Trans. Audio Electroacoust.* 17(2), 86-92, 1969.
.. [4] M. A. Hasan and S. Rana, "Detecting damage in bridges using vehicle induced dynamic
   response: a time series analysis and ARIMA modeling approach" (the seed paper,
   ``../shared/seeds``), Eq. 29.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbishm.errors import ParameterError, require_nonnegative, require_positive

REFERENCE_FREQUENCY = 0.1
"""n0 of ISO 8608, cycles/m."""

MAX_K = 10.0
"""Eq. 29's k at the upper bound of ISO 8608's roughest class H (Gd(n0) = 2^19 1e-6 m^3)."""

ISO_CLASSES = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
"""Geometric mean Gd(n0) of each ISO 8608 class, m^3 (A = 16e-6 ... H = 262144e-6)."""


@dataclass(frozen=True)
class Roughness:
    """Road roughness parameters (the contract's ``roughness`` section).

    Exactly one of ``k``, ``iso_class`` and ``smooth=True`` sets the level.

    Parameters
    ----------
    k : float or None
        Seed's Eq. 29 constant (3 = A/B boundary ... 9).
    iso_class : str or None
        ISO 8608 class ``"A"`` .. ``"H"`` (geometric mean of the class).
    smooth : bool
        No roughness at all.
    spatial_frequency : (float, float)
        Band of the cosine sum, cycles/m.
    approach_length : float
        Rough road before the bridge, m.
    per_passage : bool
        A new road for every passage (True) or one road for the whole study.
    """

    k: float | None = 3.0
    iso_class: str | None = None
    smooth: bool = False
    spatial_frequency: tuple[float, float] = (0.02, 4.0)
    approach_length: float = 20.0
    per_passage: bool = True

    def __post_init__(self) -> None:
        chosen = [self.k is not None, self.iso_class is not None, bool(self.smooth)]
        if sum(chosen) != 1:
            raise ParameterError(
                "roughness",
                {"k": self.k, "iso_class": self.iso_class, "smooth": self.smooth},
                "exactly one of roughness.k, roughness.iso_class, roughness.smooth: true",
            )
        if self.k is not None:
            require_positive("roughness.k", self.k)
            if not self.k <= MAX_K:
                raise ParameterError(
                    "roughness.k",
                    self.k,
                    f"in (0, {MAX_K:g}] (k = {MAX_K:g}: the upper bound of ISO class H)",
                )
        if self.iso_class is not None and self.iso_class not in ISO_CLASSES:
            raise ParameterError("roughness.iso_class", self.iso_class, "one of A..H")
        band = tuple(float(v) for v in self.spatial_frequency)
        if len(band) != 2 or not 0 < band[0] < band[1] <= MAX_SPATIAL_FREQUENCY:
            raise ParameterError(
                "roughness.spatial_frequency",
                self.spatial_frequency,
                f"[low, high] with 0 < low < high <= {MAX_SPATIAL_FREQUENCY:g} cycles/m (the profile's "
                "grid of 0.05 m resolves no shorter wavelength)",
            )
        object.__setattr__(self, "spatial_frequency", band)
        require_nonnegative("roughness.approach_length", self.approach_length)

    @property
    def reference_psd(self) -> float:
        """Gd(n0), m^3 (0 for a smooth road)."""
        if self.smooth:
            return 0.0
        if self.iso_class is not None:
            return ISO_CLASSES[self.iso_class]
        return 2.0 ** (2 * self.k - 1) * 1e-6

    def psd(self, n: np.ndarray) -> np.ndarray:
        """One-sided displacement PSD Gd(n), m^3, at spatial frequencies n (cycles/m).

        Parameters
        ----------
        n : array_like
            Spatial frequencies, cycles/m.
        """
        n = np.asarray(n, dtype=float)
        return self.reference_psd * (n / REFERENCE_FREQUENCY) ** -2.0

    def variance(self) -> float:
        """Integral of Gd over the band, m^2: the expected mean square of a long profile."""
        lo, hi = self.spatial_frequency
        return self.reference_psd * REFERENCE_FREQUENCY**2 * (1 / lo - 1 / hi)


MAX_SPATIAL_FREQUENCY = 10.0
"""Highest spatial frequency a road's band may reach, cycles/m: the profile the wheels see is
kept on a grid no coarser than 0.05 m (the contract's ``roughness(x_road)``), whose Nyquist
frequency this is; a higher band would alias there, and its components (one per 1 / length
cycles/m) grow with it without bound (1e5 cycles/m took 2.8 GB a passage)."""


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """One realisation: r(x) = sum_i amplitudes_i cos(2 pi frequencies_i x + phases_i).

    ``x`` is measured along the road with 0 at the bridge entrance, m.
    """

    frequencies: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray

    @property
    def step(self) -> float:
        """Frequency step dn, cycles/m."""
        return float(self.frequencies[1] - self.frequencies[0]) if self.frequencies.size > 1 else 1.0

    def at(self, x: np.ndarray) -> np.ndarray:
        """Elevation at arbitrary points by direct summation, m (slow; for checks).

        Parameters
        ----------
        x : array_like
            Positions along the road from the bridge entrance, m.
        """
        x = np.asarray(x, dtype=float)
        arg = 2 * np.pi * np.multiply.outer(x, self.frequencies) + self.phases
        return np.cos(arg) @ self.amplitudes

    def on_grid(self, start: float, spacing: float, count: int, derivative: int = 0) -> np.ndarray:
        """Elevation (m) or slope (m/m) at ``start + spacing * arange(count)``, exactly.

        Parameters
        ----------
        start : float
            The first point, m from the bridge entrance.
        spacing : float
            The grid's spacing, m.
        count : int
            Points.
        derivative : int
            0 the elevation (m), 1 the slope (m/m).
        """
        if derivative not in (0, 1):
            raise ValueError("derivative must be 0 or 1")
        c = self._coefficients(np.array([start], dtype=float))
        if derivative == 1:
            c = c * (2j * np.pi * self.frequencies)
        return self._on_grid(c, spacing, count)[:, 0]

    def along(self, starts: np.ndarray, spacing: float, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Elevation (m) and slope (m/m) at ``starts[j] + spacing * arange(count)``, exactly.

        One grid spacing for every start (the contacts of one vehicle), so the chirp transform
        is shared and only the coefficients differ.

        Parameters
        ----------
        starts : ndarray
            Each grid's first point, m from the bridge entrance.
        spacing : float
            The grids' spacing, m.
        count : int
            Points per grid.

        Returns
        -------
        elevation, slope : ndarray, shape (count, starts.size)
        """
        starts = np.asarray(starts, dtype=float)
        c = self._coefficients(starts)
        values = self._on_grid(np.concatenate([c, c * (2j * np.pi * self.frequencies)]), spacing, count)
        return values[:, : starts.size], values[:, starts.size :]

    def _coefficients(self, starts: np.ndarray) -> np.ndarray:
        """(start, frequency): r(x_k) = Re sum_i c_i w^(i k), c_i carrying amplitude, phase and
        the grid's origin."""
        return self.amplitudes * np.exp(
            1j * (self.phases + 2 * np.pi * np.multiply.outer(starts, self.frequencies))
        )

    def _on_grid(self, c: np.ndarray, spacing: float, count: int) -> np.ndarray:
        """(count, row) real parts of each row of coefficients ``c`` summed on the grid."""
        if self.frequencies.size == 0 or count == 0:
            return np.zeros((count, c.shape[0]))
        base = np.exp(2j * np.pi * self.frequencies[0] * spacing * np.arange(count))
        return (_chirp_sum(c, self.step * spacing, count) * base).real.T


def _chirp_sum(c: np.ndarray, cycles: float, count: int) -> np.ndarray:
    """y[j, k] = sum_i c[j, i] exp(2 pi 1j cycles i k), k < count, by Bluestein's algorithm."""
    n = c.shape[-1]
    m = np.arange(max(n, count))
    # reduce m^2 cycles / 2 modulo 1 in integer arithmetic where possible, for accuracy
    frac = np.mod((m.astype(np.float64) ** 2) * (cycles / 2), 1.0)
    chirp = np.exp(2j * np.pi * frac)
    size = 1 << int(np.ceil(np.log2(n + count - 1)))
    a = np.zeros((c.shape[0], size), complex)
    a[:, :n] = c * chirp[:n]
    b = np.zeros(size, complex)
    b[:count] = np.conj(chirp[:count])
    b[size - n + 1 :] = np.conj(chirp[1:n][::-1])
    conv = np.fft.ifft(np.fft.fft(a, axis=-1) * np.fft.fft(b), axis=-1)[:, :count]
    return chirp[:count] * conv


def road_profile(roughness: Roughness, length: float, rng: np.random.Generator) -> RoadProfile:
    """Draw one profile whose frequency step is ``1 / length``.

    Parameters
    ----------
    roughness : Roughness
    length : float
        Length of road the profile must cover without repeating, m.
    rng : numpy.random.Generator
        Source of the phases only.
    """
    require_positive("road length", length)
    lo, hi = roughness.spatial_frequency
    dn = 1.0 / length
    count = int(np.floor((hi - lo) / dn * (1 + 1e-12))) + 1
    freqs = lo + dn * np.arange(count)
    phases = rng.uniform(0.0, 2 * np.pi, size=count)
    if roughness.smooth:
        return RoadProfile(freqs[:0], freqs[:0], phases[:0])
    amps = np.sqrt(2 * roughness.psd(freqs) * dn)
    return RoadProfile(freqs, amps, phases)
