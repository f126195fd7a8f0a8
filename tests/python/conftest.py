"""Fixtures of the Python API tests (docs/python.md), run by ctest as `python.api`.

The relray module is imported from the build tree (PYTHONPATH=<build>/python, set by
tests/CMakeLists.txt); the CLI it is compared with is the same build's relray binary
(RELRAY_BIN), run as a subprocess. EXRs are read with OpenImageIO's Python binding, a
reader independent of relray's own.
"""

import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("RELRAY_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
RELRAY = str(pathlib.Path(os.environ.get("RELRAY_BIN", SOURCE / "build" / "relray")).resolve())
BUILD = pathlib.Path(os.environ.get("RELRAY_BUILD_DIR", pathlib.Path(RELRAY).parent)).resolve()


def run_cli(*args, check=True, cwd=None):
    """Runs `relray ARGS...`; returns the CompletedProcess (text)."""
    p = subprocess.run([RELRAY, *map(str, args)], capture_output=True, text=True, cwd=cwd or SOURCE, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError(f"relray {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


def cli_error(*args):
    """The CLI's one-line error for ARGS, without its "relray: error: " prefix."""
    p = run_cli(*args, check=False)
    assert p.returncode != 0, f"relray {args} succeeded"
    lines = [l for l in p.stderr.splitlines() if l.startswith("relray: error: ")]
    assert len(lines) == 1, p.stderr
    return lines[0][len("relray: error: ") :]


@pytest.fixture(scope="session")
def source():
    return SOURCE


@pytest.fixture(scope="session")
def build_dir():
    return BUILD
