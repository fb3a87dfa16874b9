"""Single-byte flips of a state's store, each read in a process of its own (forked), as a job
reads its inputs. Run by tests/test_state_store.py as ``python store_flips.py STORE N LIBRARY``
(STORE at ``<root>/features/nominal/D1/0.4/test.nc``; LIBRARY: the folder put first on
sys.path). Prints the outcomes as JSON."""

import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path[:0] = sys.argv[3:]
from vbishm.files import io  # noqa: E402 (this checkout's library, on the path just given)
from vbishm.files.state_store import read_store  # noqa: E402

store = Path(sys.argv[1])
original = read_store(store)
data = store.read_bytes()
used = np.flatnonzero(np.frombuffer(data, dtype=np.uint8))
outcomes = {"detected": 0, "harmless": 0, "misread": []}
# the damaged copy at the same layout path under a folder of its own, so that its identity is
# the store's and only the flip can make it fail
bad = store.parents[4] / "flipped" / store.relative_to(store.parents[4])
bad.parent.mkdir(parents=True)


def outcome() -> int:
    # 0 detected, 1 read back exactly, 2 read as other values
    try:
        got = read_store(bad)
    except io.CorruptFileError:
        return 0
    same = all(
        np.array_equal(a["coefficient"], b["coefficient"])
        and repr(a["attrs"]) == repr(b["attrs"])
        and a["source"] == b["source"]
        for a, b in zip(got, original, strict=True)
    )
    return 1 if same else 2


for pos in np.random.default_rng(5).choice(used, size=int(sys.argv[2]), replace=False):
    flipped = bytearray(data)
    flipped[pos] ^= 0xFF
    bad.write_bytes(bytes(flipped))
    # each damaged file read in a process of its own, as a job reads its inputs: HDF5 that has
    # read many damaged files in one process can crash on a later one
    child = os.fork()
    if child == 0:
        os._exit(outcome())
    _, status = os.waitpid(child, 0)
    code = os.waitstatus_to_exitcode(status)
    if code == 0:
        outcomes["detected"] += 1
    elif code == 1:
        outcomes["harmless"] += 1
    else:
        outcomes["misread"].append([int(pos), code])
print(json.dumps(outcomes))
