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


def stable_pybind11_dir(build_dir):
    """pybind11's CMake dir, from a copy made once per pybind11 version in the build tree.

    Each isolated build (`pip install .`) installs pybind11 afresh in a new temporary place:
    its path in the compile flags and its new file times would recompile every binding on
    every reinstall. The copy keeps both as they were while the version stays the same.
    """
    import pybind11

    src = Path(pybind11.__file__).resolve().parent
    dst = build_dir / "_deps" / f"pybind11-{pybind11.__version__}"
    if not (dst / "include" / "pybind11" / "pybind11.h").is_file():
        tmp = dst.with_name(dst.name + ".partial")
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(src, tmp, ignore=shutil.ignore_patterns("__pycache__"))
        shutil.rmtree(dst, ignore_errors=True)
        tmp.rename(dst)
    return dst / Path(pybind11.get_cmake_dir()).resolve().relative_to(src)


class CMakeBuild(build_ext):
    """Configure and build the whole C++ tree with Python on, install _core beside the package."""

    def build_extension(self, ext):
        out_dir = Path(self.get_ext_fullpath(ext.name)).resolve().parent
        # One CMake tree per interpreter (build/python-cp311, ...): a tree configured for one
        # Python finds no development files for another. SPIDAR_BUILD_DIR overrides it.
        tag = f"cp{sys.version_info.major}{sys.version_info.minor}"
        build_dir = Path(os.environ.get("SPIDAR_BUILD_DIR", ROOT / "build" / f"python-{tag}")).resolve()
        build_dir.mkdir(parents=True, exist_ok=True)
        cfg = os.environ.get("SPIDAR_BUILD_TYPE", "Release")
        args = [
            f"-DCMAKE_BUILD_TYPE={cfg}",
            "-DSPIDAR_BUILD_PYTHON=ON",
            "-DSPIDAR_BUILD_TESTS=OFF",
            "-DSPIDAR_BUILD_BENCH=OFF",
            f"-DPython3_EXECUTABLE={sys.executable}",
            f"-Dpybind11_DIR={stable_pybind11_dir(build_dir)}",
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
