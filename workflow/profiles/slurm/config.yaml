# Snakemake profile for a Slurm cluster (docs/workflow.md):
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm --config experiment=FILE
# Generic cluster mode: one sbatch per stage job; status from scontrol (status.py), so it needs no
# Slurm accounting; cancelling the workflow (Ctrl-C) scancels its jobs.
cluster: >-
  sbatch --parsable --job-name={params.job} --cpus-per-task={threads}
  --mem={resources.mem_mb} --time={resources.runtime} --output={params.slurm_log}
cluster-status: status.py  # found in this profile directory
cluster-cancel: scancel
max-status-checks-per-second: 1
jobs: 64
latency-wait: 30
keep-going: true
printshellcmds: false
