"""The compiled ARMA kernel; everything else is declared in pyproject.toml."""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension("vbishm._arma", sources=["workflow/vbishm/_arma.c"]),
    ]
)
