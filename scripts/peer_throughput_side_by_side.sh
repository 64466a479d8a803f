#!/usr/bin/env bash
# Side by side: DexGraspBench's own evaluator and `opendexgrasp peer eval` on the same peer
# grasps, back to back, two workers each; prints wall time, CPU time, grasps/s, agreement with
# the recorded verdicts, success, and the ratios (docs/BENCHMARKS.md, odg-dexgraspbench).
#
# Usage (from anywhere; paths below are the defaults):
#   scripts/peer_throughput_side_by_side.sh [--dgb /tmp/dgb_src] [--python /tmp/npyvenv/bin/python]
#       [--data ../shared/peer/dexgraspbench-example] [--limit N] [--modes "exact settled"]
#       [--out /tmp/peer_side_by_side] [--no-build] [--bin target/release/opendexgrasp]
#
# --dgb: a DexGraspBench checkout (e.g. `git archive` of github.com/JYChen18/DexGraspBench);
# --python: a Python with DexGraspBench's dependencies and the MuJoCo 3.17.0 wheel (setup in
#   the header of scripts/dexgraspbench_peer_baseline.py);
# --limit N: N grasps spread over the file, the same N for both (default: all 400);
# --bin: the opendexgrasp binary to time (default: the release build, built first unless
#   --no-build or --bin is given);
# --modes: which of this project's modes to run: `exact` (the default protocol) and/or
#   `settled` (`--settled-stop`); the order is: ours (first mode), the peer, ours (other modes).
# The machine's own CPU use outside the measured command is printed for every run (from
# /proc/stat): when it is not near zero the run was loaded and ratios are only rough.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dgb=/tmp/dgb_src
py=/tmp/npyvenv/bin/python
data="$repo/../shared/peer/dexgraspbench-example"
limit=""
modes="exact settled"
out=/tmp/peer_side_by_side
build=1
bin=""
while [ $# -gt 0 ]; do
  case "$1" in
    --dgb) dgb="$2"; shift 2 ;;
    --python) py="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --limit) limit="$2"; shift 2 ;;
    --modes) modes="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --bin) bin="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; build=0; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1 (see --help)" >&2; exit 2 ;;
  esac
done

fail() { echo "error: $*" >&2; exit 2; }
[ -f "$data/grasps.jsonl" ] || fail "--data $data: no grasps.jsonl there (expected ../shared/peer/dexgraspbench-example)"
data="$(cd "$data" && pwd)"
[ -f "$dgb/src/task/eval_func/fc_mocap.py" ] || fail "--dgb $dgb: not a DexGraspBench checkout (no src/task/eval_func/fc_mocap.py); e.g. git --git-dir=<mirror of JYChen18/DexGraspBench> archive HEAD | tar -x -C $dgb"
[ -x "$py" ] || fail "--python $py: not an executable (make the venv as the header of scripts/dexgraspbench_peer_baseline.py says)"
mjv="$("$py" -c 'import mujoco, scipy, transforms3d, trimesh; print(mujoco.__version__)' 2>/dev/null)" \
  || fail "$py lacks mujoco/scipy/transforms3d/trimesh (see the header of scripts/dexgraspbench_peer_baseline.py)"
for m in $modes; do
  case "$m" in exact|settled) ;; *) fail "--modes: unknown mode $m (exact, settled)" ;; esac
done
mkdir -p "$out"

cd "$repo"
if [ "$build" = 1 ]; then
  cargo build --release -p opendexgrasp
fi
[ -n "$bin" ] || bin="$repo/target/release/opendexgrasp"
[ -x "$bin" ] || fail "$bin is missing (build it: cargo build --release -p opendexgrasp)"

# CPU seconds of the whole machine so far (user+nice+system+irq+softirq+steal), from /proc/stat.
machine_cpu_s() { awk -v hz="$(getconf CLK_TCK)" '/^cpu /{print ($2+$3+$4+$7+$8+$9)/hz}' /proc/stat; }

