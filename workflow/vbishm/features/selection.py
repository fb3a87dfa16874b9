"""Order selection: median AIC and BIC over a (p, d, q) grid for a sample of records.

References
----------
.. [1] H. Akaike, "A new look at the statistical model identification", *IEEE Trans. Autom.
   Control* 19(6), 716-723, 1974.
.. [2] G. Schwarz, "Estimating the dimension of a model", *Ann. Statist.* 6(2), 461-464,
   1978.
"""

from __future__ import annotations

import numpy as np

from vbishm.features.arima import ArimaSpec, fit


def order_table(
    records: list[np.ndarray],
    max_p: int = 4,
    max_q: int = 3,
    differences: tuple[int, ...] = (0, 1),
    engine: str = "kalman",
) -> list[dict[str, float]]:
    """AIC and BIC over a (p, d, q) grid for a sample of records (the paper's trial and error).

    Returns one row per order with the median AIC/BIC over the records that
    converged, and how many did.
    """
    rows = []
    for d in differences:
        for p in range(max_p + 1):
            for q in range(max_q + 1):
                if p + q == 0:
                    continue
                spec = ArimaSpec(order=(p, d, q), engine=engine)
                fits = [fit(y, spec) for y in records]
                ok = [f for f in fits if f.converged]
                rows.append(
                    {
                        "p": p,
                        "d": d,
                        "q": q,
                        "n_records": len(fits),
                        "n_converged": len(ok),
                        "median_aic": float(np.median([f.aic for f in ok])) if ok else float("nan"),
                        "median_bic": float(np.median([f.bic for f in ok])) if ok else float("nan"),
                    }
                )
    return rows
