"""Shared fixtures: the repository, the CLI binary the tests compare with, one Renderer."""

import os
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
#: Under CI every test must run: a missing GPU, CLI or Slurm is a failure, not a skip.
IN_CI = bool(os.environ.get("CI"))


def need(condition, why):
    """Skip (outside CI) or fail (in CI) when `condition` is false."""
    if not condition:
        if IN_CI:
            pytest.fail(f"required under CI: {why}")
        pytest.skip(why)


def find_cli():
    """The `undersea` CLI: $UNDERSEA_BIN, else the workspace's debug or release build, else PATH."""
    env = os.environ.get("UNDERSEA_BIN")
    if env:
        return env
    for profile in ("debug", "release"):
        p = REPO / "target" / profile / "undersea"
        if p.is_file():
            return str(p)
    return shutil.which("undersea")


@pytest.fixture(scope="session")
def cli():
    path = find_cli()
    need(path is not None, "the undersea CLI (cargo build -p undersea, or set UNDERSEA_BIN)")

    def run(*args, check=True):
        r = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"undersea {' '.join(map(str, args))} failed ({r.returncode}): {r.stderr}")
        return r

    run.path = path
    return run


@pytest.fixture(scope="session")
def renderer():
    import undersea

    try:
        return undersea.Renderer()
    except RuntimeError as e:
        need(False, f"a GPU adapter ({e})")
