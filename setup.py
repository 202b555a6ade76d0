"""Builds the optional C token scanner; everything else is configured in pyproject.toml.

If no C compiler is available the build carries on without it and matchlab uses the
pure-Python scanner (same results, several times slower on large logs).
"""

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class OptionalBuildExt(build_ext):
    def run(self):
        try:
            super().run()
        except Exception as exc:  # noqa: BLE001 - any compiler failure means "no extension"
            print(f"warning: C scanner not built ({exc}); using the pure-Python scanner")

    def build_extension(self, ext):
        try:
            super().build_extension(ext)
        except Exception as exc:  # noqa: BLE001
            print(f"warning: {ext.name} not built ({exc}); using the pure-Python scanner")


setup(
    ext_modules=[Extension("matchlab.io._scan", ["backend/matchlab/io/_scan.c"], extra_compile_args=["-O2"])],
    cmdclass={"build_ext": OptionalBuildExt},
)
