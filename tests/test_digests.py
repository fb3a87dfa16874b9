"""Code digests from the import graph: each job script's digest covers exactly the modules it imports."""

import ast
import functools
import importlib.util
import json
import modulefinder
import shutil
from pathlib import Path

import pytest

from vbishm.pipeline import digests

WORKFLOW = Path(digests.__file__).resolve().parents[2]
SCRIPTS = sorted(p.name for p in (WORKFLOW / "scripts").glob("*.py"))
MODULES = sorted(
    p.relative_to(WORKFLOW).as_posix()
    for p in (WORKFLOW / "vbishm").rglob("*.py")
    if "__pycache__" not in p.parts
)


class LibraryFinder(modulefinder.ModuleFinder):
    """The standard library's bytecode scanner, kept to this library: an independent reading of
    the import graph (it finds every IMPORT_NAME of the compiled code, TYPE_CHECKING blocks too)."""

    def import_hook(self, name, caller=None, fromlist=None, level=-1):
        if level <= 0 and not name.startswith("vbishm"):
            return None
        return super().import_hook(name, caller, fromlist, level)


@functools.cache
def bytecode_closure(script: str | None = None, module: str | None = None) -> frozenset[str]:
    """The library modules a job script, or a library module, imports as the scanner reads them."""
    finder = LibraryFinder(path=[str(WORKFLOW)])
    if script:
        finder.run_script(str(WORKFLOW / "scripts" / script))
    else:
        finder.import_hook(module, fromlist=["*"])
    return frozenset(name for name in finder.modules if name.startswith("vbishm"))


@functools.cache
def type_checking_imports() -> frozenset[str]:
    """Modules some library module imports only for annotations (``from ..x import Y`` under
    ``if TYPE_CHECKING:``), as dotted names."""
    found = set()
    for rel in MODULES:
        package = rel.removesuffix(".py").split("/")[:-1]
        for node in ast.walk(ast.parse((WORKFLOW / rel).read_text())):
            if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
                for child in node.body:
                    assert isinstance(child, ast.ImportFrom), ast.dump(child)
                    if not child.level:
                        found.add(child.module)
                        continue
                    base = package[: len(package) - child.level + 1]
                    found.add(".".join([*base, child.module]))
    return frozenset(found)


@pytest.mark.parametrize("script", SCRIPTS)
def test_a_scripts_modules_are_those_the_bytecode_imports(script):
    """The digest's reading of the imports against the bytecode scanner's: every module it finds
    the scanner finds too, and what only the scanner finds is reached only through annotations."""
    found = set(digests.script_modules(script))
    scanned = bytecode_closure(script)
    assert found <= scanned, found - scanned
    annotation_only = set()
    for module in type_checking_imports():
        annotation_only |= bytecode_closure(module=module)
    assert scanned - found <= annotation_only, scanned - found - annotation_only
    assert "vbishm.pipeline.job" in found, "every script runs in vbishm.pipeline.job.job_log"


@pytest.fixture(scope="module")
def digests_before(library_copy):
    return load_digests(library_copy).digests()


