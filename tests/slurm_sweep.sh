#!/usr/bin/env bash
# The cluster path on a real scheduler: installs Debian's slurm-wlm and munge, starts a one-node
# Slurm on this machine, submits the job array that `bin/sweep --emit slurm` writes for a tiny
# sweep (2 tasks x 2 seeds), waits for it, runs bin/report on the results and checks them, and
# always stops the daemons it started. Needs root and the built bin/sweep, bin/train, bin/report.
#   tests/slurm_sweep.sh            (run by .ci/run after make test)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

fail() { echo "slurm_sweep: FAIL: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || fail "needs root (installs packages, starts daemons)"
for b in bin/sweep bin/train bin/report; do [ -x "$b" ] || fail "$b is not built (make -j2 first)"; done

# packages
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge
fi

work=$(mktemp -d /tmp/slurm_sweep.XXXXXX)
started_munge=0
# stops the daemons this script started (by their pid files), waiting up to 10 s for each
stop_daemons() {
    local files=("$work/slurmd.pid" "$work/slurmctld.pid")
    [ "$started_munge" -eq 1 ] && files+=("$work/munge/munged.pid")
    for f in "${files[@]}"; do
        [ -f "$f" ] || continue
        local pid
        pid=$(cat "$f")
        kill "$pid" 2>/dev/null || continue
        for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
        kill -9 "$pid" 2>/dev/null || true
    done
    rm -rf "$work"
}
trap stop_daemons EXIT

# bounded wait: wait_for SECONDS WHAT COMMAND...
wait_for() {
    local secs=$1 what=$2
    shift 2
    for _ in $(seq "$secs"); do
        if "$@" >/dev/null 2>&1; then return 0; fi
        sleep 1
    done
    fail "$what not ready after $secs s"
}

# munge: the package's key, munged as user munge (unless one already answers)
if ! (munge -n | unmunge) >/dev/null 2>&1; then
    [ -f /etc/munge/munge.key ] || fail "/etc/munge/munge.key missing (munge package)"
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge/munge.key
    chmod 0700 /var/log/munge /var/lib/munge
    mkdir -p "$work/munge"
    chown munge:munge "$work/munge"
    chmod 0755 "$work"
    runuser -u munge -- /usr/sbin/munged --pid-file="$work/munge/munged.pid" --force
    started_munge=1
    wait_for 20 munged sh -c 'munge -n | unmunge'
fi

# a one-node cluster; its state, logs and pid files live in $work
node=$(hostname -s)
cpus=$(nproc)
mem_mb=$(awk '/MemTotal/ { print int($2 / 1024 * 0.8) }' /proc/meminfo)
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<CONF
ClusterName=hidi-ci
SlurmctldHost=$node
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldPort=6917
SlurmdPort=6918
MpiDefault=none
NodeName=$node CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start: $(tail -n 5 "$work/slurmctld.log" 2>/dev/null)"
wait_for 30 slurmctld scontrol ping
slurmd -f "$SLURM_CONF" || fail "slurmd did not start: $(tail -n 5 "$work/slurmd.log" 2>/dev/null)"
wait_for 60 "node $node" sh -c "sinfo -h -N -o '%t' | grep -Eq '^(idle|mix|alloc)'"

# the tiny sweep, emitted as a job array and submitted
runs="$work/runs"
bin/sweep --envs PointMaze,Reacher3D --methods hiro --seeds 1-2 --steps 2000 --out "$runs" --emit slurm \
    -- --eval-every 500 --log-every 500 --low-hidden 32 --high-hidden 32
[ -f "$runs/sweep.slurm" ] || fail "bin/sweep --emit slurm wrote no script"
job=$(sbatch --parsable "$runs/sweep.slurm") || fail "sbatch refused the script"
echo "slurm_sweep: submitted array job $job"
start=$(date +%s)
while squeue -h -j "$job" 2>/dev/null | grep -q .; do
    [ $(($(date +%s) - start)) -lt 300 ] || { squeue -j "$job"; fail "job $job still running after 300 s"; }
    sleep 2
done
echo "slurm_sweep: array finished in $(($(date +%s) - start)) s"

# every run finished under the scheduler, and the report reads them
for env in PointMaze Reacher3D; do
    for seed in 1 2; do
        d="$runs/$env-hiro-seed$seed"
        [ -f "$d/sweep.txt" ] || { cat "$runs"/slurm-*.out 2>/dev/null | tail -n 20; fail "$d did not finish"; }
        [ "$(tail -n 1 "$d/eval.csv" | cut -d, -f1)" -ge 2000 ] || fail "$d/eval.csv stops before step 2000"
    done
done
bin/report "$runs" || fail "bin/report failed"
grep -q "| Point Maze | hiro | 2000 | 2 | 0 |" "$runs/report.md" || fail "report.md lacks the Point Maze row"
grep -q "| Reacher | hiro | 2000 | 2 | 0 |" "$runs/report.md" || fail "report.md lacks the Reacher row"
for f in curves_Point_Maze.svg curves_Reacher.svg subgoals_Point_Maze.svg; do
    [ -s "$runs/$f" ] || fail "no $f"
done
echo "slurm_sweep: PASS (4 array tasks, report with 2 tasks)"
