"""AIC/BIC over a (p, d, q) grid for a sample of healthy baseline records."""

from vbishm.pipeline.job import job_log, regenerate_if_corrupt

with job_log(snakemake) as log:
    import csv

    import numpy as np

    from vbishm.features.selection import order_table
    from vbishm.files.passage_file import read_acceleration
    from vbishm.files.text import writing_table

    sel = snakemake.params.selection
    records = []
    with regenerate_if_corrupt(log):
        read = [read_acceleration(path) for path in snakemake.input]
    for sensor_x, acc, _ in read:
        records.append(acc[int(np.argmin(np.abs(sensor_x - float(snakemake.params.sensor))))])
    table = order_table(records, sel["max_p"], sel["max_q"], tuple(sel["d"]), engine=snakemake.params.engine)
    with writing_table(snakemake.output[0]) as fh:
        writer = csv.DictWriter(fh, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    best = min((r for r in table if np.isfinite(r["median_bic"])), key=lambda r: r["median_bic"])
    log.info("lowest median BIC: ARIMA(%d,%d,%d)", best["p"], best["d"], best["q"])