# run NAME CMD...: times CMD (its stdout to $out/NAME.out, stderr to $out/NAME.err) and writes
# "wall user sys machine_cpu load_before load_after" to $out/NAME.time.
run() {
  local name="$1"; shift
  local l0 c0 c1 l1 t
  l0="$(cut -d' ' -f1 /proc/loadavg)"
  c0="$(machine_cpu_s)"
  echo "== $name: $* ($(date -u +%H:%M:%S) UTC, load $l0)" >&2
  TIMEFORMAT='%R %U %S'
  t="$( { time "$@" >"$out/$name.out" 2>"$out/$name.err"; } 2>&1 )" \
    || { tail -20 "$out/$name.err" >&2; fail "$name failed (log $out/$name.err)"; }
  c1="$(machine_cpu_s)"
  l1="$(cut -d' ' -f1 /proc/loadavg)"
  echo "$t $(awk -v a="$c0" -v b="$c1" 'BEGIN{print b-a}') $l0 $l1" >"$out/$name.time"
}

lim_ours=(); lim_peer=()
if [ -n "$limit" ]; then lim_ours=(--limit "$limit"); lim_peer=(--spread "$limit"); fi
ours() {
  local m="$1" flags=()
  [ "$m" = settled ] && flags=(--settled-stop)
  run "ours_$m" "$bin" peer eval --data "$data" --threads 2 --json "${lim_ours[@]}" "${flags[@]}"
}

set -- $modes
echo "side by side: $(nproc) cores, MuJoCo (peer's Python) $mjv, results in $out" >&2
ours "$1"
run peer "$py" "$repo/scripts/dexgraspbench_peer_baseline.py" --dgb "$dgb" --data "$data" \
  --workers 2 --out "$out/peer.jsonl" "${lim_peer[@]}"
shift
for m in "$@"; do ours "$m"; done

python3 - "$out" $modes <<'PY'
import json, os, sys
out, modes = sys.argv[1], sys.argv[2:]
def timing(name):
    wall, user, sys_, machine, l0, l1 = map(float, open(os.path.join(out, name + ".time")).read().split())
    return dict(wall=wall, cpu=user + sys_, other=max(machine - user - sys_, 0.0), load=f"{l0:.2f}->{l1:.2f}")
peer_lines = [json.loads(l) for l in open(os.path.join(out, "peer.jsonl")) if l.strip()]
peer_summary = json.loads(open(os.path.join(out, "peer.out")).read().strip().splitlines()[-1])
peer_by_id = {l["id"]: l for l in peer_lines}
n = len(peer_lines)
rows = []
t = timing("peer")
rows.append(("DexGraspBench (its code)", t, peer_summary["agreement_with_recorded_verdicts"], peer_summary["success_rate"], None))
for m in modes:
    r = json.loads(open(os.path.join(out, f"ours_{m}.out")).read())
    same = sum(d["ours"]["success"] == peer_by_id[d["id"]]["success"] for d in r["details"] if d["id"] in peer_by_id)
    if r["grasps"] != n:
        sys.exit(f"ours_{m} evaluated {r['grasps']} grasps, the peer {n}")
    rows.append((f"opendexgrasp ({m})", timing(f"ours_{m}"), r["agreement"], r["ours_success_rate"], same))
print(f"{n} grasps, 2 workers each; wall and CPU of the whole command (CPU = user + sys);")
print("'other CPU' = the machine's CPU seconds outside the command during it (near 0: idle).")
print(f"{'run':<28} {'wall s':>8} {'CPU s':>8} {'CPU/wall':>8} {'grasps/s':>9} {'agree':>7} {'success':>8} {'= peer run':>10} {'other CPU s':>11} {'load':>11}")
for name, t, agree, succ, same in rows:
    print(f"{name:<28} {t['wall']:>8.1f} {t['cpu']:>8.1f} {t['cpu'] / t['wall']:>8.2f} {n / t['wall']:>9.3f} "
          f"{100 * agree:>6.2f}% {100 * succ:>7.2f}% {('-' if same is None else f'{same}/{n}'):>10} {t['other']:>11.1f} {t['load']:>11}")
pt = rows[0][1]
for name, t, *_ in rows[1:]:
    print(f"{name}: {pt['wall'] / t['wall']:.2f}x the peer's throughput (wall), {pt['cpu'] / t['cpu']:.2f}x less CPU")
PY
