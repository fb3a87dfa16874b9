"""What a plug-in family costs per passage beyond calling its function: side by side in one run.

The modal example (examples/vbishm-modal) on a default passage with 10 s of free vibration:
its function called directly on the records; the same call through the contract's checks
(``vbishm.plugins.run.compute``); and the plug-in stage's whole per-passage work (the passage
file read and checked, the records made, the call checked, the feature file written). The
overhead is the stage's work less the direct call. Measured beside it: the ARIMA stage's fit of
the same passage, and that stage's own file work (the same passage read, its feature file
written), which every family's stage pays, built-in or not; and the netCDF-4 library's own floor
of that work (one file opened and read, one written, with none of vbishm's checks).
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import timeit
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OVERHEAD_TARGET_MS = 5.0


def _median_ms(fn, repeat: int) -> float:
    return 1e3 * statistics.median(timeit.repeat(fn, number=1, repeat=repeat))


def _bare_netcdf(out: Path, source: Path, values) -> None:
    """The netCDF-4 floor of a stage's file work, with none of vbishm's: the passage file opened
    and its first record read, the features written to a new file as one plain variable (no
    checksum, no digest, no atomic rename, no fsync)."""
    import netCDF4

    with netCDF4.Dataset(source) as ds:
        ds["time"][:]
    with netCDF4.Dataset(out, "w", format="NETCDF4") as ds:
        ds.createDimension("sensor", values.shape[0])
        ds.createDimension("feature", values.shape[1])
        ds.createVariable("value", "f8", ("sensor", "feature"))[:] = values


def run(repeat: int = 21) -> list[dict]:
    sys.path.insert(0, str(REPO / "examples/vbishm-modal/src"))
    import yaml
    from vbishm_modal.family import modal_frequencies

    from vbishm.features.arima import ArimaSpec, fit
    from vbishm.files.feature_file import write_features
    from vbishm.files.passage_file import read_acceleration, read_passage, write_passage
    from vbishm.files.plugin_file import write_plugin_features
    from vbishm.plugins.run import compute, identity, records_of
    from vbishm.simulation import from_config
    from vbishm.simulation.passage import simulate

    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    cfg["simulation"]["free_vibration"] = 10.0
    setup = from_config.passage_setup(cfg)
    passage = simulate(setup, (), study_seed=1, role="baseline", index=0)
    params = {"bands": [[1.0, 3.5]], "vehicle_m": 5.0}
    attrs = {
        "case": "healthy",
        "severity": 0.0,
        "role": "baseline",
        "seed": 0,
        "bridge.span": setup.bridge.span,
    }
    with tempfile.TemporaryDirectory() as tmp:
        source, out = Path(tmp) / "000.nc", Path(tmp) / "features.nc"
        write_passage(source, passage, attrs)
        stored = read_passage(source)
        records = records_of(stored, ("acceleration",))
        plugin = identity(modal_frequencies)

        features = compute(modal_frequencies, records, params, "p")

        def write(f=features):
            write_plugin_features(
                out, stored["sensor_x"], f.names, f.units, f.values, f.notes, {**attrs, **plugin}
            )

        def stage():
            p = read_passage(source)
            f = compute(modal_frequencies, records_of(p, ("acceleration",)), params, str(source))
            write_plugin_features(
                out, p["sensor_x"], f.names, f.units, f.values, f.notes, {**attrs, **plugin}
            )

        direct = _median_ms(lambda: modal_frequencies(records, **params), repeat)
        checked = _median_ms(
            lambda: compute(modal_frequencies, records_of(stored, ("acceleration",)), params, "p"), repeat
        )
        read = _median_ms(lambda: read_passage(source), repeat)
        written = _median_ms(write, repeat)
        whole = _median_ms(stage, repeat)
        spec = ArimaSpec.from_config(cfg["features"]["arima"])
        fits = [fit(a, spec) for a in stored["acceleration"]]
        arima = _median_ms(lambda: [fit(a, spec) for a in stored["acceleration"]], max(3, repeat // 5))

        def arima_files(fits=fits):
            x, _, _ = read_acceleration(source)
            write_features(Path(tmp) / "arima.nc", x, fits, [0.01] * len(fits), spec, attrs)

        arima_io = _median_ms(arima_files, repeat)
        floor = _median_ms(lambda: _bare_netcdf(Path(tmp) / "bare.nc", source, features.values), repeat)
    overhead, contract = whole - direct, checked - direct
    target = f"<= {OVERHEAD_TARGET_MS:g} ms"
    return [
        {
            "section": "plugins",
            "case": "modal family per passage: stage work less the direct call",
            "direct_ms": direct,
            "stage_ms": whole,
            "overhead_ms": overhead,
            "passage_read_ms": read,
            "feature_write_ms": written,
            "arima_fit_ms": arima,
            "arima_stage_files_ms": arima_io,
            "overhead_less_builtin_files_ms": overhead - arima_io,
            "netcdf_floor_ms": floor,
            "overhead_less_netcdf_floor_ms": overhead - floor,
            "target": target,
            "status": "met" if overhead <= OVERHEAD_TARGET_MS else "missed",
        },
        {
            "section": "plugins",
            "case": "the contract's own share: records made and the answer checked",
            "direct_ms": direct,
            "through_contract_ms": checked,
            "overhead_ms": contract,
            "target": target,
            "status": "met" if contract <= OVERHEAD_TARGET_MS else "missed",
        },
    ]


if __name__ == "__main__":
    for r in run():
        print(r)
