#!/usr/bin/env python3
"""check_docs — the hardware documents agree with the firmware's pin map and the mechanics.

usage: check_docs.py HW_SCHEMATICS_DIR PINMAP_JSON

The resolution figures in hw-schematics/README.md and in the drawings are derived numbers:
  insertion [mm/count]  = pi * D_wheel / (4 * ppr_insertion)
  twist     [rad/count] = 2 pi / (4 * ppr_twist * z_sleeve / z_encoder)
with ppr from the pin map and D_wheel, z from mechanics.json. If the firmware changes an
encoder, or the wheel changes, this fails until the documents are updated. It also checks that
the twist rollers' grip beats the sleeve's drag (2 mu N r > drag at the smallest catheter), that
the box BOM rows are complete and listed in the markdown, and that the drawings are valid SVG.
Exit 0 ok, 1 with one line per stale figure, 2 bad input, 77 no pin map (ctest: skipped).
"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

BOM_COLUMNS = ["item", "qty", "description", "manufacturer", "mpn", "alternatives", "notes"]


def load_json(path):
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, json.JSONDecodeError) as e:
        raise SystemExit(f"error: {path}: {e}")


def number(d, key, path):
    v = d.get(key)
    if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        print(f"error: {path}: '{key}' must be a positive number")
        sys.exit(2)
    return v


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    hw, pinmap = argv[1], argv[2]
    if not os.path.exists(pinmap):
        print(f"skipped: no pin map at {pinmap}")
        return 77
    pm = load_json(pinmap)
    mech_path = os.path.join(hw, "mechanics.json")
    mech = load_json(mech_path)
    try:
        ppr_i = int(pm["encoders"]["insertion"]["ppr"])
        ppr_t = int(pm["encoders"]["twist"]["ppr"])
    except (KeyError, TypeError, ValueError):
        print(f"error: {pinmap}: encoders.insertion.ppr / encoders.twist.ppr missing")
        return 2
    d_mm = number(mech, "insertion_wheel_diameter_mm", mech_path)
    z_s = number(mech, "twist_pulley_teeth_sleeve", mech_path)
    z_e = number(mech, "twist_pulley_teeth_encoder", mech_path)
    cpr_i, cpr_t = 4 * ppr_i, 4 * ppr_t
    mm_per_count = math.pi * d_mm / cpr_i
    rad_per_count = 2 * math.pi / (cpr_t * z_s / z_e)
    cpr_t_sleeve = round(cpr_t * z_s / z_e)

    errors = []
    with open(os.path.join(hw, "README.md"), encoding="utf-8") as fh:
        readme = fh.read()
    want_readme = [
        f"{mm_per_count:.5f} mm/count", f"{1 / mm_per_count:.2f} counts/mm",
        f"{rad_per_count * 1e3:.3f} mrad/count", f"{math.degrees(rad_per_count):.4f}°/count",
        f"{ppr_i} P/R", f"{ppr_t} P/R", f"| {cpr_i} |", f"| {cpr_t_sleeve} |",
        f"nominal_calibration({cpr_i}, {cpr_t_sleeve}, {d_mm:.1f})", f"D = {d_mm:.1f} mm",
    ]
    for s in want_readme:
        if s not in readme:
            errors.append(f"README.md: expected '{s}' (from the pin map and mechanics.json)")

    # grip of the twist rollers at the thinnest catheter against the sleeve's drag
    mu = number(mech, "twist_roller_friction", mech_path)
    n_lo, n_hi = mech["twist_roller_force_N"]
    r_mm = number(mech, "catheter_radius_mm_min", mech_path)
    drag = number(mech, "twist_drag_torque_mNm", mech_path)
    grip_lo, grip_hi = 2 * mu * n_lo * r_mm, 2 * mu * n_hi * r_mm      # [N*mm] = [mN*m]
    if grip_lo <= drag:
        errors.append(f"mechanics: roller grip {grip_lo:.1f} mN·m <= drag {drag} mN·m at the thinnest catheter")
    for s in (f"{grip_lo:.1f}–{grip_hi:.1f} mN·m",):
        if s not in readme:
            errors.append(f"README.md: expected grip torque '{s}'")

    # max count rates quoted in the README
    v = number(mech, "max_insertion_speed_mm_s", mech_path)
    w = number(mech, "max_twist_speed_rev_s", mech_path)
    for s in (f"{v / mm_per_count / 1e3:.1f} k counts/s", f"{w * cpr_t_sleeve / 1e3:.1f} k counts/s"):
        if s not in readme:
            errors.append(f"README.md: expected count rate '{s}'")

    # drawings: valid svg with a title, and the figures they print
    want_svg = {
        "insertion-encoder.svg": [f"{mm_per_count:.5f} mm/count", f"{d_mm:g} mm / {cpr_i}", f"{ppr_i} PPR"],
        "twist-sleeve.svg": [f"{rad_per_count * 1e3:.3f} mrad/count", f"2π / {cpr_t_sleeve}", f"{ppr_t} PPR"],
        "box-layout.svg": [],
        "sheath-port.svg": [],
    }
    for name, wants in want_svg.items():
        path = os.path.join(hw, "docs", name)
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as e:
            errors.append(f"docs/{name}: {e}")
            continue
        if not root.tag.endswith("svg") or root.find("{http://www.w3.org/2000/svg}title") is None:
            errors.append(f"docs/{name}: not an svg with a <title>")
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        for s in wants:
            if s not in text:
                errors.append(f"docs/{name}: expected '{s}'")

    # box bom: columns, quantities, part numbers, the encoders' resolution, markdown listing
    bom_path = os.path.join(hw, "bom", "box-bom.csv")
    with open(bom_path, encoding="utf-8", newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows or rows[0] != BOM_COLUMNS:
        errors.append(f"bom/box-bom.csv: header must be {','.join(BOM_COLUMNS)}")
        rows = [BOM_COLUMNS]
    with open(os.path.join(hw, "bom", "box-bom.md"), encoding="utf-8") as fh:
        md = fh.read()
    items = {}
    for n, r in enumerate(rows[1:], 2):
        if len(r) != len(BOM_COLUMNS):
            errors.append(f"bom/box-bom.csv line {n}: {len(r)} fields, expected {len(BOM_COLUMNS)}")
            continue
        row = dict(zip(BOM_COLUMNS, r))
        items[row["item"]] = row
        if not row["qty"].isdigit() or int(row["qty"]) < 1:
            errors.append(f"bom/box-bom.csv line {n} ({row['item']}): qty '{row['qty']}' is not a positive integer")
        if not row["description"] or not row["manufacturer"]:
            errors.append(f"bom/box-bom.csv line {n} ({row['item']}): description and manufacturer required")
        if not row["mpn"] and row["manufacturer"] != "custom":
            errors.append(f"bom/box-bom.csv line {n} ({row['item']}): no part number")
        if f"| {row['item']} |" not in md:
            errors.append(f"bom/box-bom.md: item {row['item']} missing")
    for axis, ppr in (("insertion", ppr_i), ("twist", ppr_t)):
        row = items.get(f"encoder.{axis}")
        if row is None:
            errors.append(f"bom/box-bom.csv: no encoder.{axis} row")
        elif f"{ppr}P/R" not in row["mpn"]:
            errors.append(f"bom/box-bom.csv: encoder.{axis} '{row['mpn']}' is not the pin map's {ppr} P/R")

    print(f"insertion {ppr_i} P/R, D {d_mm} mm: {mm_per_count:.5f} mm/count; "
          f"twist {ppr_t} P/R x {z_s:g}/{z_e:g}: {rad_per_count * 1e3:.3f} mrad/count; "
          f"roller grip {grip_lo:.1f}-{grip_hi:.1f} mN·m vs drag {drag} mN·m")
    for e in errors:
        print(f"FAIL  {e}")
    print(f"{len(errors)} stale or missing figure(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
