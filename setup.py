"""The compiled kernels of the per-tick sensor pipeline (sim3d/_kernels.c); everything else
is in pyproject.toml. Optional: without a C compiler the package installs without them and
the same stages run their numpy code (sim3d/kernels.py), with the same numbers."""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "sim3d._kernels",
            sources=["sim3d/_kernels.c"],
            # a * b + c stays two roundings, as in numpy, whatever CFLAGS a machine sets.
            extra_compile_args=["-O2", "-ffp-contract=off"],
            optional=True,
        )
    ]
)
