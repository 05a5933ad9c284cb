"""Build the extension: csrc/ compiled with the core's strict flags, then linked
into the Cython binding (whose generated C gets the same float flags, no -Werror)."""
from glob import glob

from Cython.Build import cythonize
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

CORE_FLAGS = ["-std=c99", "-O2", "-ffp-contract=off", "-fno-math-errno",
              "-Wall", "-Wextra", "-Werror"]
BINDING_FLAGS = ["-O2", "-ffp-contract=off", "-fno-math-errno"]


class BuildWithCore(build_ext):
    def build_extension(self, ext):
        objects = self.compiler.compile(sorted(glob("csrc/*.c")), output_dir=self.build_temp,
                                        include_dirs=["csrc"], extra_postargs=CORE_FLAGS)
        ext.extra_objects = objects
        super().build_extension(ext)


setup(
    ext_modules=cythonize(
        [Extension("hexapod._core", ["hexapod/_core.pyx"], include_dirs=["csrc"],
                   extra_compile_args=BINDING_FLAGS,
                   depends=sorted(glob("csrc/*.c") + glob("csrc/*.h")))],  # rebuild on change
        compiler_directives={"language_level": 3, "embedsignature": True}),
    cmdclass={"build_ext": BuildWithCore},
)
