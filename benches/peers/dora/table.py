"""Prints the side-by-side table of one run of run.sh: dora's RESULT lines (dora.jsonl) against
graspflow's `oneway` and `pingpong` tables, microseconds one way, with dora's figure over each of
graspflow's ("dora / x": above 1, dora is slower).

    python3 table.py OUT_DIR
"""
import json
import sys
from pathlib import Path

GRASPFLOW_ROWS = {
    "oneway": ["zenoh peers met at router", "zenoh clients of a router", "iceoryx2 (event wait)"],
    "pingpong": ["zenoh peers met at router", "zenoh clients of a router", "iceoryx2 (event wait)",
                 "iceoryx2 (busy poll)", "raw unix socket"],
}


def graspflow_rows(path):
    """(transport, bytes) -> (p50, p99) from a bench's markdown table."""
    rows = {}
    for line in Path(path).read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 4 and cells[1].isdigit():
            rows[(cells[0], int(cells[1]))] = (float(cells[2]), float(cells[3]))
    return rows


def main(out):
    out = Path(out)
    dora = [json.loads(line) for line in (out / "dora.jsonl").read_text().splitlines() if line.strip()]
    benches = {mode: graspflow_rows(out / f"graspflow_{mode}.txt") for mode in GRASPFLOW_ROWS}
    print("| hop | bytes | transport | p50 us | p99 us | dora / x, p50 | dora / x, p99 |")
    print("|---|---:|---|---:|---:|---:|---:|")
    for result in sorted(dora, key=lambda r: (r["dataflow"].split("_")[0], r["bytes"])):
        mode = "oneway" if result["dataflow"].startswith("oneway") else "pingpong"
        hop = "30 Hz, one way" if mode == "oneway" else "back-to-back, round trip / 2"
        size, p50, p99 = result["bytes"], result["p50_us"], result["p99_us"]
        print(f"| {hop} | {size} | **dora 1.1.0** | **{p50:.1f}** | **{p99:.1f}** | 1 | 1 |")
        for name in GRASPFLOW_ROWS[mode]:
            ours = benches[mode].get((name, size))
            if ours:
                print(f"| {hop} | {size} | graspflow {name} | {ours[0]:.1f} | {ours[1]:.1f} | "
                      f"{p50 / ours[0]:.2f}x | {p99 / ours[1]:.2f}x |")


if __name__ == "__main__":
    main(sys.argv[1])
