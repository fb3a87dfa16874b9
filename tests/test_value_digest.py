"""Every stored number is verified as read: damage the checksums of the chunks cannot see.

Fletcher-32 covers a chunk's bytes, not the chunk index that says where a chunk is: one bit
flipped in a chunk's key reads a variable as fill values, with no error from HDF5. A scalar
variable has no chunk and so no Fletcher-32. The content digest covers every variable's decoded
values, so each is named by the scrub and by the next reader (h5py, installed for the tests,
finds the index entries in the file, in a process of its own; vbishm itself reads through
netCDF4).
"""

import importlib.util
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers.workflow import TINY, make_workdir, snakemake

pytestmark = pytest.mark.workflow

if importlib.util.find_spec("h5py") is None:  # found, not imported: it runs in a process of its own
    pytest.skip("pip install -e '.[test]' (h5py)", allow_module_level=True)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    wd = make_workdir(tmp_path_factory.mktemp("digest"), TINY)
    snakemake(wd, "-j2", "detection")
    return wd


KINDS = {
    "passage": "passages/nominal/D1/0.4/test/000.nc",
    "features": "features/nominal/D1/0.4/test/000.nc",
    "deflection": "deflection/nominal/D1/0.4/test/000.nc",
    "store": "features/nominal/D1/0.4/test.nc",
    "detection": "detection.nc",
}


CHUNK_KEYS = r"""
import json, struct, sys
import h5py

path = sys.argv[1]
data = open(path, "rb").read()
out = {}
with h5py.File(path, "r") as f:
    names = []
    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
    for name in names:
        dset = f[name]
        if dset.chunks is None or dset.id.get_num_chunks() == 0:
            continue
        info = dset.id.get_chunk_info(0)
        rank = len(dset.shape)
        address = struct.pack("<Q", info.byte_offset)
        at = data.find(address)
        while at >= 0:
            key = at - 8 * (rank + 1) - 8  # size (4), filter mask (4), rank + 1 offsets (8 each)
            if key >= 0:
                size, mask = struct.unpack("<II", data[key : key + 8])
                offsets = struct.unpack(f"<{rank + 1}Q", data[key + 8 : at])
                if size == info.size and offsets[:rank] == tuple(info.chunk_offset):
                    out[name] = key + 8
                    break
            at = data.find(address, at + 1)
print(json.dumps(out))
"""


def chunk_keys(path: Path) -> dict[str, int]:
    """Each chunked variable's first chunk: the byte in the file where its B-tree key's first
    offset lies (the chunk's place along the variable's first dimension). h5py runs in a
    process of its own: its HDF5 library beside netCDF4's in one process can crash either."""
    out = subprocess.run(
        [sys.executable, "-c", CHUNK_KEYS, str(path)], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def reads(path: Path, name: str) -> np.ndarray:
    """What netCDF4 itself gives for a variable, unchecked."""
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        return np.asarray(ds[name][...])


def flipped(source: Path, target: Path, byte: int, bit: int = 4) -> None:
    data = bytearray(source.read_bytes())
    data[byte] ^= 1 << bit
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_bytes(bytes(data))


def values(path: Path) -> dict[str, np.ndarray]:
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        return {name: np.asarray(var[...]) for name, var in ds.variables.items()}


def scrub_says(results: Path, *args: str) -> str:
    cmd = [sys.executable, "-m", "vbishm.pipeline.scrub", str(results), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300).stdout


@pytest.mark.parametrize("kind", KINDS)
def test_a_bit_in_any_variables_chunk_key_is_named_by_the_reader(study, kind, tmp_path):
    from vbishm.files.store import CorruptFileError
    from vbishm.pipeline.scrub import checker

    relative = Path("results/tiny") / KINDS[kind]
    source = study / relative
    keys = chunk_keys(source)
    assert len(keys) >= 3, f"{kind}: chunk keys found for {sorted(keys)} only"
    silent, changed = [], 0
    clean = {name: reads(source, name) for name in keys}
    for name, byte in keys.items():
        target = tmp_path / name.replace("/", "_") / relative
        flipped(source, target, byte)
        try:  # netCDF4 itself reads it without an error, mostly
            same = np.array_equal(reads(target, name), clean[name], equal_nan=True)
        except (OSError, RuntimeError):
            same = False
        if same:  # an all-fill variable (NaN throughout) reads the same either way: no number changed
            continue
        changed += 1
        try:
            checker(target)(target)
        except CorruptFileError as exc:
            assert str(target) in str(exc)
            continue
        silent.append(name)
    assert changed >= 3, f"{kind}: only {changed} flips changed what a reader gets"
    assert not silent, f"{kind}: a flipped chunk key in {silent} went unnoticed"


def test_a_scalar_edited_in_place_is_named_by_the_scrub_and_healed(study, tmp_path):
    import netCDF4

    wd = tmp_path / "study"
    shutil.copytree(study, wd, symlinks=True)
    path = wd / "results/tiny/detection.nc"
    with netCDF4.Dataset(path, "a") as ds:
        var = ds["deflection_threshold"]
        assert var.ndim == 0
        before = float(var[()])
        var[()] = before * (1 + 1e-5)  # a valid value, its chunkless storage rewritten alone
    said = scrub_says(wd / "results/tiny", "--quarantine")
    assert "results/tiny/detection.nc" in said and "1 bad" in said, said
    snakemake(wd, "-j2")  # the scrub moved it aside: one plain run makes it again
    with netCDF4.Dataset(path) as ds:
        assert float(ds["deflection_threshold"][()]) == before
    assert "all good" in scrub_says(wd / "results/tiny")


def test_a_chunk_key_flipped_in_a_passage_file_is_healed_by_one_plain_run(study, tmp_path):
    wd = tmp_path / "study"
    shutil.copytree(study, wd, symlinks=True)
    path = wd / "results/tiny" / KINDS["passage"]
    clean = values(path)
    keys = chunk_keys(path)
    name = next(n for n in keys if n.endswith("acceleration"))
    flipped(path, path, keys[name])
    said = scrub_says(wd / "results/tiny", "--quarantine")
    assert KINDS["passage"] in said, said
    snakemake(wd, "-j2")  # the scrub moved it aside: one plain run makes it again
    again = values(path)  # the same numbers (its attributes name the copy's folder)
    assert again.keys() == clean.keys()
    for var, x in clean.items():
        assert np.array_equal(again[var], x, equal_nan=x.dtype.kind == "f"), var
