"""A single-node Slurm cluster on this machine, for the tests (Debian's slurm-wlm and munge).

munged, slurmctld and slurmd run as the current user (root in CI) with a
configuration in a temporary folder: ProctrackType=proctrack/linuxproc and
TaskPlugin=task/none, which need neither cgroups nor systemd.
"""

import os
import pathlib
import shutil
import socket
import subprocess
import time

TOOLS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo")


def available():
    """Whether the daemons and commands are installed (and we may run them: root)."""
    return all(shutil.which(t) or os.path.exists(f"/usr/sbin/{t}") for t in TOOLS) and os.geteuid() == 0


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _tool(name):
    return shutil.which(name) or f"/usr/sbin/{name}"


class Cluster:
    def __init__(self, root: pathlib.Path):
        self.root = pathlib.Path(root)
        self.procs = []
        self.host = socket.gethostname().split(".")[0]
        self.conf = self.root / "slurm.conf"
        self.env = {**os.environ, "SLURM_CONF": str(self.conf)}

    def start(self, timeout_s=60):
        r = self.root
        for d in ("state", "spool", "munge", "log"):
            (r / d).mkdir(parents=True, exist_ok=True)
        # munge: a key of our own and a socket in our folder.
        key = r / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        sock = r / "munge" / "munge.socket"
        self.env["MUNGE_SOCKET"] = str(sock)  # read by nothing in Slurm; kept for debugging
        subprocess.run(
            [_tool("munged"), "--force", f"--key-file={key}", f"--socket={sock}", f"--pid-file={r / 'munge' / 'munged.pid'}", f"--log-file={r / 'log' / 'munged.log'}", f"--seed-file={r / 'munge' / 'seed'}"],
            check=True,
        )
        cpus = os.cpu_count() or 1
        hw = subprocess.run([_tool("slurmd"), "-C"], capture_output=True, text=True).stdout
        memory = next((w.split("=")[1] for w in hw.split() if w.startswith("RealMemory=")), "1000")
        self.conf.write_text(
            "\n".join(
                [
                    "ClusterName=undersea-test",
                    f"SlurmctldHost={self.host}",
                    "AuthType=auth/munge",
                    "CredType=cred/munge",
                    f"AuthInfo=socket={sock}",
                    "ProctrackType=proctrack/linuxproc",
                    "TaskPlugin=task/none",
                    f"SlurmUser={os.environ.get('USER', 'root') if os.geteuid() else 'root'}",
                    f"StateSaveLocation={r / 'state'}",
                    f"SlurmdSpoolDir={r / 'spool'}",
                    f"SlurmctldPidFile={r / 'slurmctld.pid'}",
                    f"SlurmdPidFile={r / 'slurmd.pid'}",
                    f"SlurmctldLogFile={r / 'log' / 'slurmctld.log'}",
                    f"SlurmdLogFile={r / 'log' / 'slurmd.log'}",
                    f"SlurmctldPort={_free_port()}",
                    f"SlurmdPort={_free_port()}",
                    "ReturnToService=2",
                    "SchedulerType=sched/backfill",
                    "SelectType=select/cons_tres",
                    "SelectTypeParameters=CR_CPU",
                    "MpiDefault=none",
                    "JobAcctGatherType=jobacct_gather/none",
                    "AccountingStorageType=accounting_storage/none",
                    "SlurmctldTimeout=30",
                    "KillWait=2",
                    f"NodeName={self.host} CPUs={cpus} RealMemory={memory} State=UNKNOWN",
                    "PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP",
                    "",
                ]
            )
        )
        subprocess.run([_tool("slurmctld"), "-c"], env=self.env, check=True)  # -c: a clean state
        subprocess.run([_tool("slurmd")], env=self.env, check=True)
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            r_ = subprocess.run(["sinfo", "-h", "-o", "%T"], env=self.env, capture_output=True, text=True)
            if r_.returncode == 0 and r_.stdout.strip() in ("idle", "mixed", "allocated"):
                return
            time.sleep(0.5)
        raise RuntimeError(f"the Slurm node did not come up: {self.logs()}")

    def logs(self):
        out = []
        for f in sorted((self.root / "log").glob("*.log")):
            out.append(f"--- {f.name}\n" + f.read_text(errors="replace")[-3000:])
        return "\n".join(out)

    def run(self, *args, check=True):
        r = subprocess.run(list(map(str, args)), env=self.env, capture_output=True, text=True)
        if check and r.returncode != 0:
            raise RuntimeError(f"{' '.join(map(str, args))}: {r.stderr}\n{self.logs()}")
        return r.stdout

    def stop(self):
        subprocess.run(["scancel", "--full", "--quiet", "-u", os.environ.get("USER", "root")], env=self.env, capture_output=True)
        for pidfile in ("slurmd.pid", "slurmctld.pid", "munge/munged.pid"):
            p = self.root / pidfile
            try:
                pid = int(p.read_text().strip())
                os.kill(pid, 15)
            except (OSError, ValueError):
                pass
        time.sleep(1.0)
