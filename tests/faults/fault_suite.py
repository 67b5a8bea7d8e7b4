#!/usr/bin/env python3
"""Fault suite: calibrate and batch under a hostile operator.

Kills (SIGKILL at progress lines and at times, also with the killed process left a zombie),
leftovers of kills inside writes, concurrent writers, corrupted caches and tables, foreign and
never-ending paths, file-size limits. After every fault the table is absent or complete and
valid, and a rerun of the same command gives the uninterrupted run's table bitwise (apart from
the run's own counts, time and date), with no temporary file left behind.

Usage: fault_suite.py DEMPC WORKDIR   (exit 1 if any case is not survived; ~2 min on 2 cores)
"""
import hashlib, json, os, shutil, signal, sqlite3, subprocess, sys, threading, time

DEMPC, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
PARTICLES = "1500"
PHASES = {"format": "dempc-phases", "version": 1, "units": "SI",
          "phases": [{"name": "glass", "E": 78e9, "nu": 0.206},
                     {"name": "alumina", "E": 340e9, "nu": 0.24},
                     {"name": "zirconia", "E": 205e9, "nu": 0.26}]}
ENV = dict(os.environ, OMP_NUM_THREADS="2", OMP_WAIT_POLICY="passive")
counts = {}  # kind -> [cases, survived]
failures = []


def calibrate_args(d):
    return [DEMPC, "calibrate", "--phases", f"{WORK}/phases.json", "--particles", PARTICLES,
            "--cache", f"{d}/cache/runs.sqlite", "--table", f"{d}/tables/t.json",
            "--out", f"{d}/out.json"]


def batch_args(d):
    return [DEMPC, "batch", f"{WORK}/phases.json", "--particles", PARTICLES, "--samples", "24",
            "--max-degree", "3", "--jobs", "2", "--cache", f"{d}/cache/runs.sqlite",
            "--table", f"{d}/tables/t.json", "--out", f"{d}/out.json"]


def run(args, timeout=120, limit_kb=None):
    pre = None
    if limit_kb is not None:
        import resource
        pre = lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (limit_kb * 1024, limit_kb * 1024))
    p = subprocess.run(args, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       timeout=timeout, preexec_fn=pre)
    return p.returncode, p.stderr.decode(errors="replace")


def normal_table(path):
    """The table without what differs between runs: checksum, run counts, time, date."""
    doc = json.load(open(path))
    doc.pop("checksum", None)
    for p in doc["phases"]:
        for k in ("computed", "cache_hits", "wall_seconds", "date"):
            p["run"].pop(k, None)
    doc["phases"].sort(key=lambda p: p["name"])
    return json.dumps(doc, sort_keys=True)


def leftovers(d):
    found = []
    for root, _, files in os.walk(d):
        found += [os.path.join(root, f) for f in files if ".tmp." in f or ".tmp-" in f]
    return found


def sha(path):  # of regular files only (a device never ends)
    if os.path.islink(path) or not os.path.isfile(path):
        return None
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def fresh(name):
    d = os.path.join(WORK, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def record(kind, name, problems):
    c = counts.setdefault(kind, [0, 0])
    c[0] += 1
    if problems:
        failures.append(f"{kind}/{name}: " + "; ".join(problems))
    else:
        c[1] += 1


def check_state_after_fault(d, reference, problems):
    """The table left by a fault: absent, or valid with only phases equal to the reference's."""
    table = f"{d}/tables/t.json"
    if not os.path.exists(table):
        return
    rc, err = run([DEMPC, "table", "show", table, "--json"])
    if rc != 0:
        problems.append(f"table left by the fault is not valid: {err.strip()[-200:]}")
        return
    ref = {p["name"]: p for p in json.loads(reference)["phases"]}
    for p in json.loads(normal_table(table))["phases"]:
        if json.dumps(p, sort_keys=True) != json.dumps(ref.get(p["name"]), sort_keys=True):
            problems.append(f"phase {p['name']} left by the fault differs from the reference")


def check_rerun(d, args, reference, problems):
    try:
        rc, err = run(args)
    except subprocess.TimeoutExpired:
        problems.append("rerun still running after 120 s")
        return
    if rc != 0:
        problems.append(f"rerun failed (exit {rc}): {err.strip()[-300:]}")
        return
    if normal_table(f"{d}/tables/t.json") != reference:
        problems.append("rerun table differs from the uninterrupted run's")
    if leftovers(d):
        problems.append("temporaries left: " + ", ".join(leftovers(d)))


def start(args):
    log = open(os.path.join(WORK, "killed.err"), "wb")
    p = subprocess.Popen(args, env=ENV, stdout=subprocess.DEVNULL, stderr=log)
    return p, log


def kill_at_line(args, pattern, reap=True, timeout=60):
    """Starts args, SIGKILLs it once `pattern` appears on its stderr (or at the end)."""
    p, log = start(args)
    deadline = time.time() + timeout
    while p.poll() is None and time.time() < deadline:
        if pattern in open(log.name, errors="replace").read():
            break
        time.sleep(0.002)
    if p.poll() is None:
        p.send_signal(signal.SIGKILL)
    if reap:
        p.wait()
    log.close()
    return p


def kill_after(args, seconds):
    p, log = start(args)
    try:
        p.wait(timeout=seconds)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGKILL)
        p.wait()
    log.close()


