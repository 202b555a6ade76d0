"""Builds the C kernels; everything else is configured in pyproject.toml.

Seven hot loops run in C, each behind a typed Python facade and tested against a numpy oracle
kept in tests/: the text-log token scanner (matchlab/io/_scan.c), the bounded Voronoi edges
(matchlab/spatial/_voronoi.c), the closed-hub enumeration (LCM over bitsets,
matchlab/concepts/mining/_lcm.c), the ranked exact hub search
(matchlab/concepts/mining/_ranked.c), the controller's exact selection and placement
(matchlab/control/_selection.c), its point classification (matchlab/control/_segments.c)
and the lab's tracking filter (matchlab/lab/_tracking.c).
They are required: without a C compiler the install stops, saying so.
"""

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class RequiredBuildExt(build_ext):
    def build_extension(self, ext):
        try:
            super().build_extension(ext)
        except Exception as exc:
            raise SystemExit(f"error: matchlab's C kernel {ext.name} did not build ({exc}). matchlab needs a C "
                             f"compiler and the Python headers (Debian: apt-get install gcc python3-dev).") from exc


setup(
    ext_modules=[
        Extension("matchlab.io._scan", ["backend/matchlab/io/_scan.c"], extra_compile_args=["-O2"]),
        Extension("matchlab.spatial._voronoi", ["backend/matchlab/spatial/_voronoi.c"], extra_compile_args=["-O2"]),
        Extension("matchlab.concepts.mining._lcm", ["backend/matchlab/concepts/mining/_lcm.c"], extra_compile_args=["-O2"]),
        Extension("matchlab.concepts.mining._ranked", ["backend/matchlab/concepts/mining/_ranked.c"], extra_compile_args=["-O2"]),
        Extension("matchlab.control._selection", ["backend/matchlab/control/_selection.c"], extra_compile_args=["-O2"]),
        # -ffp-contract=off: no fused multiply-adds, so the kernel agrees bit for bit with its numpy oracle;
        # -fno-math-errno: sqrt is the bare instruction (no errno branch; the same correctly rounded bits)
        Extension("matchlab.control._segments", ["backend/matchlab/control/_segments.c"],
                  extra_compile_args=["-O2", "-fno-math-errno", "-ffp-contract=off"]),
        Extension("matchlab.lab._tracking", ["backend/matchlab/lab/_tracking.c"],
                  extra_compile_args=["-O2", "-ffp-contract=off"]),
    ],
    cmdclass={"build_ext": RequiredBuildExt},
)
