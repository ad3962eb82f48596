"""Fixtures of the peer tests: the `impactless` binary and the files it writes.

The binary is $IMPACTLESS_BIN (set by .ci/run), else target/debug/impactless after a
`cargo build`. The peers (Pinocchio, MuJoCo) are imported at module level in the tests, so
a peer that is not installed fails the run: nothing is skipped.
"""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def binary():
    path = os.environ.get("IMPACTLESS_BIN")
    if path:
        return pathlib.Path(path).resolve()
    subprocess.run(["cargo", "build", "--quiet"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "impactless"


@pytest.fixture(scope="session")
def run(binary):
    """Runs the binary with `args`; returns standard output (a non-zero exit fails)."""

    def call(*args):
        done = subprocess.run(
            [str(binary), *map(str, args)], capture_output=True, text=True
        )
        assert done.returncode == 0, f"impactless {' '.join(map(str, args))}: {done.stderr}"
        return done.stdout

    return call
