# The module's API: array shapes, dtypes and ownership, errors naming the field, the GIL
# released during long calls, and no memory growth over 1000 calls.
import json
import subprocess
import threading
import time

import numpy as np
import pytest

import dempc


def tiny_scene(packing_file):
    return {"format": "dempc-scene", "version": 1, "units": "SI",
            "packing": {"file": str(packing_file)}, "bonding": {"gap_ratio": 0.4},
            "materials": {"glass": {"E_star": 1.0e11, "K_star": 5.6}}, "matrix": "glass"}


@pytest.fixture(scope="module")
def packing():
    return dempc.Packing.generate(300, seed=2)


def test_packing_arrays_are_read_only_views_and_cell_a_copy(packing):
    x, r = packing.x, packing.r
    assert x.shape == (300, 3) and r.shape == (300,) and len(packing) == 300
    for a in (x, r):
        assert a.dtype == np.float64 and a.flags.c_contiguous
        assert not a.flags.writeable and not a.flags.owndata  # a view of the packing's memory
        with pytest.raises(ValueError):
            a[0] = 1.0
    assert np.shares_memory(x, packing.x)  # the same buffer at every access
    cell = packing.cell
    assert cell.shape == (3, 3) and cell.flags.owndata and cell.flags.writeable
    cell[0, 0] = -1.0
    assert packing.cell[0, 0] > 0.0  # a copy: the packing is untouched
    # The view keeps its packing alive.
    view = dempc.Packing.generate(50, seed=9).x
    assert view.shape == (50, 3) and np.isfinite(view).all()


def test_from_arrays_and_files_give_back_the_same_bits(packing, tmp_path):
    copy = dempc.Packing.from_arrays(packing.x, packing.r, packing.cell)
    assert copy.content_hash == packing.content_hash
    assert not np.shares_memory(copy.x, packing.x)  # from_arrays copies
    path = tmp_path / "p.json"
    packing.save(path)
    loaded = dempc.Packing.load(path)
    assert loaded.x.tobytes() == packing.x.tobytes() and loaded.r.tobytes() == packing.r.tobytes()
    assert loaded.cell.tobytes() == packing.cell.tobytes()
    # Lists are accepted and converted to float64.
    p = dempc.Packing.from_arrays([[0.0, 0.0, 0.0]], [0.1], np.eye(3).tolist())
    assert p.x.dtype == np.float64 and p.cell.tolist() == np.eye(3).tolist()


def test_foreign_packings_load_and_run_like_their_json(source_dir, tmp_path):
    # The bundled LAMMPS file holds the generated 2k packing at full precision (data/README.md).
    lammps = dempc.Packing.load(source_dir / "data" / "packings" / "lammps_2k.data")
    assert len(lammps) == 2000
    json_path = tmp_path / "p.json"
    lammps.save(json_path)
    assert dempc.Packing.load(json_path).content_hash == lammps.content_hash
    scene = tiny_scene(source_dir / "data" / "packings" / "plain_500_mm.csv")
    scene["packing"].update(cell=[1.5, 1.5, 1.5], scale=1e-3)
    a = dempc.run(scene)
    with pytest.raises(dempc.InputError, match="states no periodic cell"):
        dempc.run(tiny_scene(source_dir / "data" / "packings" / "plain_500_mm.csv"))
    assert a.E > 0 and np.isfinite(a.C).all()


def test_result_arrays_are_owned_copies(small_packing_file):
    result = dempc.run(tiny_scene(small_packing_file))
    C = result.C
    assert C.shape == (6, 6) and C.dtype == np.float64 and C.flags.c_contiguous
    assert C.flags.owndata and C.flags.writeable
    assert np.allclose(C, C.T, rtol=0, atol=1e-6 * C.max())  # symmetric stiffness
    C[0, 0] = 0.0
    assert result.C[0, 0] > 0.0
    assert result.tension_E.shape == (3,) and result.tension_nu.shape == (3, 3)
    assert result.shear_G.shape == (3,) and np.all(np.diag(result.tension_nu) == 0.0)
    # E is the mean of the three lab-test E_i, G that of C44, C55, C66.
    assert result.E == pytest.approx(result.tension_E.mean(), rel=1e-15)
    assert result.G == pytest.approx(np.mean(np.diag(C)[3:]), rel=1e-12)
    assert result.network["bonds"] > 0 and result.timings["solve"] >= 0.0


