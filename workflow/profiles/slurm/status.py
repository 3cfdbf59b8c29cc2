#!/usr/bin/python3
"""Snakemake --cluster-status for Slurm without accounting: asks scontrol for a job's state and
prints running, success or failed (what Snakemake expects)."""

import subprocess
import sys

# Slurm job states (squeue(1), JOB STATE CODES) by what they mean to Snakemake.
_RUNNING = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED",
            "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED"}
_SUCCESS = {"COMPLETED"}


def job_state(job_id):
    result = subprocess.run(["scontrol", "--oneliner", "show", "job", job_id],
                            capture_output=True, text=True)
    if result.returncode != 0:
        return None
    for field in result.stdout.split():
        if field.startswith("JobState="):
            return field.split("=", 1)[1]
    return None


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: status.py SLURM_JOB_ID\n")
        return 2
    state = job_state(sys.argv[1])
    if state is None:
        # Forgotten by the controller (older than its MinJobAge, 300 s by default, while Snakemake
        # asks every few seconds) or never known: nothing says it succeeded.
        sys.stderr.write("status.py: job %s: unknown to scontrol\n" % sys.argv[1])
        print("failed")
    elif state in _RUNNING:
        print("running")
    elif state in _SUCCESS:
        print("success")
    else:  # FAILED, CANCELLED, TIMEOUT, NODE_FAIL, PREEMPTED, OUT_OF_MEMORY, BOOT_FAIL, DEADLINE
        print("failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
