#!/usr/bin/env python3
"""Builds the hostile case lists from mutations of the small files in data/.

cases.json          scene, CLI, table, phase, sweep and layout refusals (ctest `hostile`);
cases_packing.json  packing-loader refusals (coordinates, radii, spec, overlaps, empty, paths),
                    kept apart so the loader's own refusals are counted on their own.
Run after changing a family: python3 make_cases.py (writes both files next to this script).
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
HOM = ["homogenize", "scene.json", "--out", "out.json"]
RUN_GEN = ["run", "scene_generated.json", "--out", "out.json"]
SWEEP = ["sweep", "sweep.json", "--out-dir", "out_dir", "--no-plots"]
CAL = ["calibrate", "--name", "glass", "--E", "78e9", "--nu", "0.206", "--packing",
       "packing_300.json", "--no-cache", "--out", "out.json"]
CAL_TABLE = CAL + ["--table", "table.json"]
CAL_PHASES = ["calibrate", "--phases", "phases.json", "--packing", "packing_300.json",
              "--no-cache", "--table", "table.json", "--out", "out.json"]
BATCH = ["batch", "phases.json", "--packing", "packing_300.json", "--no-cache", "--table",
         "table.json", "--out", "out.json"]

cases, packing_cases = [], []


def case(name, area, argv, names, edits=(), into=None):
    (cases if into is None else into).append(
        {"name": name, "area": area, "argv": list(argv), "names": list(names),
         "edits": list(edits)})


def bad_values(area, file, argv, key, values, names=None, extra_names=()):
    """One case per value: file's key set to it; stderr must name the key's last part."""
    for tag, v in values:
        case("%s.%s.%s" % (area, key, tag), area, argv,
             [names or key.split(".")[-1]] + list(extra_names),
             [{"file": file, "set": {key: v}}])


NOT_NUMBERS = [("string", "1"), ("null", None), ("bool", True), ("array", [1]),
               ("object", {"a": 1})]

# ---- scenes ------------------------------------------------------------------------------------
S = "scene.json"
bad_values("scene", S, HOM, "format", [("wrong", "dempc-packing"), ("number", 1)])
bad_values("scene", S, HOM, "version", [("two", 2), ("zero", 0), ("string", "1"), ("float", 1.5)])
bad_values("scene", S, HOM, "units", [("mm", "mm"), ("empty", ""), ("number", 1)])
for key in ["format", "version", "units", "packing", "materials", "matrix"]:
    case("scene.missing_" + key, "scene", HOM, [key], [{"file": S, "delete": [key]}])
case("scene.unknown_key", "scene", HOM, ["colour"], [{"file": S, "set": {"colour": "red"}}])
case("scene.not_object", "scene", HOM, ["scene.json"], [{"file": S, "text": "[1, 2, 3]"}])
case("scene.empty_file", "scene", HOM, ["scene.json"], [{"file": S, "text": ""}])
case("scene.truncated", "scene", HOM, ["scene.json"], [{"file": S, "truncate": 200}])
case("scene.garbage", "scene", HOM, ["scene.json"], [{"file": S, "text": "\x00\x01binary"}])
case("scene.deep_nesting", "scene", HOM, ["scene.json"],
     [{"file": S, "text": "[" * 100000 + "]" * 100000}])
case("scene.overflow_number", "scene", HOM, ["scene.json"],
     [{"file": S, "text": open(os.path.join(HERE, "data", S)).read().replace("1.0e11", "1e400")}])
case("scene.packing.file_missing", "scene", HOM, ["nowhere.json"],
     [{"file": S, "set": {"packing.file": "nowhere.json"}}])
bad_values("scene", S, HOM, "packing.file", [("number", 5), ("null", None)])
case("scene.packing.unknown_key", "scene", HOM, ["packing.size"],
     [{"file": S, "set": {"packing.size": 3}}])
case("scene.packing.empty_object", "scene", HOM, ["particles"],
     [{"file": S, "set": {"packing": {}}}])
G = "scene_generated.json"
bad_values("generated", G, RUN_GEN, "packing.particles",
           [("zero", 0), ("negative", -1), ("billion", 1000000000), ("float", 1.5),
            ("string", "10"), ("huge", 18446744073709551615)])
bad_values("generated", G, RUN_GEN, "packing.mean_radius", [("zero", 0), ("negative", -1e-4),
                                                            ("string", "1e-4")])
bad_values("generated", G, RUN_GEN, "packing.radius_ratio", [("below_one", 0.5), ("eleven", 11)])
bad_values("generated", G, RUN_GEN, "packing.packing_fraction", [("zero", 0), ("high", 0.9),
                                                                 ("negative", -0.6)])
bad_values("generated", G, RUN_GEN, "packing.seed", [("negative", -1), ("float", 0.5)])
bad_values("generated", G, RUN_GEN, "materials.glass.E_star",
           [("tiny", 1e-300), ("zero", 0), ("negative", -1e11), ("huge", 1e300)])
bad_values("generated", G, RUN_GEN, "materials.glass.K_star",
           [("tiny", 1e-300), ("zero", 0), ("huge", 1e300)])
bad_values("scene", S, HOM, "bonding.gap_ratio", [("negative", -0.1), ("eleven", 11)] + NOT_NUMBERS)
bad_values("scene", S, HOM, "bonding.interface_rule", [("unknown", "bogus"), ("number", 3)])
bad_values("scene", S, HOM, "bonding.pore_rule", [("unknown", "bogus")])
case("scene.bonding.unknown_key", "scene", HOM, ["bonding.gap"],
     [{"file": S, "set": {"bonding.gap": 0.4}}])
for mat in ["glass", "alumina"]:
    bad_values("scene", S, HOM, "materials.%s.E_star" % mat,
               [("tiny", 1e-300), ("zero", 0), ("negative", -1), ("huge", 1e300)] + NOT_NUMBERS)
    bad_values("scene", S, HOM, "materials.%s.K_star" % mat,
               [("tiny", 1e-300), ("zero", 0), ("negative", -5), ("huge", 1e300)])
    bad_values("scene", S, HOM, "materials.%s.radius_factor" % mat,
               [("zero", 0), ("above_one", 1.5), ("negative", -1)])
    bad_values("scene", S, HOM, "materials.%s.E" % mat, [("zero", 0), ("negative", -78e9),
                                                         ("string", "78e9")])
    bad_values("scene", S, HOM, "materials.%s.nu" % mat,
               [("half", 0.5), ("minus_one", -1), ("above_half", 0.7), ("minus_two", -2),
                ("string", "0.2")])
    case("scene.materials.%s.unknown_key" % mat, "scene", HOM, ["density"],
         [{"file": S, "set": {"materials.%s.density" % mat: 2500}}])
    case("scene.materials.%s.not_object" % mat, "scene", HOM, [mat],
         [{"file": S, "set": {"materials.%s" % mat: 5}}])
case("scene.materials.empty", "scene", HOM, ["materials"], [{"file": S, "set": {"materials": {}}}])
case("scene.matrix.unknown", "scene", HOM, ["matrix"], [{"file": S, "set": {"matrix": "steel"}}])
case("scene.inclusions.material.unknown", "scene", HOM, ["inclusions.material"],
     [{"file": S, "set": {"inclusions.material": "steel"}}])
case("scene.inclusions.material.is_matrix", "scene", HOM, ["inclusions.material"],
     [{"file": S, "set": {"inclusions.material": "glass"}}])
case("scene.inclusions.material.missing", "scene", HOM, ["material"],
     [{"file": S, "delete": ["inclusions.material"]}])
case("scene.inclusions.fraction.missing", "scene", HOM, ["fraction"],
     [{"file": S, "delete": ["inclusions.fraction"]}])
bad_values("scene", S, HOM, "inclusions.layout", [("hex", "hex"), ("number", 1)])
bad_values("scene", S, HOM, "inclusions.kind", [("gas", "gas")])
bad_values("scene", S, HOM, "inclusions.fraction", [("negative", -0.1), ("beyond_fcc", 0.8),
                                                    ("one", 1.0)] + NOT_NUMBERS[:2])
case("scene.inclusions.fraction.beyond_sc", "scene", HOM, ["fraction"],
     [{"file": S, "set": {"inclusions.layout": "sc", "inclusions.fraction": 0.6}}])
case("scene.inclusions.fraction.beyond_bcc", "scene", HOM, ["fraction"],
     [{"file": S, "set": {"inclusions.layout": "bcc", "inclusions.fraction": 0.7}}])
bad_values("scene", S, HOM, "inclusions.cells", [("zero", 0), ("too_many", 65), ("float", 1.5)])
bad_values("scene", S, HOM, "inclusions.offset",
           [("out_of_cell", [2, 0, 0]), ("two_values", [0, 0]), ("string", "x"),
            ("strings", ["a", "b", "c"])])
case("scene.inclusions.unknown_key", "scene", HOM, ["inclusions.radius"],
     [{"file": S, "set": {"inclusions.radius": 1e-3}}])
R = "scene_random.json"
HOM_R = ["homogenize", R, "--out", "out.json"]
bad_values("random", R, HOM_R, "inclusions.count", [("zero", 0), ("million", 1000000),
                                                    ("negative", -3)])
bad_values("random", R, HOM_R, "inclusions.min_gap", [("negative", -0.1), ("two", 2.0)])
bad_values("random", R, HOM_R, "inclusions.seed", [("negative", -1)])
bad_values("random", R, HOM_R, "inclusions.fraction", [("above_jamming", 0.39)])
case("random.beyond_close_packing", "random", HOM_R, ["min_gap"],
     [{"file": R, "set": {"inclusions.fraction": 0.37, "inclusions.count": 3,
                          "inclusions.min_gap": 0.9}}])
case("random.jammed_many", "random", HOM_R, ["inclusions.count"],
     [{"file": R, "set": {"inclusions.fraction": 0.38, "inclusions.count": 300,
                          "inclusions.min_gap": 0.05}}])
bad_values("scene", S, HOM, "solver.type", [("magic", "magic"), ("number", 1)])
bad_values("scene", S, HOM, "solver.tolerance", [("zero", 0), ("half", 0.5), ("two", 2),
                                                 ("negative", -1e-5), ("string", "1e-5")])
bad_values("scene", S, HOM, "solver.max_iterations", [("zero", 0), ("float", 1.5),
                                                      ("huge", 1e12)])
bad_values("scene", S, HOM, "solver.load_cases", [("some", "some")])
case("scene.solver.unknown_key", "scene", HOM, ["solver.speed"],
     [{"file": S, "set": {"solver.speed": "fast"}}])
EXPL = ["run", G, "--out", "out.json"]
for key, values in [("strain", [("zero", 0), ("big", 1.0)]),
                    ("local_damping", [("one", 1.0), ("negative", -0.1)]),
                    ("time_step_policy", [("unknown", "maybe")]),
                    ("settle_window", [("one", 1)]), ("max_steps", [("zero", 0)]),
                    ("ramp_steps", [("zero", 0)]), ("servo_gain", [("zero", 0)]),
                    ("contacts", [("number", 5)])]:
    for tag, v in values:
        case("explicit.solver.%s.%s" % (key, tag), "scene", EXPL, [key],
             [{"file": G, "set": {"solver": {"type": "explicit", key: v}}}])
case("scene.reference.file_missing", "scene", HOM, ["nowhere.json"],
     [{"file": S, "set": {"reference": {"file": "nowhere.json", "case": "ga_50"}}}])
case("scene.reference.case_missing", "scene", HOM, ["case"],
     [{"file": S, "set": {"reference": {"file": "paper.json"}}}])

# ---- sweeps ------------------------------------------------------------------------------------
W = "sweep.json"
bad_values("sweep", W, SWEEP, "format", [("wrong", "dempc-scene")])
bad_values("sweep", W, SWEEP, "version", [("two", 2)])
bad_values("sweep", W, SWEEP, "free_boundary", [("string", "yes")])
bad_values("sweep", W, SWEEP, "series", [("empty", []), ("object", {}), ("number", 1)])
bad_values("sweep", W, SWEEP, "series.0.fractions",
           [("negative", [-0.1]), ("beyond_fcc", [0.0, 0.9]), ("string", "0.1"),
            ("strings", ["a"])], names="fraction")
case("sweep.series.scene_missing", "sweep", SWEEP, ["nowhere.json"],
     [{"file": W, "set": {"series.0.scene": "nowhere.json"}}])
case("sweep.series.name_missing", "sweep", SWEEP, ["name"],
     [{"file": W, "delete": ["series.0.name"]}])
case("sweep.series.unknown_key", "sweep", SWEEP, ["colour"],
     [{"file": W, "set": {"series.0.colour": "red"}}])
case("sweep.unknown_key", "sweep", SWEEP, ["colour"], [{"file": W, "set": {"colour": "red"}}])
case("sweep.reference_missing", "sweep", SWEEP, ["nowhere.json"],
     [{"file": W, "set": {"reference": "nowhere.json"}}])
case("sweep.reference_garbage", "sweep", SWEEP, ["paper.json"],
     [{"file": "paper.json", "text": "{ not json"}])
case("sweep.continuum_missing", "sweep", SWEEP, ["nowhere.json"],
     [{"file": W, "set": {"continuum": "nowhere.json"}}])
case("sweep.continuum_garbage", "sweep", SWEEP, ["bad_continuum.json"],
     [{"file": W, "set": {"continuum": "bad_continuum.json"}},
      {"file": "bad_continuum.json", "text": "[]"}])
for tag, key, v in [("E_star", "materials.glass.E_star", -1), ("nu", "materials.alumina.nu", 0.5),
                    ("layout", "inclusions.layout", "hex"), ("units", "units", "cgs")]:
    case("sweep.scene_bad_%s" % tag, "sweep", SWEEP, [key.split(".")[-1]],
         [{"file": S, "set": {key: v}}])
# The second series is the bad one: nothing of the first may be written.
second = {"name": "gb", "scene": "scene_b.json", "fractions": [0.0]}
for tag, key, v in [("E_star", "materials.glass.E_star", 0), ("fraction", "inclusions.fraction", 2.0),
                    ("packing", "packing.file", "nowhere.json")]:
    case("sweep.second_series_%s" % tag, "sweep", SWEEP,
         [v if isinstance(v, str) else key.split(".")[-1]],
         [{"file": W, "set": {"series.1": second}} if False else
          {"file": W, "set": {"series": [json.load(open(os.path.join(HERE, "data", W)))["series"][0],
                                         second]}},
          {"file": "scene_b.json", "text": open(os.path.join(HERE, "data", S)).read()},
          {"file": "scene_b.json", "set": {key: v}}])
case("sweep.second_fraction_bad", "sweep", SWEEP, ["fraction"],
     [{"file": W, "set": {"series.0.fractions": [0.0, 0.2, 0.76]}}])
case("sweep.out_dir_is_file", "sweep", ["sweep", W, "--out-dir", "paper.json", "--no-plots"],
     ["paper.json"])
case("sweep.realisations_zero", "sweep", SWEEP + ["--realisations", "0"], ["--realisations"])
case("sweep.interface_rule_bad", "sweep", SWEEP + ["--interface-rule", "bogus"],
     ["--interface-rule"])

# ---- phases files (calibrate and batch) ---------------------------------------------------------
P = "phases.json"
for cmd, argv in [("calibrate", CAL_PHASES), ("batch", BATCH)]:
    area = "phases"
    for key, values in [("format", [("wrong", "dempc-scene")]), ("version", [("two", 2)]),
                        ("units", [("mm", "mm")]),
                        ("phases", [("empty", []), ("object", {})]),
                        ("phases.0.E", [("zero", 0), ("negative", -1), ("string", "78e9")]),
                        ("phases.0.nu", [("half", 0.5), ("minus_one", -1), ("big", 0.7)]),
                        ("phases.1.gap_ratio", [("negative", -1), ("eleven", 11)]),
                        ("phases.0.name", [("empty", ""), ("number", 3)])]:
        for tag, v in values:
            case("%s.%s.%s.%s" % (area, cmd, key, tag), area, argv, [key.split(".")[-1]],
                 [{"file": P, "set": {key: v}}])
    case("phases.%s.coordination_zero" % cmd, area, argv, ["coordination"],
         [{"file": P, "set": {"phases.0.coordination": 0}}])
    case("phases.%s.unknown_key" % cmd, area, argv, ["colour"],
         [{"file": P, "set": {"phases.0.colour": "red"}}])
    case("phases.%s.duplicate_name" % cmd, area, argv, ["mullite|duplicate|glass"],
         [{"file": P, "set": {"phases.1.name": "glass"}}])
    case("phases.%s.truncated" % cmd, area, argv, ["phases.json"], [{"file": P, "truncate": 60}])

# ---- calibration tables ------------------------------------------------------------------------
T = "table.json"
table_mutations = [
    ("targets_nu_half", {"phases.0.targets.nu": 0.5}, "nu"),
    ("targets_nu_minus_one", {"phases.0.targets.nu": -1}, "nu"),
    ("targets_E_zero", {"phases.0.targets.E": 0}, "E"),
    ("E_star_tiny", {"phases.0.local.E_star": 1e-300}, "E_star"),
    ("E_star_negative", {"phases.0.local.E_star": -1}, "E_star"),
    ("K_star_zero", {"phases.0.local.K_star": 0}, "K_star"),
    ("solver_tolerance_two", {"phases.0.solver.tolerance": 2}, "tolerance"),
    ("format_wrong", {"format": "dempc-scene"}, "format"),
    ("version_99", {"version": 99}, "version"),
    ("phases_not_array", {"phases": 5}, "phases"),
    ("unknown_key", {"colour": "red"}, "colour"),
]
for tag, sets, key in table_mutations:
    edits = [{"file": T, "set": sets}]
    case("table.calibrate.%s" % tag, "table", CAL_TABLE, ["table.json", key + "|checksum"], edits)
    case("table.batch.%s" % tag, "table", BATCH, ["table.json", key + "|checksum"], edits)
    case("table.scene.%s" % tag, "table", ["run", "scene_calibrated.json", "--out", "out.json"],
         ["table.json", key + "|checksum"], edits)
for tag, edit in [("truncated", {"file": T, "truncate": 500}),
                  ("not_json", {"file": T, "text": "not json at all"}),
                  ("empty", {"file": T, "text": ""})]:
    case("table.calibrate.%s" % tag, "table", CAL_TABLE, ["table.json"], [edit])
    case("table.batch.%s" % tag, "table", BATCH, ["table.json"], [edit])
    case("table.show.%s" % tag, "table", ["table", "show", T], ["table.json"], [edit])
case("table.calibrate.is_folder", "table", CAL + ["--table", "a_folder"], ["a_folder"],
     [{"file": "a_folder", "mkdir": True}])
case("table.scene.phase_missing", "table", ["run", "scene_calibrated.json", "--out", "out.json"],
     ["zirconia"], [{"file": "scene_calibrated.json", "set": {"materials.glass.phase": "zirconia"}}])

# ---- command lines -----------------------------------------------------------------------------
for word, near in [("homogenise", "homogenize"), ("calibrat", "calibrate"), ("swep", "sweep"),
                   ("runn", "run"), ("tabel", "table")]:
    case("cli.misspelt." + word, "cli", [word, "scene.json"], [word, near])
case("cli.no_subcommand", "cli", [], ["subcommand"])
case("cli.unknown_option", "cli", HOM + ["--bogus"], ["--bogus"])
for tag, v in [("two", "2"), ("zero", "0"), ("negative", "-1e-5"), ("word", "abc"),
               ("half", "0.5")]:
    case("cli.calibrate.solver_tolerance." + tag, "cli", CAL + ["--solver-tolerance", v],
         ["--solver-tolerance"])
    case("cli.batch.solver_tolerance." + tag, "cli", BATCH + ["--solver-tolerance", v],
         ["--solver-tolerance"])
for opt, values in [("--E", ["-1", "0", "abc"]), ("--nu", ["0.5", "-1", "2"]),
                    ("--gap", ["-1", "11"]), ("--coordination", ["0", "-3"]),
                    ("--modulus-ratio", ["0", "-1"])]:
    for v in values:
        argv = [a for a in CAL]
        if opt in argv:
            argv[argv.index(opt) + 1] = v
        else:
            argv += [opt, v]
        if opt in ("--coordination", "--modulus-ratio") and opt == "--modulus-ratio":
            argv += ["--free-gap"]
        case("cli.calibrate.%s.%s" % (opt.strip("-"), v), "cli", argv, [opt])
gen = ["calibrate", "--name", "glass", "--E", "78e9", "--nu", "0.206", "--no-cache",
       "--out", "out.json"]
for v in ["0", "-5", "1000000000", "100000001", "abc"]:
    case("cli.calibrate.particles." + v, "cli", gen + ["--particles", v], ["--particles"])
case("cli.calibrate.particles_memory", "cli", gen + ["--particles", "90000000"],
     ["--particles", "GB"])
case("cli.calibrate.no_target", "cli", ["calibrate", "--name", "glass", "--no-cache"], ["--E"])
case("cli.calibrate.phases_and_name", "cli", CAL_PHASES + ["--name", "x"], ["--phases"])
case("cli.calibrate.out_is_folder", "cli", CAL[:-2] + ["--out", "a_folder"], ["a_folder"],
     [{"file": "a_folder", "mkdir": True}])
case("cli.calibrate.out_in_missing_parent_file", "cli", CAL[:-2] + ["--out", "paper.json/x.json"],
     ["paper.json"])
case("cli.batch.out_is_folder", "cli", BATCH[:-2] + ["--out", "a_folder"], ["a_folder"],
     [{"file": "a_folder", "mkdir": True}])
case("cli.batch.max_dem_runs_zero", "cli", BATCH + ["--max-dem-runs", "0"], ["--max-dem-runs"])
case("cli.batch.gap_negative", "cli", BATCH + ["--gap", "-1"], ["--gap"])
case("cli.homogenize.missing_file", "cli", ["homogenize", "nowhere.json"], ["nowhere.json"])
case("cli.homogenize.folder", "cli", ["homogenize", "a_folder"], ["a_folder"],
     [{"file": "a_folder", "mkdir": True}])
case("cli.homogenize.realisations_zero", "cli", HOM + ["--realisations", "0"], ["--realisations"])
case("cli.homogenize.pore_rule_bad", "cli", HOM + ["--pore-rule", "bogus"], ["--pore-rule"])
case("cli.run.missing_file", "cli", ["run", "nowhere.json"], ["nowhere.json"])
case("cli.continuum.resolution_one", "cli", ["continuum", S, "--resolution", "1"],
     ["--resolution"])
case("cli.continuum.resolution_huge", "cli", ["continuum", S, "--resolution", "5000"],
     ["--resolution"])
case("cli.table.show_missing", "cli", ["table", "show", "nowhere.json"], ["nowhere.json"])
case("cli.surrogate.show_missing", "cli", ["surrogate", "show", "nowhere.json"], ["nowhere.json"])

# ---- packing files (hardened on the loading branch) --------------------------------------------
K = "packing_300.json"
with open(os.path.join(HERE, "data", K)) as f:
    packing = json.load(f)
edge = packing["cell"]["edges"][0][0]
x0 = packing["spheres"]["x"][0]
# Already refused on every branch: the format keys.
for key, v in [("format", "dempc-scene"), ("version", 7), ("units", "mm")]:
    case("packing.%s_wrong" % key, "packing", HOM, [key], [{"file": K, "set": {key: v}}])
case("packing.truncated", "packing", HOM, ["packing_300.json"], [{"file": K, "truncate": 1000}])
case("packing.not_json", "packing", HOM, ["packing_300.json"], [{"file": K, "text": "]["}])
case("packing.missing_spheres", "packing", HOM, ["spheres"], [{"file": K, "delete": ["spheres"]}])
case("packing.radius_negative", "packing", HOM, ["radius"],
     [{"file": K, "set": {"spheres.radius.0": -1e-4}}])
case("packing.cell_degenerate", "packing", HOM, ["cell|edges"],
     [{"file": K, "set": {"cell.edges": [[edge, 0, 0], [edge, 0, 0], [0, 0, edge]]}}])
# The loading branch's checks: bad coordinates, huge radii, spec disagreeing with the data,
# overlaps, empty packings, coincident centres and paths that are not files.
P2 = packing_cases
case("packing.centre_far_away", "packing", HOM, ["x"],
     [{"file": K, "set": {"spheres.x.0": [1e300, 0, 0]}}], into=P2)
case("packing.centre_outside_band", "packing", HOM, ["x"],
     [{"file": K, "set": {"spheres.x.0": [10 * edge, 0, 0]}}], into=P2)
case("packing.radius_twice_edge", "packing", HOM, ["radius"],
     [{"file": K, "set": {"spheres.radius.0": 2 * edge}}], into=P2)
case("packing.radius_tiny", "packing", HOM, ["radius"],
     [{"file": K, "set": {"spheres.radius.0": 1e-300}}], into=P2)
case("packing.spec_particles_billion", "packing", HOM, ["particles"],
     [{"file": K, "set": {"spec.particles": 1000000000}}], into=P2)
case("packing.spec_particles_mismatch", "packing", HOM, ["particles"],
     [{"file": K, "set": {"spec.particles": 299}}], into=P2)
case("packing.overlap", "packing", HOM, ["overlap"],
     [{"file": K, "set": {"spheres.x.1": [x0[0] + 1e-6, x0[1], x0[2]]}}], into=P2)
case("packing.coincident_centres", "packing", HOM, ["packing_300.json", "0"],
     [{"file": K, "set": {"spheres.x.1": x0}}], into=P2)
case("packing.zero_spheres", "packing", HOM, ["spheres"],
     [{"file": K, "set": {"spheres": {"x": [], "radius": []}, "spec.particles": 0}}], into=P2)
case("packing.zero_spheres_spec_kept", "packing", HOM, ["spheres"],
     [{"file": K, "set": {"spheres": {"x": [], "radius": []}}}], into=P2)
case("packing.path_is_folder", "packing", HOM, ["packing_300.json"],
     [{"file": K, "mkdir": True}], into=P2)
case("packing.path_empty", "packing", HOM, ["packing.file"],
     [{"file": S, "set": {"packing.file": ""}}], into=P2)
case("packing.calibrate_path_is_folder", "packing",
     ["calibrate", "--name", "glass", "--E", "78e9", "--nu", "0.206", "--packing", "a_folder",
      "--no-cache"], ["a_folder"], [{"file": "a_folder", "mkdir": True}], into=P2)
case("packing.sizes_disagree", "packing", HOM, ["radius|x"],
     [{"file": K, "set": {"spheres.radius": packing["spheres"]["radius"][:-1]}}], into=P2)
case("pack.particles_billion", "packing",
     ["pack", "--particles", "1000000000", "--out", "out.json"], ["--particles"], into=P2)
case("pack.particles_three", "packing", ["pack", "--particles", "3", "--out", "out.json"],
     ["particles = 3"], into=P2)
case("packing.radius_zero", "packing", HOM, ["radius"],
     [{"file": K, "set": {"spheres.radius.0": 0}}], into=P2)
case("packing.centre_nan_string", "packing", HOM, ["x"],
     [{"file": K, "set": {"spheres.x.0": ["nan", 0, 0]}}], into=P2)

# ---- contact laws (scene "law", calibrate --law / --law-parameters) ------------------------------
YADE = {"name": "yade_cohfrict", "interactionDetectionFactor": 1.2}
case("law.scene.unknown_name", "law", HOM, ["law.name", "yade_cohfrict"],
     [{"file": S, "set": {"law": {"name": "pfc_linearpbond"}}}])
case("law.scene.with_inclusions", "law", HOM, ["inclusions", "flat_joint"],
     [{"file": S, "set": {"law": YADE}}])
case("law.scene.unknown_key", "law", HOM, ["law.alpha_kr"],
     [{"file": S, "set": {"law": dict(YADE, alpha_kr=2)}}])
case("law.scene.factor_below_one", "law", HOM, ["interactionDetectionFactor"],
     [{"file": S, "set": {"law": dict(YADE, interactionDetectionFactor=0.5)}}])
case("law.scene.ratcheting_true_explicit", "law", HOM, ["avoidGranularRatcheting", "static"],
     [{"file": S, "set": {"law": dict(YADE, avoidGranularRatcheting=True),
                          "materials": {"glass": {"young": 7.8e10, "poisson": 0.3}},
                          "solver": {"type": "explicit"}},
       "delete": ["inclusions", "bonding"]}])
case("law.scene.not_object", "law", HOM, ["law"], [{"file": S, "set": {"law": [1]}}])
case("law.calibrate.unknown", "law", CAL + ["--law", "pfc"], ["--law"])
case("law.calibrate.alpha_negative", "law",
     CAL + ["--law", "yade_cohfrict", "--law-parameters", '{"alphaKr": -1}'], ["alphaKr"])
case("law.calibrate.parameters_not_json", "law",
     CAL + ["--law", "yade_cohfrict", "--law-parameters", "{alphaKr"], ["--law-parameters"])
case("law.calibrate.name_in_parameters", "law",
     CAL + ["--law", "yade_cohfrict", "--law-parameters", '{"name": "flat_joint"}'],
     ["--law-parameters"])
case("law.calibrate.lammps_rmax_missing", "law",
     CAL + ["--law", "lammps_bpm_rotational", "--law-parameters",
            '{"rmin": 0, "Kb_per_Kr": 1e-9, "Kt_per_Ks": 1e-9}'], ["rmax"])
case("law.calibrate.lammps_rmax_below_rmin", "law",
     CAL + ["--law", "lammps_bpm_rotational", "--law-parameters",
            '{"rmin": 3e-4, "rmax": 2e-4, "Kb_per_Kr": 1e-9, "Kt_per_Ks": 1e-9}'], ["rmax"])
case("law.calibrate.free_gap", "law",
     CAL + ["--law", "yade_cohfrict", "--law-parameters", '{"interactionDetectionFactor": 1.2}',
            "--free-gap"], ["flat_joint"])
case("law.batch.lammps_without_parameters", "law", BATCH + ["--law", "lammps_bpm_rotational"],
     ["Kb_per_Kr"])
case("law.surrogate.unknown", "law",
     ["surrogate", "build", "--packing", "packing_300.json", "--no-cache", "--law", "yade"],
     ["--law"])

# ---- foreign packing files (pack convert, scenes naming them): line and column named ---------------
CONVERT = ["pack", "convert", "in.txt", "--out", "out.json"]
YADE_TEXT = "##PERIODIC:: 1 1 1\n0.2 0.2 0.2 0.1\n"
LAMMPS = ("t\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n"
          "Atoms # sphere\n\n1 1 0.2 1 0.2 0.2 0.2\n")
PFC = "# domain extent 0 1 0 1 0 1\nid,x,y,z,radius\n1,0.2,0.2,0.2,0.1\n"
for tag, text, names in [
        ("yade_nan", YADE_TEXT + "0.5 nan 0.5 0.1\n", ["line 3", "column 2 (y)"]),
        ("yade_zero_radius", YADE_TEXT + "0.5 0.5 0.5 0\n", ["line 3", "column 4 (r)"]),
        ("yade_missing_column", YADE_TEXT + "0.5 0.5 0.5\n", ["line 3", "column 4 (r) is missing"]),
        ("yade_outside_cell", YADE_TEXT + "0.5 1.5 0.5 0.1\n", ["line 3", "column 2 (y)", "outside"]),
        ("lammps_count", LAMMPS, ["line 12", "states 2 atoms"]),
        ("lammps_extra_column", LAMMPS + "2 1 0.2 1 0.6 0.6 0.6 0 0 0 1\n",
         ["line 13", "column 11 is extra"]),
        ("lammps_duplicate_id", LAMMPS + "1 1 0.2 1 0.6 0.6 0.6\n", ["line 13", "column 1 (id)"]),
        ("lammps_negative_diameter", LAMMPS + "2 1 -0.2 1 0.6 0.6 0.6\n",
         ["line 13", "column 3 (diameter)"]),
        ("pfc_missing_radius", PFC + "2,0.6,0.6,0.6\n", ["line 4", "column 5 (radius)"]),
        ("pfc_outside_domain", PFC + "2,0.6,0.6,1.6,0.1\n", ["line 4", "column 4 (z)"]),
        ("csv_no_cell", "x,y,z,r\n0.5,0.5,0.5,0.1\n", ["states no periodic cell", "--cell"]),
        ("csv_overlap", "# cell: 1 0 0 0 1 0 0 0 1\n0.5,0.5,0.5,0.1\n0.55,0.5,0.5,0.1\n",
         ["lines 2 and 3", "overlap"]),
        ("unrecognised", "hello\n", ["cannot be told", "--from"])]:
    case("convert." + tag, "packing", CONVERT, names, [{"file": "in.txt", "text": text}],
         into=packing_cases)
case("convert.bad_from", "packing", CONVERT + ["--from", "gro"], ["--from"],
     [{"file": "in.txt", "text": YADE_TEXT}], into=packing_cases)
case("convert.cell_count", "packing", CONVERT + ["--cell", "1", "1", "1", "1"], ["--cell"],
     [{"file": "in.txt", "text": "0.5,0.5,0.5,0.1\n"}], into=packing_cases)
case("scene.foreign_packing_outside_cell", "packing", HOM, ["in.txt", "line 3"],
     [{"file": "in.txt", "text": YADE_TEXT + "1.5 0.5 0.5 0.1\n"},
      {"file": S, "set": {"packing.file": "in.txt"}}], into=packing_cases)
case("scene.packing_format_unknown", "packing", HOM, ["packing.format"],
     [{"file": S, "set": {"packing.format": "gro"}}], into=packing_cases)
case("scene.packing_scale_negative", "packing", HOM, ["packing.scale"],
     [{"file": S, "set": {"packing.scale": -1}}], into=packing_cases)

for name, items in [("cases.json", cases), ("cases_packing.json", packing_cases)]:
    with open(os.path.join(HERE, name), "w") as f:
        json.dump({"format": "dempc-hostile-cases", "version": 1, "cases": items}, f, indent=1)
    print("%s: %d cases" % (name, len(items)))