def dead_pid():
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


# ---------------------------------------------------------------------------------------------
os.makedirs(WORK, exist_ok=True)
json.dump(PHASES, open(f"{WORK}/phases.json", "w"))
t0 = time.time()
references = {}
for kind, make in (("calibrate", calibrate_args), ("batch", batch_args)):
    d = fresh(f"ref_{kind}")
    rc, err = run(make(d))
    if rc != 0:
        print(f"the uninterrupted {kind} run failed (exit {rc}):\n{err}")
        sys.exit(1)
    references[kind] = normal_table(f"{d}/tables/t.json")
    # A rerun on the warm cache gives the same table (a result does not depend on the cache).
    rc, err = run(make(d))
    record("warm rerun", kind, [] if rc == 0 and normal_table(f"{d}/tables/t.json") ==
           references[kind] else [f"warm rerun differs (exit {rc})"])
print(f"references in {time.time() - t0:.1f} s", flush=True)

# SIGKILL at progress lines (deterministic points) and at times (anywhere, writes included).
kill_points = {
    "calibrate": ["packing:", "glass: eval 1:", "glass: eval 3:", "glass: eval 4:",
                  "glass: calibrated", "alumina: eval 3:", "alumina: eval 6", "zirconia: eval 5",
                  "zirconia: calibrated", "table written", 0.05, 0.2, 0.4, 0.7, 1.0],
    "batch": ["surrogate: building", "surrogate: 16/24", "surrogate: fitted", "DEM run 1",
              "designed by", "table written", 0.3, 1.0, 1.8],
}
for kind, points in kill_points.items():
    make = calibrate_args if kind == "calibrate" else batch_args
    for k, point in enumerate(points):
        d = fresh(f"kill_{kind}_{k}")
        if isinstance(point, str):
            kill_at_line(make(d), point)
        else:
            kill_after(make(d), point)
        problems = []
        check_state_after_fault(d, references[kind], problems)
        check_rerun(d, make(d), references[kind], problems)
        record(f"SIGKILL {kind}", str(point), problems)
print(f"kills done at {time.time() - t0:.1f} s", flush=True)

# A killed child its parent has not reaped (a zombie) must not block the next run's claims.
d = fresh("zombie")
zombie = kill_at_line(calibrate_args(d), "glass: eval 3:", reap=False)
start_time = time.time()
problems = []
check_rerun(d, calibrate_args(d), references["calibrate"], problems)
if time.time() - start_time > 60:
    problems.append("the rerun waited for the zombie's claim")
zombie.wait()
record("zombie claim", "calibrate", problems)

# Leftovers of kills inside writes: temporaries of dead writers are removed by the next run.
for kind, make in (("calibrate", calibrate_args), ("batch", batch_args)):
    d = fresh(f"leftover_{kind}")
    shutil.copytree(f"{WORK}/ref_{kind}/cache", f"{d}/cache")
    shutil.copytree(f"{WORK}/ref_{kind}/tables", f"{d}/tables")
    pid = dead_pid()
    open(f"{d}/tables/t.json.tmp.{pid}", "w").write('{"format": "dempc-calibration", "ver')
    packings = os.listdir(f"{d}/cache/packings")
    open(f"{d}/cache/packings/{packings[0]}.tmp.{pid}", "w").write("[1, 2")
    if kind == "batch":
        model = [f for f in os.listdir(f"{d}/tables/surrogates") if f.endswith(".json")][0]
        open(f"{d}/tables/surrogates/{model}.tmp-{pid}-123-0", "w").write("{")
    live = f"{d}/tables/t.json.tmp.{os.getpid()}"  # a live writer's: must stay
    open(live, "w").write("x")
    problems = []
    rc, err = run(make(d))
    if rc != 0:
        problems.append(f"run failed (exit {rc}): {err[-300:]}")
    if not os.path.exists(live):
        problems.append("a live writer's temporary was removed")
    os.remove(live)
    if leftovers(d):
        problems.append("temporaries left: " + ", ".join(leftovers(d)))
    if normal_table(f"{d}/tables/t.json") != references[kind]:
        problems.append("table differs")
    record("leftovers of killed writes", kind, problems)