def load_digests(root: Path):
    """The digests module of the library copy under ``root`` (it imports only the standard library)."""
    path = root / "vbishm" / "pipeline" / "digests.py"
    spec = importlib.util.spec_from_file_location("copied_digests", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def library_copy(tmp_path_factory):
    root = tmp_path_factory.mktemp("workflow")
    for folder in ("vbishm", "scripts"):
        ignore = shutil.ignore_patterns("__pycache__", "*.so")
        shutil.copytree(WORKFLOW / folder, root / folder, ignore=ignore)
    return root


@pytest.fixture(scope="module")
def warm_cache(library_copy, digests_before, tmp_path_factory) -> Path:
    """A digests cache written for the unedited copy (what a workflow start leaves)."""
    path = tmp_path_factory.mktemp("cache") / "code_digests.json"
    assert load_digests(library_copy).digests(path) == digests_before
    assert path.is_file()
    return path


@pytest.mark.parametrize("module", [*MODULES, "vbishm/features/_arma.c"])
def test_an_edit_to_a_module_changes_exactly_the_digests_of_the_scripts_importing_it(
    library_copy, digests_before, warm_cache, tmp_path, module
):
    before = digests_before
    path = library_copy / module
    original = path.read_bytes()
    # read through the cache the unedited sources left, as a workflow start after an edit does:
    # a cache that missed the edit would give the old digests
    cache = tmp_path / "code_digests.json"
    shutil.copy(warm_cache, cache)
    try:
        edit = b"\n/* an edit */\n" if module.endswith(".c") else b"\n# an edit\n"
        path.write_bytes(original + edit)
        after = load_digests(library_copy).digests(cache)
    finally:
        path.write_bytes(original)
    changed = {s for s in before if before[s] != after[s]}
    # the module's dotted name, or the kernel for its C source
    name = module.removesuffix(".py").removesuffix("/__init__").replace("/", ".")
    name = "vbishm.features.kernel" if module.endswith(".c") else name
    importing = {s.removesuffix(".py") for s in SCRIPTS if name in bytecode_closure(s)}
    assert changed <= importing, (module, changed - importing)
    assert changed == {s.removesuffix(".py") for s in SCRIPTS if name in digests.script_modules(s)}


def test_stored_digests_are_read_back_and_a_damaged_store_is_recomputed(
    library_copy, digests_before, warm_cache, tmp_path, monkeypatch
):
    module = load_digests(library_copy)
    cache = tmp_path / "code_digests.json"
    shutil.copy(warm_cache, cache)

    def parse_again(script):
        raise AssertionError(f"{script}'s digest recomputed")

    with monkeypatch.context() as patch:
        patch.setattr(module, "script_digest", parse_again)
        assert module.digests(cache) == digests_before  # read back: nothing parsed
        # a damaged store, still valid JSON: one digest's digit changed
        stored = json.loads(warm_cache.read_text())
        name = sorted(stored["digests"])[0]
        digit = stored["digests"][name][0]
        stored["digests"][name] = ("1" if digit == "0" else "0") + stored["digests"][name][1:]
        cache.write_text(json.dumps(stored))
        with pytest.raises(AssertionError, match="recomputed"):
            module.digests(cache)
    assert module.digests(cache) == digests_before
    for garbled in (b"", b"{not json", warm_cache.read_bytes()[:-9]):
        cache.write_bytes(garbled)
        assert module.digests(cache) == digests_before, garbled
        assert json.loads(cache.read_text())["digests"] == digests_before


def test_the_sources_key_covers_every_source_file_and_no_bytecode(library_copy, tmp_path):
    module = load_digests(library_copy)
    key = module.sources_key(library_copy / "vbishm", library_copy / "scripts")
    assert key == module.sources_key(library_copy / "vbishm", library_copy / "scripts")
    cache_dir = library_copy / "vbishm" / "__pycache__"
    cache_dir.mkdir(exist_ok=True)
    (cache_dir / "bytecode.pyc").write_bytes(b"\0")
    assert module.sources_key(library_copy / "vbishm", library_copy / "scripts") == key
    new = library_copy / "vbishm" / "new_module.py"
    new.write_text("")
    try:
        assert module.sources_key(library_copy / "vbishm", library_copy / "scripts") != key
    finally:
        new.unlink()


def test_no_job_script_imports_the_library_through_the_io_facade():
    """``vbishm.files.io`` re-exports every schema: through it an edit to one would rerun every job."""
    for script in SCRIPTS:
        assert "vbishm.files.io" not in digests.script_modules(script), script


def test_sideways_edits_rerun_nothing_of_another_family():
    """The floors the import graph must keep apart (each was joined before the schemas split)."""
    simulate = set(digests.script_modules("simulate_passage.py"))
    other_floors = ("vbishm.detection", "vbishm.features", "vbishm.measured")
    assert not {m for m in simulate if m.startswith(other_floors)}
    fit = set(digests.script_modules("fit_features.py"))
    assert "vbishm.features.deflection" not in fit and "vbishm.simulation.passage" not in fit
    deflection = set(digests.script_modules("deflection_features.py"))
    assert "vbishm.features.arima" not in deflection
    ingest = set(digests.script_modules("ingest_record.py"))
    assert "vbishm.simulation.passage" not in ingest and "vbishm.simulation.interaction" not in ingest
    for script in SCRIPTS:
        assert "vbishm.study.checks.cross_keys" not in digests.script_modules(script), script
