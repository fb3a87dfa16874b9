"""The quasi-static deflection of a job's passages, one or a bundle, on the position grid.

Thin: the method lives in vbishm.features.deflection and vbishm.features.influence.
"""

from vbishm.pipeline.job import job_log, passages, regenerate_if_corrupt

with job_log(snakemake) as log:
    import numpy as np

    from vbishm.features.deflection import DeflectionSpec, measured_vehicle, position_grid, quasi_static
    from vbishm.features.influence import REFERENCE_LOAD, conditioned_deflection
    from vbishm.files import deflection_file, passage_file, store
    from vbishm.simulation.from_config import passage_setup, template_vehicle

    spec = DeflectionSpec.from_config(snakemake.params.settings)
    setup = passage_setup(snakemake.params.physics)
    span = setup.bridge.span
    for source, output, job_meta in passages(snakemake):
        with regenerate_if_corrupt(log):
            passage = passage_file.read_passage(source, (spec.source,))
        attrs = passage["attrs"]
        # what a deployment measures of the vehicle (axle detectors, weigh-in-motion), with errors
        seen = measured_vehicle(attrs, spec, setup)
        # a fleet's passages (simulated, or a manifest's with axles: all of a study's or none)
        # are conditioned on their own axles; the grids follow from that, the same for each
        conditioned = spec.conditioned("passage_axle_loads" in attrs)
        template = ((0.0,), (REFERENCE_LOAD,)) if conditioned else template_vehicle(setup)
        if conditioned:
            # fitted until the last axle left (a measured vehicle may be longer than the config's,
            # and others may share the bridge), stored on the span
            positions, deflection = conditioned_deflection(
                passage[spec.source], passage["time"], seen, spec, span, setup.vehicle_lengths[1]
            )
        else:
            positions = position_grid(span, setup.vehicle_lengths[1], spec.position_step)
            deflection = quasi_static(passage[spec.source], passage["time"], seen.speed, positions, spec)
        stored = {
            **store.upstream_attrs(attrs),
            "source": source,
            "features.deflection": dict(snakemake.params.settings),
            "measured_speed": seen.speed,
            "conditioning": "influence_line" if conditioned else "none",
            # the template's vehicle: the reference load, or the study's one vehicle
            "axle_offsets": np.asarray(template[0], dtype=float),
            "axle_loads": np.asarray(template[1], dtype=float),
            "measured_axle_offsets": np.asarray(seen.offsets, dtype=float),
            "measured_axle_loads": np.asarray(seen.loads, dtype=float),
            **({"measured_axle_rates": np.asarray(seen.rates, dtype=float)} if seen.rates else {}),
            **job_meta,
        }
        deflection_file.write_deflection(output, passage["sensor_x"], positions, deflection, stored)
        log.info(
            "deflection of %s from %s at %.3f m/s (true %.3f), %s: %d sensors x %d positions",
            source, spec.source, seen.speed, float(attrs["passage_speed"]), stored["conditioning"],
            *deflection.shape,
        )  # fmt: skip
