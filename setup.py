"""The optional C part of asmm: the kept-neighbour search (asmm.memory._kept).

Everything else is in pyproject.toml.  Where no C compiler is found the
package installs without it and uses the numpy version of the same search,
which gives the same answers.
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension("asmm.memory._kept", ["src/asmm/memory/_kept.c"], optional=True,
                             extra_compile_args=["-O2", "-ffp-contract=off"])])
