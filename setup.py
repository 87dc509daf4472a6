"""pip install of the navfuse Python module, offline with Debian's setuptools:

    python3 -m venv --system-site-packages .venv
    .venv/bin/pip install --no-build-isolation .

The module is the one the CMake build makes (build/python/, scripts/setup.sh); when it is not
there yet, this configures and builds it into build/ first. Nothing is downloaded.
"""
import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.join(HERE, "build")


def built_module():
    return glob.glob(os.path.join(BUILD, "python", "navfuse.cpython-*.so"))


class BuildWithCMake(build_ext):
    """Copies build/python/navfuse*.so and its stub into the wheel, building them if missing."""

    def run(self):
        if not built_module():
            subprocess.check_call(["cmake", "-S", HERE, "-B", BUILD, "-G", "Ninja",
                                   "-DCMAKE_BUILD_TYPE=Release", "-DNAVFUSE_PYTHON=ON",
                                   f"-DPython_EXECUTABLE={sys.executable}"])
            subprocess.check_call(["cmake", "--build", BUILD, "--target", "navfuse_python"])
        modules = built_module()
        if not modules:
            sys.exit("setup.py: the CMake build made no build/python/navfuse*.so (is "
                     "pybind11-dev installed? scripts/setup.sh installs it)")
        os.makedirs(self.build_lib, exist_ok=True)
        for f in modules + [os.path.join(HERE, "python", "navfuse.pyi")]:
            shutil.copy2(f, self.build_lib)


setup(
    name="navfuse",
    version="0.1.0",
    description="navfuse from Python: the navfuse library (read, calibrate, filter, smooth, "
    "compare, simulate) returning numpy arrays",
    ext_modules=[Extension("navfuse", sources=[])],  # made by CMake, copied by BuildWithCMake
    cmdclass={"build_ext": BuildWithCMake},
    options={"build": {"build_base": os.path.join("build", "setuptools")}},  # beside CMake's
    install_requires=[],
    python_requires=">=3.9",
)
