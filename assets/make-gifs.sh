#!/usr/bin/env bash
# Regenerates the README's animation (assets/sweep.gif) with `ris-lab export`, and writes the
# other example GIFs into a scratch folder to measure their sizes. Usage:
#   bash assets/make-gifs.sh [path/to/ris-lab]   (default: cargo run --release --)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ge 1 ]; then RIS=("$1"); else RIS=(cargo run --release --quiet --); fi
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
out="${GIF_DIR:-$(mktemp -d)}"
"${RIS[@]}" export --view figure1 --animate-m 1,2,4,8,16,32,64,128,256 --frame-delay 700 \
    --width 960 --height 600 --out assets/sweep.gif
"${RIS[@]}" export --view distribution -n 1e5 --animate-m 1,2,4,8,16,32,64,128,256 \
    --frame-delay 700 --width 960 --height 600 --out "$out/dist.gif"
"${RIS[@]}" export --view explainer -m 8 --draws 200 --animate --frame-delay 80 \
    --width 960 --height 600 --out "$out/play.gif"
ls -l assets/sweep.gif "$out"/*.gif
