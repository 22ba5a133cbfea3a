#!/usr/bin/env bash
# The docs' Slurm example run for real on a single-node cluster (tests/slurm/cluster.sh):
# a job array of `agripath batch --shard I/N --resume`, whose shards together must equal one
# `batch` run job by job; then one task killed mid-run and resubmitted must still give every
# job exactly once. Usage: tests/slurm/check.sh AGRIPATH_BINARY
set -euo pipefail
bin=$(realpath "$1")
work=$(mktemp -d /tmp/agripath-slurm-check.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"
shards=4
# 16 jobs; the larger budget of the second set makes a task last long enough to be killed.
jobs() { # particles iterations
  for i in $(seq 0 15); do
    printf '{"id": "j%s", "scenario": "paper", "seed": %s, "algorithm": "pso", "set": ["planner.particles=%s", "planner.iterations=%s"]}\n' "$i" "$i" "$1" "$2"
  done
}
jobs 8 4 > jobs.jsonl
"$bin" batch jobs.jsonl -o all.jsonl --threads 1 2>/dev/null
# The job array of docs/batch.md, with this binary and 4 shards.
cat > array.sh <<SH
#!/bin/bash
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=task-%a.log
"$bin" batch jobs.jsonl --shard "\${SLURM_ARRAY_TASK_ID}/$shards" \\
    -o "results-\${SLURM_ARRAY_TASK_ID}.jsonl" --resume --threads 1
SH
sbatch --wait --chdir="$work" array.sh >/dev/null
same() { # reference file, then the shard files: equal job by job, each job once
  python3 - "$@" <<'PY'
import json, sys
def lines(p):
    out = []
    for l in open(p):
        v = json.loads(l)
        for k in ("time_s", "converge_time_s"):
            v.pop(k, None)
        out.append((v["job"], json.dumps(v, sort_keys=True)))
    return out
ref = dict(lines(sys.argv[1]))
got = [x for p in sys.argv[2:] for x in lines(p)]
ids = [j for j, _ in got]
assert len(ids) == len(set(ids)), f"a job appears twice: {sorted(ids)}"
assert dict(got) == ref, f"shards differ from one run: {sorted(set(ref) ^ set(dict(got)))}"
print(f"{len(ref)} jobs, {len(sys.argv) - 2} shards: the same results, each job once")
PY
}
same all.jsonl results-*.jsonl
echo "slurm: the shards add up to one run"

# One task killed mid-run, then resubmitted with --resume.
rm -f results-*.jsonl task-*.log
jobs 60 400 > jobs.jsonl
"$bin" batch jobs.jsonl -o all.jsonl --threads 1 2>/dev/null
id=$(sbatch --parsable --chdir="$work" array.sh)
victim=1
for _ in $(seq 1 600); do
  [ -s "results-$victim.jsonl" ] && break
  sleep 0.1
done
[ -s "results-$victim.jsonl" ] || { echo "slurm: task $victim wrote nothing" >&2; exit 1; }
scancel --signal=KILL "${id}_${victim}"
before=$(wc -l < "results-$victim.jsonl")
while squeue -h -j "$id" 2>/dev/null | grep -q .; do sleep 0.5; done
[ "$before" -lt $((16 / shards)) ] || { echo "slurm: task $victim finished before it was killed" >&2; exit 1; }
sbatch --wait --array="$victim" --chdir="$work" array.sh >/dev/null
same all.jsonl results-*.jsonl
echo "slurm: task $victim killed after $before of $((16 / shards)) jobs and resubmitted"
echo "slurm: 2 passed, 0 failed"
