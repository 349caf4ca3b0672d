#!/bin/bash
# Two builds (OLD, NEW; --features mpi) alternating on 2 ranks x 1 thread, and NEW in one process on 2
# threads (and 1 thread once): the viscous 3D dam break and the 2D dam break; halo depth, ghosts,
# bytes sent, compute time by rank, wall time from summary.json.
# usage: benches/mpi_halo.sh OLD NEW [ROUNDS]
OLD=$1; NEW=$2; ROUNDS=${3:-2}; cd "$(dirname "$0")/.."
export OMPI_MCA_btl_vader_single_copy_mechanism=none
one() { # label bin ranks threads scene sets...
  label=$1; b=$2; n=$3; t=$4; s=$5; shift 5; out=/tmp/rb_$label; rm -rf $out
  launch=""; [ "$n" -gt 1 ] && launch="mpirun --allow-run-as-root --oversubscribe -n $n"
  $launch $b run $s "$@" --threads $t --out $out -q >/dev/null 2>&1 || echo "$label failed"
  python3 - "$label" "$out/summary.json" <<'PY'
import json,sys
s=json.load(open(sys.argv[2])); h=s.get("halo") or {}; k=s["steps"]
st=sum(v for _,v in s["stage_seconds"])
br=h.get("by_rank") or []
print(f'{sys.argv[1]:<14} N={s["particles"]} steps={k} wall={s["wall_time"]:6.2f} s  stages={st:6.2f}  depth={h.get("depth")} ghosts={[l["ghosts"] for l in br]} compute={[round(l["compute_seconds"],2) for l in br]} sent/step={h.get("bytes_sent",0)/max(k,1)/1e3:.0f} kB exch={h.get("seconds",0):.2f} s')
PY
}
S3=assets/scenarios/dam_break_3d.ron; A3="--set resolution.dx=0.0129 --set probes=[] --set time.max_steps=300 --set output.every=100 --rebalance 0.1"
S2=assets/scenarios/dam_break_bench.ron; A2="--set resolution.dx=0.005 --set probes=[] --set time.max_steps=200 --set output.every=100"
for r in $(seq 1 $ROUNDS); do
  echo "round $r $(date -u +%H:%M:%S)"
  one 3d_old_2r $OLD 2 1 $S3 $A3
  one 3d_new_2r $NEW 2 1 $S3 $A3
  one 3d_new_1p2t $NEW 1 2 $S3 $A3
  one 2d_old_2r $OLD 2 1 $S2 $A2
  one 2d_new_2r $NEW 2 1 $S2 $A2
  one 2d_new_1p2t $NEW 1 2 $S2 $A2
done
one 3d_new_1p1t $NEW 1 1 $S3 $A3
