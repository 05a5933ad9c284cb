"""Build the extension: csrc/ compiled with the core's strict flags, then linked into the
Cython binding (whose generated C gets the same float flags, no -Werror). Each object is
recompiled only when its source or a csrc header is newer, so after a change in one
csrc file `make build` recompiles that file and relinks (about a second)."""

import os
from glob import glob

from Cython.Build import cythonize
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

CORE_FLAGS = [
    "-std=c99",
    "-O2",
    "-ffp-contract=off",
    "-fno-math-errno",
    "-Wall",
    "-Wextra",
    "-Werror",
]
BINDING_FLAGS = ["-O2", "-ffp-contract=off", "-fno-math-errno"]
HEADERS = sorted(glob("csrc/*.h"))


class BuildWithCore(build_ext):
    def _objects(self, sources, flags, include_dirs):
        out = []
        for src in sources:
            obj = self.compiler.object_filenames([src], output_dir=self.build_temp)[0]
            stale = (
                self.force
                or not os.path.exists(obj)
                or any(os.path.getmtime(f) > os.path.getmtime(obj) for f in [src, *HEADERS])
            )
            if stale:
                self.compiler.compile(
                    [src],
                    output_dir=self.build_temp,
                    include_dirs=include_dirs,
                    extra_postargs=flags,
                )
            out.append(obj)
        return out

    def build_extension(self, ext):
        if ext.name != "hexapod._core":  # the simulation's own: no core in it
            return super().build_extension(ext)
        core = self._objects(sorted(glob("csrc/*.c")), CORE_FLAGS, ["csrc"])
        binding = self._objects(ext.sources, BINDING_FLAGS, ext.include_dirs)
        ext.depends = sorted(set(ext.depends) | set(ext.sources))
        ext.sources, ext.extra_objects = [], core + binding  # compiled above: link only
        super().build_extension(ext)


setup(
    ext_modules=cythonize(
        [
            Extension(
                "hexapod._core",
                ["hexapod/_core.pyx"],
                include_dirs=["csrc"],
                depends=sorted(glob("csrc/*.c") + HEADERS),
            ),
            Extension(
                "hexapod.sim._contacts",
                ["hexapod/sim/_contacts.pyx"],
                extra_compile_args=BINDING_FLAGS,
            ),
        ],  # relink on change
        compiler_directives={"language_level": 3, "embedsignature": True},
    ),
    cmdclass={"build_ext": BuildWithCore},
)
