"""Methods of a user's own: the feature-family and detector contracts, discovery, conformance.

A family (:mod:`.contract`) is found by :mod:`.discovery`, called and checked by :mod:`.run`;
a detector follows :mod:`.detectors`' fit / score / threshold form; :mod:`.conformance` is the
suite a plug-in author runs (``docs/extending.md``).
"""
