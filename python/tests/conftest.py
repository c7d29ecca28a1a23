"""Fixtures for the keepout Python API tests.

Run by ctest (`python.pytest`) with PYTHONPATH=<build>/python,
KEEPOUT_CLI=<the keepout binary> and KEEPOUT_SOURCE_DIR=<repo>. Run by hand:

    PYTHONPATH=build/python KEEPOUT_CLI=build/keepout /usr/bin/python3 -m pytest -q python/tests
"""

import os
import subprocess
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def source_dir() -> Path:
    d = os.environ.get("KEEPOUT_SOURCE_DIR")
    return Path(d) if d else Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    path = os.environ.get("KEEPOUT_CLI")
    if not path:
        pytest.skip("KEEPOUT_CLI is not set (ctest sets it to the keepout binary)")
    return path


@pytest.fixture(scope="session")
def example1(source_dir) -> str:
    return str(source_dir / "scenarios" / "example1.toml")


@pytest.fixture(scope="session")
def run_cli(cli):
    """run_cli(*args, cwd=None) -> CompletedProcess (text mode, never raises on exit code)."""

    def run(*args, cwd=None):
        return subprocess.run([cli, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=120)

    return run
