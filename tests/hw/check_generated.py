#!/usr/bin/env python3
"""check_generated — the committed generated files are what their generators write.

usage: check_generated.py HW_SCHEMATICS_DIR OUT_DIR
The schematic and symbol library (tools/gen_schematic.py) and the dev-board wiring table
(tools/gen_devboard_wiring.py, from the firmware's pin map) are generated text; editing them by
hand without moving the change into the generator (or changing the pin map without regenerating)
would silently fork the two. Exit 1 names the stale file and the first differing line.
"""
import os
import subprocess
import sys


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    src, out = argv[1], argv[2]
    for gen in ("gen_schematic.py", "gen_devboard_wiring.py"):
        subprocess.run([sys.executable, os.path.join(src, "tools", gen), out], check=True)
    bad = 0
    for name in ("cathlab-controller.kicad_sch", "cathlab.kicad_sym", os.path.join("docs", "devboard-wiring.md")):
        with open(os.path.join(src, name), encoding="utf-8") as fh:
            committed = fh.read().splitlines()
        with open(os.path.join(out, name), encoding="utf-8") as fh:
            fresh = fh.read().splitlines()
        if committed == fresh:
            print(f"ok: {name} matches the generator ({len(fresh)} lines)")
            continue
        bad += 1
        for i, (a, b) in enumerate(zip(committed, fresh)):
            if a != b:
                print(f"STALE: {name} line {i + 1}:\n  committed: {a[:160]}\n  generator: {b[:160]}")
                break
        else:
            print(f"STALE: {name}: {len(committed)} committed lines, generator writes {len(fresh)}")
    if bad:
        print("run the generators in hw-schematics/tools/ and commit the result")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
