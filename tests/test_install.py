"""The compiled kernel installs everywhere or says why: no compiler, a removed build, a stale build."""

import os
import shutil
import sys
import venv
from pathlib import Path

import pytest
import yaml
from helpers.workflow import run_bounded

REPO = Path(__file__).resolve().parents[1]
TINY = yaml.safe_load((REPO / "tests/data/tiny.yaml").read_text())

pytestmark = pytest.mark.workflow

IGNORE = shutil.ignore_patterns(
    ".git", "results", ".snakemake", "__pycache__", "*.so", "*.pyd", "*.egg-info", "build",
    ".venv", ".v", ".ci-venv", "benchmarks", "docs", ".pytest_cache", ".ruff_cache",
)  # fmt: skip


def checkout_without_kernel(path: Path) -> Path:
    shutil.copytree(REPO, path, ignore=IGNORE)
    return path


def run(cmd, cwd, timeout=600, **env):
    what = f"{' '.join(map(str, cmd))} in {cwd}"
    return run_bounded([str(c) for c in cmd], what, timeout, cwd=cwd, env={**os.environ, **env})


@pytest.fixture(scope="module")
def no_compiler(tmp_path_factory):
    """This project installed as the README says (``pip install -e .``), into a fresh venv of its
    own, where no C compiler can be found: what a user's machine gives, whatever the running
    environment or the base interpreter happens to hold (the venv sees neither)."""
    root = tmp_path_factory.mktemp("nocc")
    src = checkout_without_kernel(root / "src")
    env_dir = root / "venv"
    venv.create(env_dir, with_pip=True)
    python = env_dir / "bin" / "python"
    # CC names a compiler that does not exist, and PATH holds no gcc/cc/clang
    bare = root / "bin"
    bare.mkdir()
    for tool in ("git", "sh", "env", "which"):
        if shutil.which(tool):
            (bare / tool).symlink_to(shutil.which(tool))
    path = os.pathsep.join([str(env_dir / "bin"), str(bare)])
    # the dependencies come from PyPI (or pip's cache of them) as wheels; none needs a compiler
    out = run([str(python), "-m", "pip", "install", "-e", str(src)], root, 900, CC="no-such-cc", PATH=path)
    return {"src": src, "python": python, "install": out, "path": path}


def test_pip_install_succeeds_without_a_compiler_and_says_so(no_compiler):
    out = no_compiler["install"]
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    status = run(
        [str(no_compiler["python"]), "-c", "from vbishm.features import kernel; print(kernel.status())"],
        no_compiler["src"].parent,
    )
    assert "is not built" in status.stdout and "statsmodels" in status.stdout, status


def study(src: Path, engine: str) -> Path:
    cfg = yaml.safe_load(yaml.safe_dump(TINY))
    cfg["features"]["arima"]["engine"] = engine
    (src / "config" / "config.yaml").write_text(yaml.safe_dump(cfg))
    return src


@pytest.fixture(scope="module")
def no_compiler_study(no_compiler):
    """The tiny study run in that venv: ``snakemake -j2``, as the README's first command."""
    assert no_compiler["install"].returncode == 0, no_compiler["install"].stderr[-2000:]
    src = study(no_compiler["src"], "statsmodels")
    snakemake = [str(no_compiler["python"]), "-m", "snakemake"]
    return src, snakemake, run([*snakemake, "-j2"], src, PATH=no_compiler["path"])


def test_tiny_study_runs_with_statsmodels_where_the_kernel_is_not_built(no_compiler_study):
    src, _, out = no_compiler_study
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    assert (src / "results/tiny/detection.nc").exists()


def test_the_report_builds_with_the_first_commands_install_alone(no_compiler_study, no_compiler):
    """``snakemake --report`` right after ``pip install -e .``: nothing more to install."""
    src, snakemake, ran = no_compiler_study
    assert ran.returncode == 0, ran.stderr[-2000:]
    out = run([*snakemake, "--report", "results/tiny/report.html"], src, PATH=no_compiler["path"])
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    assert "Study tiny: the answer" in (src / "results/tiny/report.html").read_text()


def test_kalman_without_its_kernel_fails_before_any_job(tmp_path):
    src = study(checkout_without_kernel(tmp_path / "src"), "kalman")
    out = run([sys.executable, "-m", "snakemake", "-j2"], src)
    assert out.returncode != 0
    text = out.stdout + out.stderr
    assert "features.arima.engine" in text and "not built" in text and "statsmodels" in text
    assert not (src / "results").exists()


def test_a_stale_kernel_build_is_detected(tmp_path):
    src = checkout_without_kernel(tmp_path / "src")
    built = next(p for p in (REPO / "workflow/vbishm/features").glob("_arma*") if p.suffix in (".so", ".pyd"))
    shutil.copy2(built, src / "workflow/vbishm/features" / built.name)
    check = [sys.executable, "-c", "from vbishm.features import kernel; print(kernel.status())"]
    env = {"PYTHONPATH": str(src / "workflow")}
    assert run(check, tmp_path, **env).stdout.strip() == "None"
    with open(src / "workflow/vbishm/features/_arma.c", "a") as fh:
        fh.write("\n/* an edit */\n")
    out = run(check, tmp_path, **env).stdout
    assert "stale" in out and "_arma.c" in out, out


def test_a_wheel_holds_every_module_of_the_library(no_compiler, tmp_path):
    """``pip install .`` (not editable) installs from a wheel: every module of the library must
    be in it (a hand-kept package list once left vbishm.files and vbishm.outputs.plots out)."""
    src = checkout_without_kernel(tmp_path / "src")
    wheel_of = [no_compiler["python"], "-m", "pip", "wheel", "--no-deps", "-w", tmp_path, src]
    out = run(wheel_of, tmp_path, 600, CC="no-such-cc", PATH=no_compiler["path"])
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    import zipfile

    (wheel,) = tmp_path.glob("vbishm-*.whl")
    held = {n for n in zipfile.ZipFile(wheel).namelist() if n.startswith("vbishm/") and n.endswith(".py")}
    library = src / "workflow"
    sources = {p.relative_to(library).as_posix() for p in (library / "vbishm").rglob("*.py")}
    assert sources - held == set(), f"modules missing from the wheel: {sorted(sources - held)}"
