#!/bin/bash
# pipeflow workers as a Slurm job array: each array task runs one `pipeflow-worker serve` per Slurm task
# (one, unless --ntasks says more), which pulls jobs from a pipeflow-server running elsewhere (a login
# or service node) and runs as many at once as the task has CPUs.
#
#   export PIPEFLOW_SERVER=login1.example.org:50051        # the server's address (required)
#   export PIPEFLOW_TLS_CA=$HOME/.pipeflow/ca.pem          # its CA (deploy/credentials.sh), when TLS
#   export PIPEFLOW_TOKEN_FILE=$HOME/.pipeflow/worker.token  # the worker token, when the server asks
#   export PIPEFLOW_WORKER=/path/to/pipeflow-worker        # default: pipeflow-worker on PATH
#   sbatch --array=1-16 deploy/slurm/pipeflow-workers.sbatch --exit-when-idle 300
#
# Arguments after the script go to `pipeflow-worker serve` (--exit-when-idle S: end the task once the
# queue has been empty for S seconds, --checkpoint-interval S, --max-jobs N). The #SBATCH lines below
# are defaults; options on the sbatch command line override them (--cpus-per-task, --time, --partition).
# sbatch passes the environment on (--export=ALL), so the variables above reach the task.
#
# Before the time limit (--signal=TERM@120: two minutes, give or take Slurm's 60 s resolution) and on
# preemption, scancel or `scontrol requeue` (then with KillWait before SIGKILL), Slurm sends SIGTERM to
# the worker: it stops claiming, checkpoints its running jobs at the next step boundary, uploads the
# checkpoints and hands the jobs back to the server's queue, where the next worker resumes them; then
# it exits 0. --requeue puts a preempted array task back in Slurm's queue; it starts afresh later (a
# worker keeps no state of its own) and claims whatever is queued then.
#
#SBATCH --job-name=pipeflow-workers
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --signal=TERM@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=pipeflow-workers-%A_%a.log
set -euo pipefail

: "${PIPEFLOW_SERVER:?set PIPEFLOW_SERVER to the address of the pipeflow-server (host:port)}"
worker="${PIPEFLOW_WORKER:-pipeflow-worker}"
connection=(--server "$PIPEFLOW_SERVER")
if [ -n "${PIPEFLOW_TLS_CA:-}" ]; then connection+=(--tls-ca "$PIPEFLOW_TLS_CA"); fi
if [ -n "${PIPEFLOW_TOKEN_FILE:-}" ]; then connection+=(--token-file "$PIPEFLOW_TOKEN_FILE"); fi
threads="${SLURM_CPUS_PER_TASK:-1}"

echo "pipeflow-workers: array task ${SLURM_ARRAY_TASK_ID:-none} of job ${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}" \
  "(restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): $threads threads against $PIPEFLOW_SERVER"
# exec: no shell stays behind to catch the signals meant for the worker (Slurm sends SIGCONT just
# before SIGTERM, which a shell trapping CONT may let swallow the TERM). Plain --signal and
# `scancel --signal=TERM` reach job steps, the worker under srun, and not this batch step; B:,
# `scancel --batch` and `--full` signal the batch step, srun itself, which then kills the worker at once.
exec srun --ntasks="${SLURM_NTASKS:-1}" --cpus-per-task="$threads" \
  "$worker" serve "${connection[@]}" --threads "$threads" "$@"
