"""How passages are integrated and recorded, and at which speeds and masses the vehicle drives.

The contract's ``simulation`` section and ``vehicle``'s operating keys, as settings."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbishm.errors import ParameterError, require_nonnegative, require_positive
from vbishm.simulation.sampling import decimation_factor


@dataclass(frozen=True)
class Simulation:
    """Integration and recording (the contract's ``simulation`` section).

    Parameters
    ----------
    time_step : float
        Newmark step, s.
    sampling_rate : float
        Of the stored record, Hz; 1 / time_step must be an integer multiple.
    free_vibration : float
        Recorded after the rear contact leaves the bridge, s.
    noise_ratio : float
        Accelerometer noise std as a fraction of each acceleration record's RMS.
    displacement_noise_ratio : float
        Displacement sensor noise std as a fraction of each displacement record's RMS.
    vehicle_channels : tuple of str
        The crossing vehicle's DOFs instrumented with accelerometers (drive-by records, stored
        in the passage file); empty: none.
    vehicle_noise_ratio : float or None
        Their noise std as a fraction of each record's RMS; None: ``noise_ratio``.
    strain_gauge_depth : float or None
        A strain gauge at every sensor, this far below the neutral axis (m; negative above it):
        the passage stores each sensor's strain (m/m, tension positive); None: no gauges.
    strain_noise_ratio : float
        The gauges' noise std as a fraction of each strain record's RMS.
    wheel_deflection : bool
        The crossing vehicle carries a deflectometer at its front wheel: the passage stores the
        deck's deflection under it (m, upward positive).
    wheel_deflection_noise_ratio : float
        Its noise std as a fraction of the record's RMS.
    """

    time_step: float = 0.001
    sampling_rate: float = 100.0
    free_vibration: float = 0.0
    noise_ratio: float = 0.0
    displacement_noise_ratio: float = 0.02
    vehicle_channels: tuple[str, ...] = ()
    vehicle_noise_ratio: float | None = None
    strain_gauge_depth: float | None = None
    strain_noise_ratio: float = 0.02
    wheel_deflection: bool = False
    wheel_deflection_noise_ratio: float = 0.02

    def __post_init__(self) -> None:
        require_positive("simulation.time_step", self.time_step)
        require_positive("simulation.sampling_rate", self.sampling_rate)
        require_nonnegative("simulation.free_vibration", self.free_vibration)
        require_nonnegative("simulation.noise_ratio", self.noise_ratio)
        object.__setattr__(self, "vehicle_channels", tuple(str(c) for c in self.vehicle_channels))
        if self.strain_gauge_depth is not None and not (
            np.isfinite(self.strain_gauge_depth) and self.strain_gauge_depth != 0
        ):
            raise ParameterError(
                "simulation.strain_gauge_depth",
                self.strain_gauge_depth,
                "a gauge's distance below the neutral axis, m (non-zero; negative above it), or null",
            )
        if not isinstance(self.wheel_deflection, bool):
            raise ParameterError("simulation.wheel_deflection", self.wheel_deflection, "true or false")
        noise_keys = ("displacement_noise_ratio", "vehicle_noise_ratio", "strain_noise_ratio")
        for key in ("noise_ratio", *noise_keys, "wheel_deflection_noise_ratio"):
            value = getattr(self, key)
            if value is None:
                continue
            require_nonnegative(f"simulation.{key}", value)
            if not value <= 1:
                raise ParameterError(
                    f"simulation.{key}", value, "at most 1 (noise std equal to the record's RMS)"
                )
        ratio = 1.0 / (self.time_step * self.sampling_rate)
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
            raise ParameterError(
                "simulation.sampling_rate",
                self.sampling_rate,
                f"1/time_step = {1 / self.time_step:g} Hz divided by an integer",
            )

    @property
    def decimation(self) -> int:
        return decimation_factor(self.time_step, self.sampling_rate)

    @property
    def vehicle_noise(self) -> float:
        """The vehicle accelerometers' noise ratio (``noise_ratio`` where none is given)."""
        return self.noise_ratio if self.vehicle_noise_ratio is None else self.vehicle_noise_ratio


@dataclass(frozen=True)
class Operation:
    """Vehicle speed and its passage-to-passage variability.

    Parameters
    ----------
    speed : float
        Nominal speed, m/s.
    speed_variation, mass_variation : float
        Each passage's speed and body mass are uniform in nominal * (1 +- this).
    """

    speed: float = 10.0
    speed_variation: float = 0.0
    mass_variation: float = 0.0

    def __post_init__(self) -> None:
        require_positive("vehicle.speed", self.speed)
        for key in ("speed_variation", "mass_variation"):
            v = getattr(self, key)
            require_nonnegative(f"vehicle.{key}", v)
            if not v < 1:
                raise ParameterError(f"vehicle.{key}", v, "in [0, 1)")

    @property
    def max_speed(self) -> float:
        return self.speed * (1 + self.speed_variation)

    @property
    def min_speed(self) -> float:
        return self.speed * (1 - self.speed_variation)
