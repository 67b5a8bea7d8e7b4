#!/usr/bin/env python3
"""Hostile-input runner: every case must be refused cleanly.

Each case (cases*.json, built by make_cases.py) mutates copies of the small files in data/,
runs dempc once in a fresh folder and asserts:
  * exit code in 1..125 (no crash, no signal, no success);
  * stderr names the key, option or file (each entry of "names"; "a|b" accepts either);
  * nothing written: no file or folder created, changed or removed in the case folder (outputs,
    out-dirs, tables, surrogates, caches: XDG_CACHE_HOME and HOME point inside it).
Usage: run_hostile.py DEMPC CASES.json [CASES.json ...] [--work DIR] [--only SUBSTRING] [--list-failures]
"""
import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "data")


def set_path(doc, path, value, delete=False):
    keys = path.split(".")
    node = doc
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        if delete:
            del node[int(last)]
        else:
            node[int(last)] = value
    elif delete:
        del node[last]
    else:
        node[last] = value


def apply_edit(folder, edit):
    path = os.path.join(folder, edit["file"])
    if "text" in edit:  # raw bytes of a broken file
        with open(path, "w") as f:
            f.write(edit["text"])
        return
    if edit.get("mkdir"):  # the path becomes a folder
        if os.path.exists(path):
            os.remove(path)
        os.makedirs(path)
        return
    if edit.get("truncate") is not None:
        with open(path, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[: edit["truncate"]])
        return
    with open(path) as f:
        doc = json.load(f)
    for p, v in edit.get("set", {}).items():
        set_path(doc, p, v)
    for p in edit.get("delete", []):
        set_path(doc, p, None, delete=True)
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)


def snapshot(folder):
    state = {}
    for root, dirs, files in os.walk(folder):
        for d in dirs:
            state[os.path.relpath(os.path.join(root, d), folder)] = "dir"
        for name in files:
            p = os.path.join(root, name)
            with open(p, "rb") as f:
                state[os.path.relpath(p, folder)] = hashlib.sha256(f.read()).hexdigest()
    return state


def run_case(dempc, case, work):
    folder = os.path.join(work, case["name"])
    shutil.rmtree(folder, ignore_errors=True)
    shutil.copytree(DATA, folder)
    for edit in case.get("edits", []):
        apply_edit(folder, edit)
    before = snapshot(folder)
    env = dict(os.environ, XDG_CACHE_HOME=os.path.join(folder, "xdg-cache"), HOME=folder,
               OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive")
    try:
        proc = subprocess.run([dempc] + case["argv"], cwd=folder, env=env, capture_output=True,
                              text=True, timeout=case.get("timeout", 60))
    except subprocess.TimeoutExpired:
        return "timed out"
    problems = []
    if not 1 <= proc.returncode <= 125:
        problems.append("exit code %d" % proc.returncode)
    err = proc.stderr.lower()
    for name in case.get("names", []):
        if not any(alt.lower() in err for alt in name.split("|")):
            problems.append("stderr does not name %r" % name)
    after = snapshot(folder)
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    if changed:
        problems.append("written: " + ", ".join(changed[:5]))
    if problems:
        tail = proc.stderr.strip().splitlines()[-1:] if proc.stderr.strip() else ["(no stderr)"]
        return "; ".join(problems) + " | stderr: " + tail[0][:200]
    shutil.rmtree(folder, ignore_errors=True)
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dempc")
    ap.add_argument("cases", nargs="+")
    ap.add_argument("--work", default=None)
    ap.add_argument("--only", default="")
    ap.add_argument("--list-failures", action="store_true",
                    help="report the failures but exit 0 (for case lists fixed elsewhere)")
    a = ap.parse_args()
    dempc = os.path.abspath(a.dempc)
    work = a.work or tempfile.mkdtemp(prefix="dempc-hostile-")
    os.makedirs(work, exist_ok=True)
    cases = []
    for path in a.cases:
        with open(path) as f:
            cases += json.load(f)["cases"]
    names = [c["name"] for c in cases]
    assert len(names) == len(set(names)), "duplicate case names"
    by_area, failures = {}, []
    for case in cases:
        if a.only not in case["name"]:
            continue
        problem = run_case(dempc, case, work)
        area = by_area.setdefault(case["area"], [0, 0])
        area[0] += 1
        if problem:
            area[1] += 1
            failures.append((case["name"], problem))
            print("FAIL %s: %s" % (case["name"], problem))
    total = sum(v[0] for v in by_area.values())
    print("hostile cases: %d run, %d refused cleanly, %d failed" %
          (total, total - len(failures), len(failures)))
    for area, (n, bad) in sorted(by_area.items()):
        print("  %-10s %4d cases, %3d failed" % (area, n, bad))
    if not failures:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if (not failures or a.list_failures) else 1


if __name__ == "__main__":
    sys.exit(main())
