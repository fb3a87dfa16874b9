"""The deflection family's detection: the template fit, zones with intervals, the bound.

Its noise, its healthy directions (:mod:`.subspace`), the Cramér-Rao bound (:mod:`.bound`) and
the coverage of its intervals measured end to end (:mod:`.coverage`).
"""
