"""The cluster files the docs show are valid: the Kubernetes job against the
Kubernetes API schemas (kubernetes-validate, offline, strict), the Slurm
script by bash's parser (it runs for real in test_slurm.py)."""

import shutil
import subprocess
import sys
import pathlib

from conftest import REPO, need

JOB = REPO / "docs" / "examples" / "k8s_indexed_job.yaml"


def validator():
    exe = pathlib.Path(sys.executable).parent / "kubernetes-validate"
    return str(exe) if exe.exists() else shutil.which("kubernetes-validate")


def test_the_kubernetes_job_passes_the_api_schema_and_a_broken_one_does_not(tmp_path):
    tool = validator()
    need(tool is not None, "kubernetes-validate (pip install kubernetes-validate)")
    ok = subprocess.run([tool, "--strict", JOB], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert "passed for resource job/undersea-dataset" in ok.stdout + ok.stderr
    broken = tmp_path / "broken.yaml"
    broken.write_text(JOB.read_text().replace("completions: 16", 'completions: "sixteen"'))
    bad = subprocess.run([tool, "--strict", broken], capture_output=True, text=True)
    assert bad.returncode != 0 and "spec.completions" in bad.stdout + bad.stderr
    assert "robotics.md" in JOB.read_text() and "examples/k8s_indexed_job.yaml" in (REPO / "docs" / "robotics.md").read_text()


def test_the_slurm_script_parses():
    script = REPO / "docs" / "examples" / "slurm_batch.sbatch"
    r = subprocess.run(["bash", "-n", script], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "examples/slurm_batch.sbatch" in (REPO / "docs" / "robotics.md").read_text()
