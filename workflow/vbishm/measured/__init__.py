"""Measured records as a study's source: manifest, readers, ingest and the monitoring view.

A measured study (``source: measured``) replaces the simulation stage with one
ingest job per record of a manifest; the records become passage files of the
contract's schema, and features and detection run on them unchanged.

- :mod:`.units`: the units a channel may be declared in, and their SI factors;
- :mod:`.readers`: one small function per file format (CSV, netCDF, MATLAB);
- :mod:`.manifest`: the study's declaration and manifest, checked before any job;
- :mod:`.ingest`: one record -> the passage file's arrays and attributes;
- :mod:`.monitoring`: the control chart of ``unknown`` records against the healthy reference;
- :mod:`.export`: a simulated study written out as a monitoring system would write it.
"""
