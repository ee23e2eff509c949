#!/usr/bin/env python3
"""stack_report — worst-case stack depth of a firmware image from gcc's -fcallgraph-info=su.

Reads every .ci (VCG call graph with each function's frame size) under a build directory, then
for each root (main and the interrupt handlers) finds the deepest call path. Indirect calls are
resolved to a given set of candidate targets (the tick handler trampoline, nanopb's stream
callbacks) per calling function; recursion (nanopb encodes a submessage by calling itself) is followed to a given
depth, the nesting depth of rig.proto's messages. The nested worst case assumes every
interrupt preempts the one below it (conservative), each adding an 8-word exception frame.
usage: stack_report.py BUILD_DIR --roots main,TIM3_IRQHandler,...
                       [--indirect caller=target,caller=target] [--recursion 2]
"""
import argparse
import os
import re
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
SIZE = re.compile(r'\\n(\d+) bytes \(([a-z,]+)\)')


def load(build_dir):
    frame, name, dynamic, calls = {}, {}, set(), {}
    paths = [os.path.join(d, f) for d, _, fs in os.walk(build_dir) for f in fs if f.endswith(".ci")]
    for path in paths:  # (os.walk: glob would skip the hidden .deps/ tree of nanopb)
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        for title, label in NODE.findall(text):
            m = SIZE.search(label)
            if m:
                frame[title] = int(m.group(1))
                if m.group(2) != "static":
                    dynamic.add(title)
            name.setdefault(title, label.split("\\n")[0])
        for src, dst in EDGE.findall(text):
            calls.setdefault(src, set()).add(dst)
    return frame, name, dynamic, calls


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build_dir")
    ap.add_argument("--roots", required=True)
    ap.add_argument("--indirect", default="")
    ap.add_argument("--recursion", type=int, default=2)
    ap.add_argument("--exception-frame", type=int, default=32)
    args = ap.parse_args()
    frame, name, dynamic, calls = load(args.build_dir)
    if not frame:
        print("stack: no .ci call graphs found", file=sys.stderr)
        return 1
    # caller -> candidate targets of its indirect calls (substring match on symbol names)
    rules = [tuple(r.split("=", 1)) for r in args.indirect.split(",") if "=" in r]

    def indirect_targets(caller):
        return {t for c, w in rules if c in caller or c in name.get(caller, "")
                for t in frame if w in t or w in name.get(t, "")}

    unknown = set()
    unresolved = set()

    def worst(fn, depth_of, caller=None):
        # deepest path below fn; depth_of counts how often each function is on the path
        if depth_of.get(fn, 0) >= args.recursion:
            return 0, []
        targets = calls.get(fn, set())
        if fn == "__indirect_call":
            targets = indirect_targets(caller)
            if not targets:
                unresolved.add(name.get(caller, caller))
            own = 0
        else:
            own = frame.get(fn)
            if own is None:
                unknown.add(name.get(fn, fn))  # library code without a call graph (libgcc, newlib)
                own = 0
        depth_of[fn] = depth_of.get(fn, 0) + 1
        best, best_path = 0, []
        for t in targets:
            d, p = worst(t, depth_of, fn)
            if d > best:
                best, best_path = d, p
        depth_of[fn] -= 1
        return own + best, [fn] + best_path

    total = 0
    roots = [r for r in args.roots.split(",") if r]
    for i, r in enumerate(roots):
        if r not in frame:
            print(f"stack: root {r} not found")
            continue
        d, path = worst(r, {})
        extra = 0 if i == 0 else args.exception_frame
        total += d + extra
        chain = " > ".join(f"{name.get(p, p).split('(')[0]}[{frame.get(p, 0)}]" for p in path)
        print(f"stack: {r}: {d} B{' + ' + str(extra) + ' B exception frame' if extra else ''}: {chain}")
    print(f"stack: nested worst case (every interrupt preempting the one below): {total} B")
    dyn = sorted(name.get(d, d) for d in dynamic)
    if dyn:
        print("stack: functions with dynamic frames: " + ", ".join(dyn))
    if unresolved:
        print("stack: indirect calls not resolved (unused callbacks, counted as 0) in: " + ", ".join(sorted(unresolved)))
    if unknown:
        print("stack: called without a call graph (counted as 0): " + ", ".join(sorted(unknown)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
