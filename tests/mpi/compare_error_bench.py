#!/usr/bin/env python3
"""Compares two `dempc bench --error` results (JSON and CSV) field by field, except what a run
measures of its machine: the times (wall_seconds; per row seconds, seconds_min, seconds_max,
packing_seconds), peak memory (peak_rss_bytes), the date, the command line and machine, the time
fits (scaling: exponent, seconds_at_20000, rms_log_residual; packing_scaling) and, of the key
points, the setting picked as the cheapest and its line (picked by time). Everything else (values,
errors, solver errors, iterations and steps, seeds, references, key points' reached flags, options,
definitions) must be equal, numbers bit for bit (JSON numbers round-trip).
Usage: compare_error_bench.py A.json A.csv B.json B.csv  (exit 1 and the differences if any)."""
import csv
import json
import sys

TIMED_ROW_FIELDS = {"seconds", "seconds_min", "seconds_max", "packing_seconds", "peak_rss_bytes"}
TIMED_FIT_FIELDS = {"exponent", "seconds_at_20000", "rms_log_residual"}


def measured(doc):
    doc = dict(doc)
    for key in ("wall_seconds", "date", "command", "machine", "packing_scaling"):
        doc.pop(key, None)
    doc["settings"] = [{k: v for k, v in r.items() if k not in TIMED_ROW_FIELDS}
                       for r in doc["settings"]]
    doc["scaling"] = [{k: v for k, v in s.items() if k not in TIMED_FIT_FIELDS}
                      for s in doc["scaling"]]
    doc["key_points"] = [{k: v for k, v in p.items() if k not in ("setting", "line")}
                         for p in doc["key_points"]]
    return doc


def csv_rows(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k not in TIMED_ROW_FIELDS}
                for row in csv.DictReader(f)]


def differences(a, b, path=""):
    if type(a) is not type(b):
        return [f"{path}: {a!r} / {b!r}"]
    if isinstance(a, dict):
        return [d for k in sorted(set(a) | set(b)) for d in differences(a.get(k), b.get(k), f"{path}/{k}")]
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} / {len(b)} entries"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: {a!r} / {b!r}"]


def main():
    a_json, a_csv, b_json, b_csv = sys.argv[1:5]
    with open(a_json) as fa, open(b_json) as fb:
        found = differences(measured(json.load(fa)), measured(json.load(fb)))
    found += differences(csv_rows(a_csv), csv_rows(b_csv), "csv")
    for line in found[:40]:
        print("differs:", line)
    rows = len(json.load(open(a_json))["settings"])
    print(f"{rows} settings compared, {len(found)} differences")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
