"""pip / setuptools entry point of the Python package `keepout`.

The extension keepout._core is built by the project's own CMake build (the
same one `make` drives), not by setuptools' compiler: build_ext configures
the repository in Release with this interpreter, builds the `_core` target
and copies the module into the wheel. The pure-Python files come from
python/keepout/. Offline install, no build isolation:

    /usr/bin/python3 -m pip install --no-build-isolation --break-system-packages --target /tmp/kpip .

Environment: KEEPOUT_BUILD_JOBS (default 2) parallel compile jobs.
Everything setuptools and CMake write goes to build/pip/ (git-ignored).
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
BUILD_BASE = "build/pip"  # relative to ROOT, inside the git-ignored build/


def project_version() -> str:
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"project\(\s*keepout\s+VERSION\s+([0-9.]+)", text)
    if not m:
        raise RuntimeError("cannot read the project version from CMakeLists.txt")
    return m.group(1)


class CMakeBuild(build_ext):
    """Builds keepout._core with CMake and copies it where setuptools expects the extension."""

    def build_extension(self, ext: Extension) -> None:
        cmake = shutil.which("cmake")
        if not cmake:
            raise RuntimeError("building keepout needs cmake (Debian: apt-get install cmake), see README.md")
        build_dir = Path(self.build_temp).resolve() / "cmake"
        subprocess.check_call([
            cmake, "-S", str(ROOT), "-B", str(build_dir),
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython_EXECUTABLE={sys.executable}",
            "-DKEEPOUT_BUILD_TESTS=OFF",
            "-DKEEPOUT_BUILD_BENCH=OFF",
            "-DKEEPOUT_BUILD_APPS=OFF",
            "-DKEEPOUT_BUILD_PYTHON=ON",
        ])
        jobs = os.environ.get("KEEPOUT_BUILD_JOBS", "2")
        subprocess.check_call([cmake, "--build", str(build_dir), "--target", "_core", "keepout_python_files",
                               "-j", jobs])
        built = build_dir / "python" / "keepout"
        dest = Path(self.get_ext_fullpath(ext.name))
        modules = sorted(built.glob("_core*" + Path(dest.name).suffix))
        if len(modules) != 1:
            raise RuntimeError(f"expected one built keepout._core in {built}, found {modules}")
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(modules[0], dest)


os.makedirs(ROOT / BUILD_BASE, exist_ok=True)

setup(
    name="keepout",
    version=project_version(),
    description="Constrained geometric fixed-time sliding-mode attitude control on SO(3): "
                "Python bindings of the keepout C++ library",
    long_description=(ROOT / "docs" / "python.md").read_text() if (ROOT / "docs" / "python.md").exists() else "",
    long_description_content_type="text/markdown",
    python_requires=">=3.9",
    packages=["keepout"],
    package_dir={"keepout": "python/keepout"},
    package_data={"keepout": ["*.pyi", "py.typed"]},
    exclude_package_data={"keepout": ["*.cpp", "*.hpp"]},
    ext_modules=[Extension("keepout._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    options={
        "build": {"build_base": BUILD_BASE},
        "egg_info": {"egg_base": BUILD_BASE},
    },
)
