"""The house rules: snakemake --lint, snakefmt and ruff are clean."""

import shutil
import sys
from pathlib import Path

import pytest
from helpers.workflow import run_bounded

REPO = Path(__file__).resolve().parents[1]


def run(*cmd):
    return run_bounded(list(cmd), " ".join(cmd), 300, cwd=REPO)


def test_snakemake_lint_is_clean():
    out = run(sys.executable, "-m", "snakemake", "--lint")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Lints for" not in out.stdout + out.stderr


@pytest.mark.skipif(shutil.which("snakefmt") is None, reason="snakefmt not installed")
def test_rules_are_snakefmt_formatted():
    out = run("snakefmt", "--check", "Snakefile", "workflow/rules")
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.skipif(shutil.which("ruff") is None, reason="ruff not installed")
def test_ruff_is_clean():
    out = run("ruff", "check", ".")
    assert out.returncode == 0, out.stdout + out.stderr
