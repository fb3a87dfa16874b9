"""The detection dataset over every family: built, summarised, per class, mapped and charted.

Built from a study's grouped features (:mod:`.build`), summarised in summary.csv
(:mod:`.summary`), per vehicle class, mapped over a grid, and charted for unknown records.
"""