def test_errors_are_value_and_arithmetic_errors_with_dempcs_messages(tmp_path, small_packing_file):
    assert issubclass(dempc.InputError, ValueError)
    assert issubclass(dempc.NumericalError, ArithmeticError)
    scene = tiny_scene(small_packing_file)
    scene["solver"] = {"tolerance": -1.0}
    with pytest.raises(dempc.InputError, match="solver.tolerance"):
        dempc.Scene(scene)
    scene = tiny_scene(small_packing_file)
    scene["materials"]["glass"]["K_stra"] = 2.0
    with pytest.raises(dempc.InputError, match="K_stra"):
        dempc.Scene(scene)
    with pytest.raises(dempc.InputError, match=r"x must have shape \(N, 3\)"):
        dempc.Packing.from_arrays(np.zeros((4, 2)), np.ones(4), np.eye(3))
    with pytest.raises(dempc.InputError, match=r"r\[1\] must be a finite radius > 0"):
        dempc.Packing.from_arrays(np.zeros((2, 3)), [1.0, -1.0], np.eye(3))
    with pytest.raises(dempc.InputError, match="cell"):
        dempc.Packing.from_arrays(np.zeros((2, 3)), [1.0, 1.0], np.zeros((3, 3)))
    with pytest.raises(dempc.InputError, match="names"):
        dempc.evaluate([[1.0]], names=["K_start"], packing=small_packing_file, cache=False)
    with pytest.raises(dempc.InputError, match="outputs"):
        dempc.evaluate([[2.0]], names=["K_star"], outputs=["Young"], packing=small_packing_file)
    with pytest.raises(dempc.InputError, match="nu"):
        dempc.calibrate("x", E=1e9, nu=0.7, packing=small_packing_file, cache=False)
    with pytest.raises(dempc.InputError, match="packing"):
        dempc.evaluate([[2.0]], names=["K_star"], packing=-5)
    with pytest.raises(dempc.InputError, match="inclusions"):
        dempc.homogenize(tiny_scene(small_packing_file))
    with pytest.raises(dempc.InputError, match="rule"):
        rve = tiny_scene(small_packing_file)
        rve["materials"]["alumina"] = {"E_star": 5.0e11, "K_star": 12.2, "E": 340e9, "nu": 0.24}
        rve["materials"]["glass"].update(E=78e9, nu=0.206)
        rve["inclusions"] = {"layout": "fcc", "fraction": 0.2, "material": "alumina"}
        dempc.homogenize(rve, rule="glue")
    with pytest.raises(dempc.InputError, match=str(tmp_path / "missing.json")):
        dempc.Packing.load(tmp_path / "missing.json")


def test_table_lookup_save_and_missing_phase(source_dir, tmp_path):
    path = source_dir / "data" / "calibrations" / "paper.json"
    table = dempc.Table.load(path)
    saved = json.loads(path.read_text())
    glass = table["glass"]
    assert "glass" in table and len(table) == len(saved["phases"])
    row = next(p for p in saved["phases"] if p["name"] == "glass")
    assert glass.as_dict() == row
    assert glass.C.shape == (6, 6)
    with pytest.raises(KeyError, match="glass"):  # the message lists the phases held
        table["unobtainium"]
    table.save(tmp_path / "t.json")
    assert dempc.Table.load(tmp_path / "t.json").as_dict() == table.as_dict()
    fresh = dempc.Table()
    fresh.add(glass)
    assert fresh.names == ["glass"]


def test_surrogate_predicts_vectorised_and_inverts(surrogate_file):
    s = dempc.Surrogate.load(surrogate_file)
    (K_lo, K_hi), (g_lo, g_hi) = s.domain["K_star"], s.domain["gap_ratio"]
    K = np.geomspace(K_lo, K_hi, 4).reshape(4, 1)
    gap = np.linspace(g_lo, g_hi, 3)
    p = s.predict(K, gap)
    assert set(p) == {"nu", "E_ratio", "G_ratio", "coordination", "dnu_dlnK", "dlnE_dlnK"}
    assert p["nu"].shape == (4, 3) and p["nu"].dtype == np.float64
    one = s.predict(K[2, 0], gap[1])
    assert one["nu"] == p["nu"][2, 1] and one["E_ratio"] == p["E_ratio"][2, 1]
    K0 = float(K[1, 0])
    assert s.invert(nu=float(s.predict(K0, 0.4)["nu"]), gap=0.4) == pytest.approx(K0, rel=1e-5)
    with pytest.raises(dempc.InputError, match="K_star"):
        s.predict(K_hi * 2.0, 0.4)
    with pytest.raises(dempc.InputError, match="out of reach"):
        s.invert(nu=0.49, gap=0.4)
    assert set(s.cv_errors) == {"nu", "ln_E_over_E_star", "ln_G_over_E_star", "coordination"}
    assert 0.0 < s.cv_errors["nu"]["cv_rms"] < 1e-2


