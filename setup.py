"""The compiled ARIMA kernel, built when a C compiler is there; everything else is in pyproject.toml.

Without a compiler the install still succeeds (the kernel is optional): the
``statsmodels`` engine works, and a study that asks for the ``kalman`` engine
is refused when its config is checked, with what to do.
"""

import hashlib
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = "workflow/vbishm/features/_arma.c"
# the source's hash is compiled in, so that a build older than the source is detected on load
DIGEST = hashlib.sha256((Path(__file__).parent / SOURCE).read_bytes()).hexdigest()


class OptionalBuildExt(build_ext):
    def run(self):
        try:
            super().run()
        except Exception as exc:  # no compiler, no Python headers, ...
            self.warn(f"vbishm: the compiled ARIMA kernel was not built ({exc}); use engine: statsmodels")

    def build_extension(self, ext):
        try:
            super().build_extension(ext)
        except Exception as exc:
            self.warn(f"vbishm: the compiled ARIMA kernel was not built ({exc}); use engine: statsmodels")


setup(
    ext_modules=[
        Extension(
            "vbishm.features._arma",
            sources=[SOURCE],
            define_macros=[("VB_SOURCE_HASH", f'"{DIGEST}"')],
            optional=True,
        )
    ],
    cmdclass={"build_ext": OptionalBuildExt},
)
