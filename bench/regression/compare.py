#!/usr/bin/env python3
"""Compares two folders of railstab results number by number.

    compare.py BASELINE_DIR CANDIDATE_DIR [--rtol 1e-9]

Each folder holds one sub-folder per job (as written by run.sh). Every CSV
and summary.json present in the baseline must exist in the candidate with
the same columns and rows; numbers must agree to rtol relative (with an
absolute floor of rtol times the column's largest magnitude, so that values
that are round-off around zero compare sensibly). Timing fields
(wall_time_s, elapsed, eta) are ignored. Exits 1 on any difference.
"""
import csv
import json
import math
import pathlib
import sys

# Eigenvalues with |s| below this (1/s: time constants over 100 s) are the
# integrator and structural modes at z = 1; z = e^{sT} cannot fix s better
# than about 1e-13 / T absolutely, and a near-double pair there is
# ill-conditioned, so their damping ratio is round-off. Their real and
# imaginary parts are still compared (against the column's scale).
SLOW_MODE = 1e-2
IGNORED = {"wall_time_s", "elapsed_s", "elapsed", "eta_s", "job_id"}


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def close(a, b, rtol, floor):
    if math.isnan(a) and math.isnan(b):
        return True
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= max(rtol * max(abs(a), abs(b)), floor)


def canonical(rows):
    """eigenvalues.csv: the order within one system and speed carries no
    meaning (it is the eigen solver's); compare in a canonical order, the
    real part rounded so that round-off cannot swap a pair."""
    header, body = rows[0], rows[1:]
    if "real" not in header or "imag" not in header:
        return rows
    i_sys = header.index("system") if "system" in header else None
    i_speed, i_re, i_im = header.index("speed"), header.index("real"), header.index("imag")
    def key(r):
        return (r[i_sys] if i_sys is not None else "", float(r[i_speed]),
                -round(float(r[i_re]), 6), -float(r[i_im]))
    return [header] + sorted(body, key=key)


def compare_csv(base, cand, rtol, report):
    with open(base) as f:
        rows_a = list(csv.reader(f))
    with open(cand) as f:
        rows_b = list(csv.reader(f))
    if base.name == "eigenvalues.csv" and rows_a and rows_b:
        rows_a, rows_b = canonical(rows_a), canonical(rows_b)
    if not rows_a:
        return 0
    if rows_a[0] != rows_b[0]:
        report(f"{cand}: header {rows_b[0]} != {rows_a[0]}")
        return 1
    if len(rows_a) != len(rows_b):
        report(f"{cand}: {len(rows_b) - 1} rows, baseline {len(rows_a) - 1}")
        return 1
    header = rows_a[0]
    scale = [0.0] * len(header)
    for row in rows_a[1:]:
        for j, v in enumerate(row):
            x = number(v)
            if x is not None and math.isfinite(x):
                scale[j] = max(scale[j], abs(x))
    bad = 0
    eigen = "real" in header and "imag" in header and "damping_ratio" in header
    for i, (ra, rb) in enumerate(zip(rows_a[1:], rows_b[1:]), start=2):
        slow = False
        if eigen:
            s = complex(float(ra[header.index("real")]), float(ra[header.index("imag")]))
            slow = abs(s) < SLOW_MODE
        for j, (va, vb) in enumerate(zip(ra, rb)):
            if header[j] in IGNORED or (slow and header[j] == "damping_ratio"):
                continue
            xa, xb = number(va), number(vb)
            if xa is None or xb is None:
                if va != vb:
                    report(f"{cand}:{i} {header[j]}: '{vb}' != '{va}'")
                    bad += 1
            elif not close(xa, xb, rtol, rtol * scale[j]):
                report(f"{cand}:{i} {header[j]}: {xb!r} != {xa!r}")
                bad += 1
            if bad > 20:
                return bad
    return bad


def walk(a, b, path, rtol, report):
    if isinstance(a, dict):
        if not isinstance(b, dict):
            report(f"{path}: not an object")
            return 1
        bad = 0
        for k, v in a.items():
            if k in IGNORED:
                continue
            if k not in b:
                report(f"{path}.{k}: missing")
                bad += 1
            else:
                bad += walk(v, b[k], f"{path}.{k}", rtol, report)
        return bad
    if isinstance(a, list):
        if not isinstance(b, list) or len(a) != len(b):
            report(f"{path}: list length differs")
            return 1
        return sum(walk(x, y, f"{path}[{i}]", rtol, report) for i, (x, y) in enumerate(zip(a, b)))
    xa, xb = number(a), number(b)
    if isinstance(a, (int, float)) and not isinstance(a, bool) and xb is not None:
        return 0 if close(xa, xb, rtol, 1e-300) else (report(f"{path}: {b!r} != {a!r}") or 1)
    return 0 if a == b else (report(f"{path}: {b!r} != {a!r}") or 1)


def main():
    args = sys.argv[1:]
    rtol = 1e-9
    if "--rtol" in args:
        i = args.index("--rtol")
        rtol = float(args[i + 1])
        del args[i : i + 2]
    base, cand = map(pathlib.Path, args)
    messages = []
    bad = compared = 0
    for f in sorted(base.rglob("*")):
        if f.suffix not in (".csv", ".json") or not f.is_file():
            continue
        g = cand / f.relative_to(base)
        if not g.exists():
            messages.append(f"{g}: missing")
            bad += 1
            continue
        compared += 1
        if f.suffix == ".csv":
            bad += compare_csv(f, g, rtol, messages.append)
        else:
            bad += walk(json.loads(f.read_text()), json.loads(g.read_text()), str(g), rtol,
                        messages.append)
    for m in messages[:60]:
        print(m)
    print(f"compared {compared} files at rtol {rtol:g}: {'no difference' if bad == 0 else f'{bad} differences'}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
