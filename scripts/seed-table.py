#!/usr/bin/env python3
"""One table over several worlds: each row's mean and min-max by area.

    seed-table.py tables-seed-101.json tables-seed-102.json ...

Reads `proca eval` JSON files (the demo's report/tables.json), one per
world, and prints Markdown: per method and area, at each of the three
thresholds, the mean over the files and [min-max]. A method missing from a
file is left out of that file's numbers and the count says so.
"""
import json
import os
import sys



def main(paths):
    worlds = [json.load(open(p)) for p in paths]
    methods, groups = [], []
    cells = {}  # (method, group) -> list of [f, m, c] per world
    for w in worlds:
        kinds = w["methods"][0]["tables"].keys() if w["methods"] else []
        area = next((k for k in kinds if "area" in k.lower()), None)
        if area is None:
            sys.exit(f"no area table in {paths[worlds.index(w)]}")
        for m in w["methods"]:
            if m["method"] not in methods:
                methods.append(m["method"])
            for g in m["tables"][area]:
                if g["group"] not in groups:
                    groups.append(g["group"])
                cells.setdefault((m["method"], g["group"]), []).append([100 * x for x in g["within"]])
    order = [g for g in groups if g != "All"] + (["All"] if "All" in groups else [])
    print(f"Mean [min–max] over {len(worlds)} worlds ({', '.join(os.path.basename(p) for p in paths)}); % of queries within "
          "(0.25 m, 2°) / (0.5 m, 5°) / (5 m, 10°).\n")
    print("| method | " + " | ".join(order) + " |")
    print("|---|" + "---|" * len(order))
    for m in methods:
        row = []
        for g in order:
            v = cells.get((m, g), [])
            if not v:
                row.append("—")
                continue
            parts = []
            for k in range(3):
                xs = [x[k] for x in v]
                parts.append(f"{sum(xs) / len(xs):.1f} [{min(xs):.1f}–{max(xs):.1f}]")
            note = "" if len(v) == len(worlds) else f" ({len(v)} of {len(worlds)})"
            row.append(" / ".join(parts) + note)
        print(f"| {m} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
