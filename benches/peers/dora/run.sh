#!/usr/bin/env bash
# graspflow against dora-rs 1.1.0 in one run: the same two-node hop (1 KiB and 230,400 B, paced at
# 30 Hz and back-to-back) as dora dataflows of Rust nodes (this folder) and as graspflow's `oneway`
# and `pingpong` benches, then the side-by-side table (table.py), then what each tool says about
# a type mismatch and a dangling input (the *_type_mismatch* and *_dangling_input* files here).
#
#   benches/peers/dora/run.sh [OUT_DIR]        (default: target/peers/dora)
#
# It installs dora-rs-cli 1.1.0 from PyPI into a virtualenv and builds the dora nodes
# (dora-node-api 1.1.0 from crates.io) into PEERS_DIR (default ~/.cache/graspflow-peers), outside
# the repository and its workspace: graspflow's own build does not grow. Run it with nothing else
# busy on the machine.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
peers="${PEERS_DIR:-$HOME/.cache/graspflow-peers}"
out="${1:-$repo/target/peers/dora}"
mkdir -p "$peers" "$out"

if [ ! -x "$peers/venv/bin/dora" ]; then
  python3 -m venv "$peers/venv"
  "$peers/venv/bin/pip" install -q dora-rs-cli==1.1.0
fi
CARGO_TARGET_DIR="$peers/target" cargo build -q --release --manifest-path "$here/nodes/Cargo.toml"
export PATH="$peers/target/release:$peers/venv/bin:$PATH" RUST_BACKTRACE=0
(cd "$repo" && cargo bench -q --bench oneway --bench pingpong --no-run)
dora --version | tee "$out/versions.txt"

: >"$out/dora.jsonl"
for flow in pingpong_1k pingpong_230k oneway_1k oneway_230k; do
  echo "== dora run $flow.yml" >&2
  (cd "$here" && timeout 600 dora run "$flow.yml" --stop-after 300s) >"$out/$flow.log" 2>&1 ||
    echo "dora run $flow.yml exited $?" >&2
  grep -o 'RESULT {.*}' "$out/$flow.log" | sed "s/^RESULT {/{\"dataflow\":\"$flow\",/" >>"$out/dora.jsonl" ||
    echo "no RESULT from $flow.yml" >&2
done
echo "== graspflow pingpong, oneway" >&2
(cd "$repo" && cargo bench -q --bench pingpong -- --rounds 2000) >"$out/graspflow_pingpong.txt"
(cd "$repo" && cargo bench -q --bench oneway -- --count 2000 --rate 30) >"$out/graspflow_oneway.txt"
python3 "$here/table.py" "$out" | tee "$out/table.md"

graspflow="$repo/target/release/graspflow"
[ -x "$graspflow" ] || (cd "$repo" && cargo build -q --release --bin graspflow)
cd "$here"
for file in graspflow_type_mismatch_input.yaml graspflow_dangling_input.yaml; do
  echo "== graspflow validate $file"
  "$graspflow" validate "$file" 2>&1 || echo "(exit $?)"
done | tee "$out/validation.txt"
for file in dora_type_mismatch.yml dora_dangling_input.yml; do
  echo "== dora validate $file"
  dora validate "$file" 2>&1 | grep -v '^$' || true
  echo "== dora validate --strict-types $file"
  dora validate --strict-types "$file" 2>&1 | grep -v '^$' || true
done | tee -a "$out/validation.txt"
