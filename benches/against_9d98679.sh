#!/bin/bash
# The speed issue's protocol (benches/README.md): 9d98679's engine against this tree's, run one
# after the other on 9d98679's scene files, 2 threads, particle-steps/s from summary.json.
#
#   git worktree add /tmp/base 9d98679 && (cd /tmp/base && cargo build --release -p terrasph-cli)
#   cargo build --release -p terrasph-cli
#   BASE=/tmp/base benches/against_9d98679.sh 2            # this tree at its defaults
#   BASE=/tmp/base SKINS="0 0.1" benches/against_9d98679.sh 2   # and at given skins
#
# ROUNDS (first argument, default 2) rounds; each round runs every scene with 9d98679 first.
set -u
cd "$(dirname "$0")/.."
rounds=${1:-2}
base=${BASE:?BASE=<a checkout of 9d98679 with target/release/terrasph built>}
new=${NEW:-target/release/terrasph}
sc=$base/assets/scenarios
out=${OUT:-/tmp/terrasph-against-9d98679}
mkdir -p "$out"
run() { # label exe scene sets...
  local label=$1 exe=$2 scene=$3; shift 3
  local dir=$out/$label; rm -rf "$dir"
  "$exe" run "$sc/$scene" --threads 2 --out "$dir" --set output.vtu=false --set output.csv=false "$@" \
    > "$dir.log" 2>&1 || { echo "$label FAILED: $(tail -1 "$dir.log")"; return; }
  python3 -c "import json;d=json.load(open('$dir/summary.json'));print('$label', round(d['particle_steps_per_second']/1e6,3), d['steps'], round(d['wall_time'],1))"
}
scene() { # name file sets...
  local name=$1 file=$2; shift 2
  run "$name.9d98679" "$base/target/release/terrasph" "$file" "$@"
  if [ -z "${SKINS:-}" ]; then
    run "$name.new" "$new" "$file" "$@"
  else
    for s in $SKINS; do run "$name.new.skin$s" "$new" "$file" "$@" --set "numerics.neighbour_skin=$s"; done
  fi
}
for r in $(seq "$rounds"); do
  echo "round $r $(date +%T)"
  scene dam dam_break_bench.ron --set time.end=0.3
  scene cc column_collapse.ron --set resolution.dx=0.0025 --set time.end=0.1
  scene jet jet_saturated.ron --set time.end=0.02
done
echo "done $(date +%T)"
