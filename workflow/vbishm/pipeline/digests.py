"""Each job script's code digest: its source and every library module it imports.

A job's results depend on its script and on the library modules the script
imports, directly or through other modules. :func:`script_modules` finds
those by reading the import statements of the sources (every ``import`` and
``from ... import`` of ``vbishm``, at module level or inside a function, bar
those under ``if TYPE_CHECKING:``, which never run), so that no list kept by
hand can forget one. The workflow passes each script's digest to its rules as
a parameter, and Snakemake reruns a job whose parameters changed: an edit to a
module reruns exactly the jobs whose scripts import it.

A module that reads a non-Python source of its own (the ARIMA kernel's C
file) names it in a module-level ``EXTRA_SOURCES`` tuple, which the digest
covers too.

Reading the imports parses every module, 0.6 s at every ``snakemake`` start;
:func:`digests` can keep its answer in a file, keyed by a hash of every source
file's path and bytes (15 ms to compute), and reads it back while no source
has changed.
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]
SCRIPTS = PACKAGE.parent / "scripts"
"""The workflow's job scripts, one per kind of job."""
NAME = PACKAGE.name


def module_file(module: str) -> Path | None:
    """The source of a dotted ``vbishm`` module (a package's ``__init__.py``), None if there is none."""
    parts = module.split(".")
    if parts[0] != NAME:
        return None
    base = PACKAGE.joinpath(*parts[1:])
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = [NAME, *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


_BLOCKS = ("body", "orelse", "finalbody", "handlers", "cases")
"""The fields of a statement that hold statements: an import is a statement, so the walk
never descends into expressions (a fifth of the time of a full walk)."""


def _import_nodes(tree: ast.Module):
    """Every import statement that can run: all of them but those under ``if TYPE_CHECKING:``."""
    stack: list[ast.AST] = list(tree.body)
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
            continue
        skip_body = isinstance(node, ast.If) and _is_type_checking(node)
        for field in _BLOCKS:
            if not (skip_body and field == "body"):
                stack.extend(getattr(node, field, ()))


def _package_of(path: Path) -> str:
    """The package a module's relative imports start from."""
    name = _module_name(path)
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


@cache
def _tree(path: Path) -> ast.Module:
    """A source parsed once per process (a run parses each library module once)."""
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


@cache
def imported_modules(path: Path) -> frozenset[str]:
    """The ``vbishm`` modules that the source at ``path`` imports, as dotted names.

    ``from vbishm.a import b`` names ``vbishm.a`` and, when ``b`` is a module of
    its own, ``vbishm.a.b``; importing a module also runs its parent packages'
    ``__init__``, which :func:`script_modules` adds.
    """
    tree = _tree(path)
    found: set[str] = set()
    for node in _import_nodes(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
            continue
        if node.level:
            base = _package_of(path).split(".")
            base = base[: len(base) - node.level + 1]
            module = ".".join(base + ([node.module] if node.module else []))
        else:
            module = node.module or ""
        found.add(module)
        found.update(f"{module}.{alias.name}" for alias in node.names)
    return frozenset(m for m in found if module_file(m) is not None)


def _with_parents(module: str) -> list[str]:
    parts = module.split(".")
    return [".".join(parts[: i + 1]) for i in range(len(parts))]


@cache
def script_modules(script: str) -> tuple[str, ...]:
    """Every library module that the job script ``script`` (a file name in
    ``workflow/scripts``) imports, directly or through others, in name order."""
    todo = sorted(imported_modules(SCRIPTS / script))
    seen: set[str] = set()
    while todo:
        module = todo.pop()
        for name in _with_parents(module):
            if name not in seen and module_file(name) is not None:
                seen.add(name)
                todo.extend(imported_modules(module_file(name)))
    return tuple(sorted(seen))


@cache
def extra_sources(path: Path) -> tuple[Path, ...]:
    """The files named by a module's ``EXTRA_SOURCES`` (beside it), if it has one."""
    for node in _tree(path).body:
        targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
        if any(isinstance(t, ast.Name) and t.id == "EXTRA_SOURCES" for t in targets) and node.value:
            return tuple(path.with_name(name) for name in ast.literal_eval(node.value))
    return ()


def script_digest(script: str) -> str:
    """SHA-256 (16 hex digits) over a script and the sources of every module it imports."""
    h = hashlib.sha256()
    files = [SCRIPTS / script]
    for module in script_modules(script):
        path = module_file(module)
        files += [path, *extra_sources(path)]
    for path in files:
        h.update(path.relative_to(PACKAGE.parent).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def sources_key(package: Path = PACKAGE, scripts: Path = SCRIPTS) -> str:
    """SHA-256 over the path and bytes of every file of the library and the job scripts (bar
    bytecode and built extensions): what the digests are a function of."""
    h = hashlib.sha256()
    built = (".so", ".pyd")
    files = [p for p in package.rglob("*") if "__pycache__" not in p.parts and p.suffix not in built]
    for path in sorted(files) + sorted(scripts.glob("*.py")):
        if path.is_file():
            h.update(path.relative_to(package.parent).as_posix().encode() + b"\0")
            h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def _seal(key: str, found: dict[str, str]) -> str:
    return hashlib.sha256(json.dumps([key, found], sort_keys=True).encode()).hexdigest()


def _cached(cache_file: Path, key: str) -> dict[str, str] | None:
    """The digests stored for ``key``; None if absent, for other sources, or damaged."""
    try:
        stored = json.loads(cache_file.read_text())
        found, seal = stored["digests"], stored["seal"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    ok = isinstance(found, dict) and all(isinstance(v, str) for v in found.values())
    return found if ok and stored.get("sources") == key and seal == _seal(key, found) else None


def digests(cache_file: str | os.PathLike | None = None) -> dict[str, str]:
    """Each job script's digest, by its name without ``.py`` (``simulate_passage``).

    With ``cache_file``, the answer stored there for the same sources (:func:`sources_key`) is
    read back, sealed by a hash so that a damaged file is recomputed, not believed; otherwise
    it is computed and stored (written aside and renamed: runs side by side share the file).
    """
    if cache_file is None:
        return _computed()
    cache_file, key = Path(cache_file), sources_key()
    found = _cached(cache_file, key)
    if found is None:
        found = _computed()
        _store(cache_file, {"sources": key, "digests": found, "seal": _seal(key, found)})
    return found


def _computed() -> dict[str, str]:
    return {path.stem: script_digest(path.name) for path in sorted(SCRIPTS.glob("*.py"))}


def _store(cache_file: Path, content: dict) -> None:
    """Write aside and rename; a folder that cannot be written keeps no cache (not an error)."""
    tmp = cache_file.with_name(f"{cache_file.name}.{os.getpid()}.tmp")
    try:
        cache_file.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(content))
        os.replace(tmp, cache_file)
    except OSError:
        tmp.unlink(missing_ok=True)
