"""The damage states of a study, by name: ``healthy`` and every (case, severity)."""

from __future__ import annotations

from dataclasses import dataclass

HEALTHY = "healthy"
"""Case name of the undamaged bridge (severity 0); reserved in ``damage.cases``."""


def severity_label(severity: float) -> str:
    """Severity as it appears in paths and state labels: 0.4 -> '0.4', 0 -> '0'."""
    return f"{float(severity):g}"


@dataclass(frozen=True)
class State:
    """One tested state: a damage case (or ``healthy``) at one severity.

    Parameters
    ----------
    case : str
        Case name from ``damage.cases``, or ``healthy``.
    severity : float
        Fraction of EI lost in every zone of the case (0 for ``healthy``).
    centres : tuple of float
        Centres of the damaged zones, m from the left support.
    length : float
        Length of each zone, m.
    damaged_length : float
        Girder length that actually loses stiffness, m: whole elements, so it
        can differ from the zones' total length (see ``bridge.n_elements``).
    """

    case: str
    severity: float
    centres: tuple[float, ...] = ()
    length: float = 0.0
    damaged_length: float = 0.0

    @property
    def is_healthy(self) -> bool:
        return self.case == HEALTHY

    @property
    def label(self) -> str:
        """``case/severity`` as in the results paths, e.g. ``D1/0.4``."""
        return f"{self.case}/{severity_label(self.severity)}"

    def as_dict(self) -> dict:
        """Plain data for Snakemake params and file attributes."""
        return {
            "case": self.case,
            "severity": float(self.severity),
            "centres": [float(c) for c in self.centres],
            "length": float(self.length),
            "damaged_length": float(self.damaged_length),
        }

    @classmethod
    def from_dict(cls, d) -> State:
        return cls(
            str(d["case"]),
            float(d["severity"]),
            tuple(float(c) for c in d["centres"]),
            float(d["length"]),
            float(d.get("damaged_length", 0.0)),
        )


HEALTHY_STATE = State(HEALTHY, 0.0)
