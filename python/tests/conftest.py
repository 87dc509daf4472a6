"""Fixtures of the navfuse module's tests: the repository, the navfuse command, the real
recordings in ../shared/datasets (tests that need one skip with a message when it is absent)."""
import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_DRIVE = str(REPO / "datasets" / "default" / "drive.log")
SHARED = REPO.parent / "shared" / "datasets"


def navfuse_binary():
    return os.environ.get("NAVFUSE_BINARY", str(REPO / "build" / "apps" / "navfuse"))


def run_command(*args, check=True):
    """Runs the navfuse command; returns the CompletedProcess (text)."""
    p = subprocess.run([navfuse_binary(), *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"navfuse {' '.join(args)} failed: {p.stderr}")
    return p


def shared(rel):
    """The path of a real recording, or skip the test when it is absent."""
    p = SHARED / rel
    if not p.exists():
        pytest.skip(f"real recording not present: {p}")
    return str(p)


def command_info(*paths):
    return json.loads(run_command("info", "--json", *paths).stdout)


@pytest.fixture(scope="session")
def default_drive():
    import navfuse
    return navfuse.read(DEFAULT_DRIVE)


@pytest.fixture(scope="session")
def default_compare(default_drive):
    import navfuse
    return navfuse.compare(default_drive)


@pytest.fixture(scope="session")
def command_compare(tmp_path_factory):
    """`navfuse compare` of the default drive: its output folder."""
    out = tmp_path_factory.mktemp("command_compare")
    run_command("compare", DEFAULT_DRIVE, "-o", str(out))
    return out
