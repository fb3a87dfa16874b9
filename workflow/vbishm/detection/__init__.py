"""Detection: how far damaged passages' features lie from the healthy reference, and what follows.

Shared by both families (the data types and the statistics):

- :mod:`.mahalanobis`: reference statistics, distances, thresholds, rates and AUC;
- :mod:`.distributions`, :mod:`.normality`, :mod:`.evidence`: tails, Mardia's test, and when a
  state's passages establish damage;
- :mod:`.inputs`: a study's feature files read, checked and grouped by state.

Each family's own detection, siblings that never import each other:

- :mod:`.arima`: the ARIMA family's location rules and weather compensation;
- :mod:`.deflection`: the deflection family's template fit, zones with intervals, healthy
  directions and the Cramér-Rao bound.

Over both: :mod:`.study`, :mod:`.variables`, :mod:`.by_class` (the detection dataset),
:mod:`.summary`, :mod:`.detectability`, :mod:`.monitoring` (summary.csv, a grid's map and the
control chart of unknown records).

This package's ``__init__`` imports nothing, so that a job's code digest covers only the
modules it uses.
"""
