#!/bin/sh
# Re-make the README's pictures of the shipped scenarios (docs/img/<scenario>.png), coarse:
# each scenario is run to the time given below (0: its start) with only CSV frames, then
# `terrasph render` draws its last frame. Run from the repository root:
#   sh docs/img/make.sh            (uses target/release/terrasph; builds it if missing)
# Pictures: 400 px wide; the dam breaks by pressure, the rest by phase; the jets after 50 ms
# at 25 m/s (about a minute each).
set -e
BIN=${TERRASPH:-target/release/terrasph}
[ -x "$BIN" ] || cargo build --release --locked -p terrasph-cli
TMP=$(mktemp -d)
shot() { # scenario, end time (0: the start), colouring, further --set arguments
    name=$1; t=$2; colour=$3; shift 3
    if [ "$t" = 0 ]; then end="--set time.max_steps=1"; every="--set output.every=1e-9"; else end="--set time.end=$t"; every="--set output.every=$t"; fi
    "$BIN" run "assets/scenarios/$name.ron" $end $every --set output.vtu=false "$@" --out "$TMP/$name" >/dev/null
    "$BIN" render "$TMP/$name" --colour-by "$colour" --width 400 --no-gif >/dev/null
    cp "$(ls "$TMP/$name/png/"*.png | tail -1)" "docs/img/$name.png"
    echo "docs/img/$name.png"
}
shot dam_break 0.2 pressure
shot dam_break_gate 0.2 pressure
shot hydrostatic 0 phase
shot poiseuille 0 phase
shot dam_break_bench 0 phase
shot soil_at_rest 0 phase
shot column_collapse 0 phase
shot slope 0 phase
shot vertical_cut 0 phase
shot saturated_column 0 phase
shot permeameter 0 phase
shot upward_seepage 0 phase
shot permeameter_head 0 phase
shot jet_dry 0.05 phase
shot jet_saturated 0.05 phase
rm -rf "$TMP"