# Concurrent writers: 4 calibrate runs on one fresh cache and table (2 rounds), 2 calibrate +
# 2 batch on one cache, and a foreign SQLite client holding the new file's write lock.
for round_ in range(2):
    d = fresh(f"concurrent_{round_}")
    procs = [subprocess.Popen(calibrate_args(d), env=ENV, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE) for _ in range(4)]
    results = [(p.wait(), p.stderr.read().decode(errors="replace")) for p in procs]
    problems = [f"a writer failed (exit {rc}): {err[-200:]}" for rc, err in results if rc != 0]
    if not problems and normal_table(f"{d}/tables/t.json") != references["calibrate"]:
        problems.append("table differs")
    if leftovers(d):
        problems.append("temporaries left")
    record("4 concurrent writers", f"calibrate round {round_}", problems)
d = fresh("concurrent_mixed")
os.makedirs(f"{d}/b")
procs = []
for k in range(4):
    sub = f"{d}/w{k}"
    args = (calibrate_args if k < 2 else batch_args)(sub)
    args[args.index("--cache") + 1] = f"{d}/shared/runs.sqlite"
    procs.append((k, subprocess.Popen(args, env=ENV, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.PIPE)))
problems = []
for k, p in procs:
    rc = p.wait()
    if rc != 0:
        problems.append(f"writer {k} failed (exit {rc}): {p.stderr.read().decode()[-200:]}")
    elif normal_table(f"{d}/w{k}/tables/t.json") != references["calibrate" if k < 2 else "batch"]:
        problems.append(f"writer {k}'s table differs")
record("4 concurrent writers", "2 calibrate + 2 batch, one cache", problems)

d = fresh("foreign_lock")
os.makedirs(f"{d}/cache")
peer = sqlite3.connect(f"{d}/cache/runs.sqlite", isolation_level=None, check_same_thread=False)
peer.execute("BEGIN IMMEDIATE")
threading.Timer(0.5, lambda: peer.execute("COMMIT")).start()
problems = []
check_rerun(d, calibrate_args(d), references["calibrate"], problems)
record("4 concurrent writers", "foreign client holds BEGIN IMMEDIATE on the new file", problems)
print(f"concurrency done at {time.time() - t0:.1f} s", flush=True)


# Corruption of tables: refused naming the file, the table left as it was, nothing computed.
def refused_untouched(d, args, path, what, expect_in_message):
    before = sha(path)
    started = time.time()
    try:
        rc, err = run(args, timeout=30)
    except subprocess.TimeoutExpired:
        return [f"{what}: still running after 30 s"]
    problems = []
    if not 1 <= rc <= 125:
        problems.append(f"{what}: exit {rc}, expected a refusal 1-125")
    if expect_in_message not in err:
        problems.append(f"{what}: message does not name {expect_in_message}: {err.strip()[-200:]}")
    if os.path.lexists(path) and not os.path.islink(path) and sha(path) != before:
        problems.append(f"{what}: {path} was changed")
    if time.time() - started > 20:
        problems.append(f"{what}: took {time.time() - started:.0f} s")
    return problems


