# The module's values are the command line's on the same input, to the last bit: the same
# report documents (every key but wall times and memory), and the NumPy accessors hold the very
# doubles the command writes.
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import dempc

# Keys that measure the run itself, not its result.
VOLATILE = {"timings", "peak_memory_bytes", "wall_seconds", "date", "seconds", "seconds_computing"}


def strip(doc):
    if isinstance(doc, dict):
        return {k: strip(v) for k, v in doc.items() if k not in VOLATILE}
    if isinstance(doc, list):
        return [strip(v) for v in doc]
    return doc


def cli_json(cli, args, out):
    subprocess.run([cli] + [str(a) for a in args] + ["--out", str(out)], check=True,
                   capture_output=True, env=dict(os.environ, OMP_WAIT_POLICY="passive"))
    with open(out) as f:
        return json.load(f)


def same_bits(a, b):
    return np.asarray(a, dtype=np.float64).tobytes() == np.asarray(b, dtype=np.float64).tobytes()


SMALL_RVE = {
    "format": "dempc-scene", "version": 1, "units": "SI",
    "packing": {"particles": 1500, "seed": 1},
    "bonding": {"gap_ratio": 0.4},
    "materials": {
        "glass": {"E_star": 1.0e11, "K_star": 5.7, "E": 78.0e9, "nu": 0.206},
        "alumina": {"E_star": 5.0e11, "K_star": 12.2, "E": 340.0e9, "nu": 0.24},
    },
    "matrix": "glass",
    "inclusions": {"layout": "fcc", "fraction": 0.3, "material": "alumina"},
}


def test_run_equals_dempc_run(cli, source_dir, tmp_path):
    scene = source_dir / "data" / "scenes" / "random_2k_generated.json"
    expected = cli_json(cli, ["run", scene], tmp_path / "run.json")
    result = dempc.run(str(scene))
    assert strip(result.report) == strip(expected)
    assert same_bits(result.C, expected["stiffness"]["voigt"])
    assert result.E == expected["isotropic"]["E"] and result.nu == expected["isotropic"]["nu"]
    assert same_bits(result.tension_E, expected["tension"]["E"])
    assert result.network["bonds"] == expected["network"]["bonds"]


def test_homogenize_equals_dempc_homogenize(cli, tmp_path):
    scene = tmp_path / "small_ga.json"
    scene.write_text(json.dumps(SMALL_RVE))
    expected = cli_json(cli, ["homogenize", scene, "--fraction", "0.2", "--interface-rule",
                              "series"], tmp_path / "rve.json")
    result = dempc.homogenize(str(scene), fraction=0.2, rule="series")
    assert strip(result.report) == strip(expected)
    assert same_bits(result.C, expected["stiffness"]["voigt"])
    # A dict gives the same RVE as the file it would be written to.
    from_dict = dempc.homogenize(dict(SMALL_RVE), fraction=0.2, rule="series")
    assert same_bits(from_dict.C, result.C)


def test_calibrate_equals_dempc_calibrate_and_evaluate_reads_its_cache(cli, small_packing_file,
                                                                       tmp_path):
    cache = tmp_path / "runs.sqlite"
    summary = cli_json(cli, ["calibrate", "--name", "glass", "--E", "78e9", "--nu", "0.206",
                             "--packing", small_packing_file, "--cache", cache],
                       tmp_path / "summary.json")
    lines = []
    phase = dempc.calibrate("glass", E=78e9, nu=0.206, packing=small_packing_file, cache=False,
                            progress=lines.append)
    assert strip(phase.as_dict()) == strip(summary["phases"][0])
    assert phase.is_converged and lines, "one progress line per DEM evaluation"
    # The verification run, requested through evaluate() from the command's cache: a hit, and
    # the very values the phase record holds.
    params = np.array([[phase.E_star, phase.K_star, phase.gap_ratio]])
    out = dempc.evaluate(params, names=["E_star", "K_star", "gap_ratio"],
                         packing=small_packing_file, cache=cache, outputs=["E", "nu", "G"])
    assert same_bits(out[0], [phase.E, phase.nu, phase.G])


def test_readme_one_liner_prints_the_cli_E(cli, source_dir, tmp_path):
    # The "done when": from the repository root with one PYTHONPATH line.
    expected = cli_json(cli, ["run", source_dir / "data" / "scenes" / "glass_20k.json"],
                        tmp_path / "glass.json")
    env = dict(os.environ, PYTHONPATH=os.environ["DEMPC_PYTHONPATH"])
    printed = subprocess.run(
        [sys.executable, "-c", "import dempc; print(dempc.run('data/scenes/glass_20k.json').E)"],
        cwd=source_dir, env=env, check=True, capture_output=True, text=True).stdout
    assert float(printed) == expected["isotropic"]["E"]
