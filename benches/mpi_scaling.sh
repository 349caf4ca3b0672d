#!/bin/bash
# Strong and weak scaling of the 2D dam break (dam_break_bench.ron, probes off) over MPI:
# 1 rank x 1 thread, 1 rank x 2 threads and 2 ranks x 1 thread at DX_BIG, 1 rank x 1 thread
# at DX_HALF (half the particles: the weak-scaling base), ROUNDS rounds alternating.
# usage: benches/mpi_scaling.sh BIN DX_BIG DX_HALF STEPS ROUNDS   (BIN built with --features mpi)
B=$1; DXB=$2; DXH=$3; STEPS=$4; ROUNDS=${5:-2}
S=$(dirname "$0")/../assets/scenarios/dam_break_bench.ron
export OMPI_MCA_btl_vader_single_copy_mechanism=none
one() { # label dx threads ranks
  label=$1; dx=$2; t=$3; n=$4; out=/tmp/scal_$label; rm -rf $out
  launch=""; [ "$n" -gt 1 ] && launch="mpirun --allow-run-as-root --oversubscribe -n $n"
  $launch $B run $S --set resolution.dx=$dx --set probes=[] --set time.max_steps=$STEPS --set output.every=100 --threads $t --out $out -q >/dev/null 2>&1 || echo "$label failed"
  python3 - "$label" "$out/summary.json" <<'PY'
import json,sys
s=json.load(open(sys.argv[2]))
st=dict((k,v) for k,v in s["stage_seconds"])
h=s.get("halo") or {}
ss=sum(st.values())
n,k=s["particles"],s["steps"]
print(f'{sys.argv[1]:<10} N={n:>8} steps={k:>5} wall={s["wall_time"]:7.3f} s stages={ss:7.3f} s ns/particle-step(stages)={1e9*ss/(n*k):6.1f} neighbours={st["neighbours"]:.3f} integrate={st["integrate"]:.3f} halo={h.get("ghosts")} ghosts {h.get("bytes_sent",0)/max(k,1)/1e3:.0f} kB/step exchange {h.get("seconds",0):.3f} s mpi {h.get("comm_seconds",0):.3f} s')
PY
}
for r in $(seq 1 $ROUNDS); do
  echo "round $r  $(date -u +%H:%M:%S)"
  one big_1r1t $DXB 1 1
  one big_1r2t $DXB 2 1
  one big_2r1t $DXB 1 2
  one half_1r1t $DXH 1 1
done