ref_table = f"{WORK}/ref_calibrate/tables/t.json"
text = open(ref_table).read()
at = text.index('"K_star": ') + len('"K_star": ') + 2
damages = {
    "digit changed (valid JSON)": text[:at] + ("1" if text[at] != "1" else "2") + text[at + 1:],
    "truncated to half": text[:len(text) // 2],
    "byte flipped": text[:200] + chr(ord(text[200]) ^ 0x20) + text[201:],
    "emptied": "",
}
for name, damaged in damages.items():
    d = fresh("table_damage")
    os.makedirs(f"{d}/tables")
    open(f"{d}/tables/t.json", "w").write(damaged)
    problems = refused_untouched(d, calibrate_args(d), f"{d}/tables/t.json", name,
                                 f"{d}/tables/t.json")
    problems += refused_untouched(d, [DEMPC, "table", "show", f"{d}/tables/t.json"],
                                  f"{d}/tables/t.json", "table show " + name, f"{d}/tables/t.json")
    record("corrupted table", name, problems)
for device in ("/dev/zero", "/dev/full"):
    d = fresh("table_device")
    os.makedirs(f"{d}/tables")
    os.symlink(device, f"{d}/tables/t.json")
    problems = refused_untouched(d, calibrate_args(d), f"{d}/tables/t.json", "--table -> " + device,
                                 f"{d}/tables/t.json")
    problems += refused_untouched(d, [DEMPC, "table", "show", device], device,
                                  "table show " + device, device)
    record("never-ending path", device, problems)
d = fresh("table_dir")
os.makedirs(f"{d}/tables/t.json")
record("never-ending path", "table path is a directory",
       refused_untouched(d, calibrate_args(d), f"{d}/tables/t.json", "directory table",
                         f"{d}/tables/t.json"))


# Corruption of the cache: a rerun survives it (damaged file moved aside, damaged rows
# recomputed) and gives the reference table; a foreign or non-SQLite file is refused untouched.
def damaged_cache_case(name, damage):
    d = fresh("cache_damage")
    shutil.copytree(f"{WORK}/ref_calibrate/cache", f"{d}/cache")
    damage(f"{d}/cache/runs.sqlite", d)
    problems = []
    check_rerun(d, calibrate_args(d), references["calibrate"], problems)
    record("corrupted cache", name, problems)


def flip_bytes(path, _d, count=64):
    data = bytearray(open(path, "rb").read())
    for k in range(count):
        i = (len(data) // 3 + 7919 * k) % len(data)
        data[i] ^= 0xFF
    open(path, "wb").write(bytes(data))


def truncate_half(path, _d):
    os.truncate(path, os.path.getsize(path) // 2)


def edit_rows(path, _d):
    db = sqlite3.connect(path)
    db.execute("UPDATE runs SET value = replace(value, '1', '2')")
    db.commit()
    db.close()


def damage_packing(_path, d):
    for f in os.listdir(f"{d}/cache/packings"):
        p = f"{d}/cache/packings/{f}"
        os.truncate(p, os.path.getsize(p) // 3)


def header_flip(path, _d):
    data = bytearray(open(path, "rb").read())
    data[3] ^= 0x01  # "SQLite format 3" -> "SQLlte ..."
    open(path, "wb").write(bytes(data))


damaged_cache_case("64 bytes flipped", flip_bytes)
damaged_cache_case("truncated to half", truncate_half)
damaged_cache_case("row values edited", edit_rows)
damaged_cache_case("cached packing truncated", damage_packing)
def zero_page(path, _d):
    with open(path, "r+b") as f:
        f.seek(4096)
        f.write(bytes(4096))


damaged_cache_case("second page zeroed", zero_page)

for name, make in (("another program's SQLite database", lambda p: (
        sqlite3.connect(p).execute("CREATE TABLE places (url TEXT)"))),
                   ("a text file", lambda p: open(p, "w").write("not a cache\n")),
                   ("header byte flipped (not SQLite)", None)):
    d = fresh("cache_foreign")
    os.makedirs(f"{d}/cache")
    path = f"{d}/cache/runs.sqlite"
    if make:
        make(path)
    else:
        shutil.copy(f"{WORK}/ref_calibrate/cache/runs.sqlite", path)
        header_flip(path, d)
    time.sleep(0.05)
    record("foreign cache", name, refused_untouched(d, calibrate_args(d), path, name, path))
for device in ("/dev/zero", "/dev/full"):
    d = fresh("cache_device")
    args = calibrate_args(d)
    args[args.index("--cache") + 1] = device
    record("never-ending path", "--cache " + device, refused_untouched(d, args, device, device, device))
print(f"corruption done at {time.time() - t0:.1f} s", flush=True)

# Full disk: RLIMIT_FSIZE (ulimit -f) at several sizes. The run fails cleanly (exit 1-125, not
# SIGXFSZ) or succeeds; then a run without the limit gives the reference, with no leftovers.
for kb in (1, 8, 64, 256):
    for kind, make in (("calibrate", calibrate_args), ("batch", batch_args)):
        d = fresh(f"fsize_{kind}_{kb}")
        try:
            rc, err = run(make(d), limit_kb=kb)
        except subprocess.TimeoutExpired:
            rc, err = 999, "timeout"
        problems = []
        if rc < 0 or rc > 125:
            problems.append(f"limited run ended with {rc} (killed by a signal?)")
        check_state_after_fault(d, references[kind], problems)
        check_rerun(d, make(d), references[kind], problems)
        record("file-size limit (full disk)", f"{kind} {kb} KiB", problems)
# Unwritable places: a table under a path that is a file; a cache folder that is a file.
d = fresh("unwritable")
open(f"{d}/tables", "w").write("a file, not a folder")
record("unwritable path", "table folder is a file",
       refused_untouched(d, calibrate_args(d), f"{d}/tables", "table folder is a file",
                         f"{d}/tables"))
d = fresh("unwritable_cache")
open(f"{d}/cache", "w").write("a file, not a folder")
record("unwritable path", "cache folder is a file",
       refused_untouched(d, calibrate_args(d), f"{d}/cache", "cache folder is a file", f"{d}/cache"))

total = [sum(c[0] for c in counts.values()), sum(c[1] for c in counts.values())]
print(f"\nfault suite: {total[1]} of {total[0]} cases survived ({time.time() - t0:.0f} s)")
for kind, (n, ok) in counts.items():
    print(f"  {kind:32s} {ok:3d} / {n:3d}")
for f in failures:
    print("NOT SURVIVED: " + f)
sys.exit(1 if failures else 0)
