"""Every file schema of a study in one import, for users, notebooks and tests.

``from vbishm import io`` gives the whole file API: writing and reading
passage, feature, deflection and detection files, checked, and the error a bad
file raises. The schemas live in :mod:`vbishm.files`, one module per stage;
the workflow's own scripts and library modules import those, never this one,
because a job's code digest covers every module it imports
(:mod:`vbishm.pipeline.digests`): through this module an edit to the detection schema
would rerun every simulation.
"""

from vbishm.files.deflection_file import read_deflection, write_deflection
from vbishm.files.detection_file import DETECTION_VARIABLES, LOCATION_VARIABLES, detection_dataset
from vbishm.files.feature_file import FIT_VARIABLES, read_features, write_features
from vbishm.files.identity import LAYOUT_ROLES, identity_mismatch
from vbishm.files.passage_file import (
    MAX_ACCELERATION,
    PASSAGE_VARIABLES,
    read_acceleration,
    read_passage,
    write_passage,
)
from vbishm.files.store import (
    CHECKSUM_ATTR,
    COMPRESSION,
    FORMAT,
    IDENTITY_ATTRS,
    OWN_ATTRS,
    CorruptFileError,
    atomic_path,
    checked,
    content_digest,
    flatten,
    open_dataset,
    quarantine,
    upstream_attrs,
    write_dataset,
)

__all__ = [
    "CHECKSUM_ATTR",
    "COMPRESSION",
    "DETECTION_VARIABLES",
    "FIT_VARIABLES",
    "FORMAT",
    "IDENTITY_ATTRS",
    "LAYOUT_ROLES",
    "LOCATION_VARIABLES",
    "MAX_ACCELERATION",
    "OWN_ATTRS",
    "PASSAGE_VARIABLES",
    "CorruptFileError",
    "atomic_path",
    "checked",
    "content_digest",
    "detection_dataset",
    "flatten",
    "identity_mismatch",
    "open_dataset",
    "quarantine",
    "read_acceleration",
    "read_deflection",
    "read_features",
    "read_passage",
    "upstream_attrs",
    "write_dataset",
    "write_deflection",
    "write_features",
    "write_passage",
]