def test_evaluate_shapes_and_thread_count_independence(small_packing_file, tmp_path):
    params = np.array([[1e9, 3.0], [1e9, 6.0], [2e9, 6.0]])
    lines = []
    serial = dempc.evaluate(params, names=["E_star", "K_star"], packing=small_packing_file,
                            jobs=1, cache=tmp_path / "a.sqlite", progress=lines.append)
    parallel = dempc.evaluate(params, names=["E_star", "K_star"], packing=small_packing_file,
                              jobs=3, cache=False)
    assert serial.shape == (3, 4) and serial.dtype == np.float64 and serial.flags.owndata
    assert serial.tobytes() == parallel.tobytes()
    assert lines[-1] == "evaluate: 3 of 3 done"
    # E scales with E*, nu does not depend on it; a stiffer shear spring (smaller K*) lowers nu.
    assert serial[2, 0] == pytest.approx(2.0 * serial[1, 0], rel=1e-6)
    assert serial[2, 1] == pytest.approx(serial[1, 1], abs=1e-6)
    assert serial[0, 1] < serial[1, 1]


def test_long_calls_release_the_gil(packing):
    # While one thread is inside a long call, a second thread keeps completing short calls into
    # the module. Had the first held the GIL, the second would stall for the whole call: its
    # largest pause would be ~90 % of the call (measured with a call that holds it: 0.87);
    # with the GIL released it is a few % (measured 0.03-0.05 with the machine loaded).
    span = {}

    def long_call():
        span["start"] = time.perf_counter()
        dempc.Packing.generate(3000, seed=4)
        span["end"] = time.perf_counter()

    finished = []
    worker = threading.Thread(target=long_call)
    worker.start()
    while worker.is_alive():
        dempc.Packing.from_arrays(packing.x, packing.r, packing.cell)
        finished.append(time.perf_counter())
    worker.join()
    inside = [t for t in finished if span["start"] < t < span["end"]]
    pauses = np.diff([span["start"]] + inside + [span["end"]])
    assert pauses.max() < 0.5 * (span["end"] - span["start"]), (
        "the other thread stalled %.3f s of a %.3f s call" % (
            pauses.max(), span["end"] - span["start"]))


def rss_bytes():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    pytest.skip("no /proc/self/status")


def test_no_memory_growth_over_1000_calls(packing, small_packing_file, surrogate_file):
    s = dempc.Surrogate.load(surrogate_file)
    scene = dempc.Scene(tiny_scene(small_packing_file))
    K = np.linspace(2.0, 20.0, 50)

    def calls():
        p = dempc.Packing.from_arrays(packing.x, packing.r, packing.cell)
        p.x.sum(), p.r.sum(), p.cell.sum()
        s.predict(K, 0.4)["nu"].sum()
        try:
            dempc.Packing.from_arrays(np.zeros((2, 3)), [1.0, -1.0], np.eye(3))
        except dempc.InputError:
            pass
        return scene

    for _ in range(200):  # warm up allocator pools
        calls()
    before = rss_bytes()
    for _ in range(1000):
        calls()
    grown = rss_bytes() - before
    # One leaked packing copy per call (300 spheres, 9.6 kB) would add 9.6 MB.
    assert grown < 2 * 1024 * 1024, "RSS grew by %d bytes over 1000 calls" % grown


def test_no_memory_growth_over_1000_runs(tmp_path):
    path = tmp_path / "p200.json"
    dempc.Packing.generate(200, seed=1).save(path)
    scene = dempc.Scene(tiny_scene(path))
    for _ in range(50):
        dempc.run(scene)
    before = rss_bytes()
    for _ in range(1000):
        dempc.run(scene)
    grown = rss_bytes() - before
    assert grown < 4 * 1024 * 1024, "RSS grew by %d bytes over 1000 runs" % grown


def test_gap_node_surrogate_answers_at_its_nodes_only(cli, small_packing_file, surrogate_file,
                                                      tmp_path):
    path = tmp_path / "nodes.json"
    subprocess.run([cli, "surrogate", "build", "--packing", str(small_packing_file), "--no-cache",
                    "--surrogate-K", "1", "50", "--surrogate-gap", "0.3", "0.6", "--gap-nodes", "3",
                    "--node-K-samples", "6", "--max-degree", "3", "--surrogate", str(path)],
                   check=True, capture_output=True)
    s = dempc.Surrogate.load(path)
    nodes = s.gap_nodes
    assert len(nodes) == 3 and 0.4 in nodes  # the default gap is a node
    assert s.domain["gap_ratio"] == (nodes[0], nodes[-1])
    p = s.predict([2.0, 20.0], 0.4)
    assert p["nu"][0] < p["nu"][1]  # stiffer normal springs raise nu
    assert s.invert(nu=float(p["nu"][1]), gap=0.4) == pytest.approx(20.0, rel=1e-5)
    with pytest.raises(dempc.InputError, match="not a node"):
        s.predict(2.0, 0.45)
    with pytest.raises(dempc.InputError, match="gap nodes|nodes"):
        s.invert(nu=0.2, gap=0.45)
    nu = s.cv_errors["nu"]
    assert len(nu["cv_max_abs_error_per_node"]) == 3
    assert nu["cv_max_abs_error"] == max(nu["cv_max_abs_error_per_node"])
    assert dempc.Surrogate.load(surrogate_file).gap_nodes == ()  # one polynomial
