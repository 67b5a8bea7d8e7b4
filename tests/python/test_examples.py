# The examples run (on small packings) and produce what they claim: a real plot, 50 propagated
# samples, a GrainLearning-shaped sim_data.
import json
import os
import subprocess
import sys

import numpy as np
import pytest

EXAMPLES = os.path.join(os.environ.get("DEMPC_SOURCE_DIR", ""), "examples")


def run_example(name, *args):
    completed = subprocess.run([sys.executable, os.path.join(EXAMPLES, name)] + list(args),
                               capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    return completed.stdout


def test_ga_sweep_writes_a_real_plot(tmp_path):
    pytest.importorskip("matplotlib", reason="python3-matplotlib is not installed")
    import matplotlib.image

    png = tmp_path / "ga.png"
    out = run_example("ga_sweep.py", "--particles", "1500", "--fractions", "0.0,0.2,0.4",
                      "--out", str(png), "--work", str(tmp_path / "work"),
                      "--cache", str(tmp_path / "runs.sqlite"))
    assert "wrote" in out
    image = matplotlib.image.imread(png)
    height, width = image.shape[:2]
    assert (width, height) == (1000, 400)  # figsize 10 x 4 in at 100 dpi
    rgb = image[..., :3]
    non_white = np.any(rgb < 0.95, axis=-1).mean()
    red = ((rgb[..., 0] > 0.8) & (rgb[..., 1] < 0.3) & (rgb[..., 2] < 0.3)).sum()
    assert 0.02 < non_white < 0.6, "fraction of drawn pixels %.3f" % non_white
    assert red > 50, "the DEM points (red) are drawn"
    rows = json.loads((tmp_path / "work" / "ga_sweep.json").read_text())
    # Physics: the stiff inclusions raise E, and E follows the reference bound HS- of stiff
    # inclusions. Tolerance 3 %: on 1500 spheres an inclusion holds only a few spheres and E
    # was measured 2.2 % below HS- at f = 0.2 (20k cells: within 0.5 % of the continuum, README).
    E = [row["E"] for row in rows]
    assert E[0] < E[1] < E[2]
    for row in rows[1:]:
        assert abs(row["E"] / row["hs_lower"]["E"] - 1.0) < 0.03
        assert row["E"] < row["hs_upper"]["E"]

def test_uncertainty_propagation_of_50_samples(tmp_path):
    out_file = tmp_path / "samples.json"
    out = run_example("uncertainty_propagation.py", "--particles", "1000", "--out", str(out_file),
                      "--cache", str(tmp_path / "runs.sqlite"))
    rows = json.loads(out_file.read_text())
    assert len(rows) == 50 and "50 samples" in out
    E = np.array([r["E"] for r in rows])
    E_target = np.array([r["E_target"] for r in rows])
    nu = np.array([r["nu"] for r in rows])
    nu_target = np.array([r["nu_target"] for r in rows])
    assert np.all(np.isfinite(E)) and np.all(np.isfinite(nu))
    # The input scatter comes through: E follows its target (E is proportional to E*), nu its.
    assert np.corrcoef(E, E_target)[0, 1] > 0.9
    assert np.corrcoef(nu, nu_target)[0, 1] > 0.9


def test_grainlearning_adapter_fills_sim_data(tmp_path):
    sys.path.insert(0, EXAMPLES)
    try:
        import grainlearning_adapter as adapter
    finally:
        sys.path.pop(0)
    import dempc

    packing = dempc.Packing.generate(800, seed=5)
    samples = np.array([[1e11, 4.0], [2e11, 8.0], [1.5e11, 6.0]])
    system = adapter.StandInSystem(["E_star", "K_star"], samples, ["E", "nu"])
    callback = adapter.dempc_callback(packing=packing, fixed={"gap_ratio": 0.45}, cache=False)
    callback(system, curr_iter=0)
    assert system.sim_data.shape == (3, 2, 1)
    direct = dempc.evaluate(np.column_stack([samples, np.full(3, 0.45)]),
                            names=["E_star", "K_star", "gap_ratio"], packing=packing,
                            outputs=["E", "nu"], cache=False)
    assert system.sim_data[:, :, 0].tobytes() == direct.tobytes()
    assert "GPa" in run_example("grainlearning_adapter.py", "--particles", "600",
                                "--cache", str(tmp_path / "runs.sqlite"))
