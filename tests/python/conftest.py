"""Fixtures of the Python suite (ctest runs it with PYTHONPATH at the build's python/ and HWM_BIN at the hwm
executable, so the module and the command line under test come from the same build)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

ROOT = Path(__file__).resolve().parents[2]
BUNNY = ROOT / "assets" / "bunny_semiregular.off"
SHARED = Path(os.environ.get("HWM_SHARED_DIR", ROOT.parent / "shared"))


@pytest.fixture(scope="session")
def hwm_bin():
    return os.environ.get("HWM_BIN", str(ROOT / "build" / "app" / "hwm"))


@pytest.fixture(scope="session")
def cli(hwm_bin):
    """Runs `hwm ARGS...`; with --json returns the parsed report."""
    def run(*args, check=True):
        p = subprocess.run([hwm_bin, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"hwm {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return json.loads(p.stdout) if "--json" in args and p.stdout else p
    return run
