"""The strain family's zone: where a gauge layout says a zone is, how sure, how severe.

Its templates from the FE statics (:mod:`.templates`) and the fit with its intervals
(:mod:`.zone`).
"""
