#!/bin/bash
# Peak resident memory of each rank (VmHWM, /usr/bin/time's %M) against one process, on the
# 2D dam break (dam_break_bench.ron, probes off) at spacing DX, for 1, 2 and 4 ranks of one
# thread each, STEPS steps (the peak is reached by the first).
# usage: benches/mpi_memory.sh BIN DX STEPS   (BIN built with --features mpi)
B=$1; DX=$2; STEPS=${3:-5}
S=$(dirname "$0")/../assets/scenarios/dam_break_bench.ron
export OMPI_MCA_btl_vader_single_copy_mechanism=none
for n in 1 2 4; do
  out=/tmp/mem_$n; rm -rf $out
  launch=""; [ "$n" -gt 1 ] && launch="mpirun --allow-run-as-root --oversubscribe -n $n"
  peaks=$($launch /usr/bin/time -f "%M" $B run $S --set resolution.dx=$DX --set probes=[] --set time.max_steps=$STEPS --threads 1 --out $out -q 2>&1 | grep -E '^[0-9]+$' | sort -n | tr '\n' ' ')
  python3 - "$n" "$out/summary.json" "$peaks" <<'PY'
import json,sys
n,s,peaks=int(sys.argv[1]),json.load(open(sys.argv[2])),[int(p) for p in sys.argv[3].split()]
N=s["particles"]
print(f'{n} rank(s)  N={N:>8}  peak MB per rank {" / ".join(f"{p/1024:.0f}" for p in peaks)}  largest {max(peaks)*1024/N:6.0f} B per scene particle  x ranks {n*max(peaks)*1024/N:6.0f} B')
PY
done
