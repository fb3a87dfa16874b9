"""Measured records as a study's source of passages, beside the simulation: manifest, readers, ingest.

A measured study (``source: measured``) replaces the simulation stage with one
ingest job per record of a manifest; the records become passage files of the
contract's schema, and features and detection run on them unchanged.

- :mod:`.units`: the units a channel may be declared in, and their SI factors;
- :mod:`.readers`: one small function per file format (CSV, netCDF, MATLAB);
- :mod:`.declaration`: the study's channels, their units, the select rules;
- :mod:`.manifest`: the records a manifest lists, checked row by row before any job;
- :mod:`.checks`: each record read and checked (channels, sampling, length), cached;
- :mod:`.ingest`: one record -> the passage file's arrays and attributes;
- :mod:`.study`: a measured study's config checks;
- :mod:`.export`: a simulated study written out as a monitoring system would write it.
- :mod:`.crossings`: vehicle crossings found in continuous records (:mod:`.split` writes them).

The monitoring view of ``unknown`` records lives with detection
(:mod:`vbishm.detection.dataset.monitoring`), its figure with the figures
(:mod:`vbishm.outputs.plots.monitoring`).
"""
