#!/bin/bash
# What a frame costs over MPI: dam_break_bench.ron (probes off) on 2 ranks x 1 thread at DX,
# STEPS steps with a frame after every step, written as VTU + CSV (each rank's piece and the
# CSV gathered on rank 0), VTU only (pieces, nothing gathered) and CSV only (gathered),
# ROUNDS rounds alternating. Prints rank 0's `output` stage and the wall time (summary.json).
# usage: benches/mpi_frames.sh BIN DX STEPS ROUNDS   (BIN built with --features mpi)
B=$1; DX=$2; STEPS=$3; ROUNDS=${4:-2}
S=$(dirname "$0")/../assets/scenarios/dam_break_bench.ron
export OMPI_MCA_btl_vader_single_copy_mechanism=none
one() { # label, then --set pairs
  label=$1; shift; out=/tmp/frames_$label; rm -rf $out
  mpirun --allow-run-as-root --oversubscribe -n 2 $B run $S --set resolution.dx=$DX --set probes=[] \
    --set time.max_steps=$STEPS --set output.every=1e-9 "$@" --threads 1 --out $out -q >/dev/null 2>&1 || echo "$label failed"
  python3 - "$label" "$out" <<'PY'
import json,sys,os
s=json.load(open(sys.argv[2]+"/summary.json"))
st=dict(s["stage_seconds"])
size=sum(os.path.getsize(os.path.join(d,f)) for d,_,fs in os.walk(sys.argv[2]) for f in fs)
print(f'{sys.argv[1]:<10} N={s["particles"]:>8} frames={s["frames"]:>3} output={st["output"]:6.3f} s wall={s["wall_time"]:6.2f} s written={size/1e6:6.0f} MB')
PY
  rm -rf $out
}
for r in $(seq 1 $ROUNDS); do
  one "both-$r" --set output.vtu=true --set output.csv=true
  one "vtu-$r" --set output.vtu=true --set output.csv=false
  one "csv-$r" --set output.vtu=false --set output.csv=true
done
