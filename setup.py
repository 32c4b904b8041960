"""Builds the spidar._core extension through CMake; metadata lives in pyproject.toml."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """Configure and build the whole C++ tree with Python on, install _core beside the package."""

    def build_extension(self, ext):
        import pybind11

        out_dir = Path(self.get_ext_fullpath(ext.name)).resolve().parent
        build_dir = Path(os.environ.get("SPIDAR_BUILD_DIR", ROOT / "build" / "python")).resolve()
        build_dir.mkdir(parents=True, exist_ok=True)
        cfg = os.environ.get("SPIDAR_BUILD_TYPE", "Release")
        args = [
            f"-DCMAKE_BUILD_TYPE={cfg}",
            "-DSPIDAR_BUILD_PYTHON=ON",
            "-DSPIDAR_BUILD_TESTS=OFF",
            "-DSPIDAR_BUILD_BENCH=OFF",
            f"-DPython3_EXECUTABLE={sys.executable}",
            f"-Dpybind11_DIR={pybind11.get_cmake_dir()}",
            f"-DCMAKE_LIBRARY_OUTPUT_DIRECTORY={out_dir}",
        ]
        jobs = os.environ.get("SPIDAR_BUILD_JOBS", str(os.cpu_count() or 2))
        subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build_dir), *args])
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "_core", "-j", jobs])


class BuildPyWithRobot(build_py):
    """Ship the robot description inside the package (spidar/data/*.urdf)."""

    def run(self):
        super().run()
        data = Path(self.build_lib) / "spidar" / "data"
        data.mkdir(parents=True, exist_ok=True)
        for urdf in (ROOT / "urdf").glob("*.urdf"):
            shutil.copy2(urdf, data / urdf.name)


setup(
    ext_modules=[CMakeExtension("spidar._core")],
    cmdclass={"build_ext": CMakeBuild, "build_py": BuildPyWithRobot},
)
