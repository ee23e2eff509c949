#!/usr/bin/env python3
"""check_generated — the committed schematic and symbol library are what gen_schematic.py writes.

usage: check_generated.py HW_SCHEMATICS_DIR OUT_DIR
The schematic is generated text; editing it by hand (or in KiCad) without moving the change into
the generator would silently fork the two. Exit 1 names the stale file and the first differing line.
"""
import os
import subprocess
import sys


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    src, out = argv[1], argv[2]
    gen = os.path.join(src, "tools", "gen_schematic.py")
    subprocess.run([sys.executable, gen, out], check=True)
    bad = 0
    for name in ("cathlab-controller.kicad_sch", "cathlab.kicad_sym"):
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
        print("run hw-schematics/tools/gen_schematic.py and commit the result")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
