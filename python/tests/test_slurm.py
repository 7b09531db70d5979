"""The documented Slurm array (docs/examples/slurm_batch.sbatch) on a real single-node Slurm.

Submits the documented sweep (its 15 items at a quarter of the pixels, to keep
CI short) as 3 shards, cancels one shard while it runs and submits it again,
then checks that the shards' union equals one unsharded run bit for bit, with
no item twice and no partial file.
"""

import json
import time

import pytest

import slurm_cluster
from conftest import REPO, need

DOCUMENTED_SWEEP = REPO / "scenes" / "sweeps" / "chlorophyll_by_depth.toml"
SCRIPT = REPO / "docs" / "examples" / "slurm_batch.sbatch"


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    need(slurm_cluster.available(), "Slurm and munge as root (apt-get install slurm-wlm munge)")
    c = slurm_cluster.Cluster(tmp_path_factory.mktemp("slurm"))
    c.start()
    yield c
    c.stop()


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """The documented sweep, its scene made absolute and its images 160x90 instead of 320x180."""
    text = DOCUMENTED_SWEEP.read_text()
    scene = (DOCUMENTED_SWEEP.parent / "../default.toml").resolve()
    small = text.replace('scene = "../default.toml"', f'scene = "{scene}"').replace("render.width=320", "render.width=160").replace("render.height=180", "render.height=90")
    assert all(k in small for k in ("render.width=160", "render.height=90", f'scene = "{scene}"')), "the documented sweep changed: update this fixture"
    path = tmp_path_factory.mktemp("sweep") / "chlorophyll_by_depth_small.toml"
    path.write_text(small)
    return path


def lines(path):
    return [json.loads(l) for l in path.read_text().splitlines() if l.strip()] if path.exists() else []


def wait(cluster, job, timeout_s=1800):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        if not cluster.run("squeue", "-h", "-j", job, check=False).strip():
            return
        time.sleep(1.0)
    raise AssertionError(f"job {job} did not finish: {cluster.run('squeue', check=False)}\n{cluster.logs()}")


def submit(cluster, sweep, out, logs, array):
    env = f"ALL,SWEEP={sweep},OUT={out},SHARDS=3,UNDERSEA={cluster.undersea}"
    return cluster.run("sbatch", "--parsable", f"--array={array}", f"--export={env}", f"--chdir={REPO}", f"--output={logs}/task-%A_%a.log", SCRIPT).strip().split(";")[0]


def test_the_documented_array_job_equals_one_unsharded_run(cluster, cli, sweep, tmp_path):
    cluster.undersea = cli.path
    whole, sharded, logs = tmp_path / "whole", tmp_path / "sharded", tmp_path / "logs"
    logs.mkdir()
    job = submit(cluster, sweep, sharded, logs, "1-3")
    # Cancel shard 2 once it has finished its first item, mid-sweep.
    m2 = sharded / "manifest-2-of-3.jsonl"
    deadline = time.time() + 900
    while not lines(m2) and time.time() < deadline:
        time.sleep(0.2)
    assert lines(m2), f"shard 2 never finished an item: {cluster.logs()}"
    cluster.run("scancel", f"{job}_2")
    wait(cluster, job)
    cut = len(lines(m2))
    assert 1 <= cut < 5, f"shard 2 should have been cut short (5 items), had {cut}"
    # Submitted again, shard 2 resumes: only its missing items render.
    again = submit(cluster, sweep, sharded, logs, "2")
    wait(cluster, again)
    log = next(logs.glob(f"task-{again}_2.log")).read_text()
    assert f"({cut} already done)" in log, log

    cli("batch", sweep, "--out", whole)
    ids = [l["id"] for l in lines(whole / "manifest.jsonl")]
    assert len(ids) == 15
    union = []
    for i in (1, 2, 3):
        shard = lines(sharded / f"manifest-{i}-of-3.jsonl")
        assert all(l["index"] % 3 == i - 1 for l in shard), f"shard {i} rendered another shard's item"
        union += [l["id"] for l in shard]
    assert sorted(union) == sorted(ids), "every item exactly once"
    for item in ids:
        for ext in (".npy", ".png", ".toml"):
            assert (sharded / f"{item}{ext}").read_bytes() == (whole / f"{item}{ext}").read_bytes(), item + ext
    # Whole files only: nothing beside the items and manifests (no temporary file of the cancelled task is left visible).
    visible = {p.name for p in sharded.iterdir() if not p.name.startswith(".")}
    expected = {f"{i}{e}" for i in ids for e in (".npy", ".png", ".toml")} | {f"manifest-{i}-of-3.jsonl" for i in (1, 2, 3)}
    assert visible == expected, visible ^ expected
