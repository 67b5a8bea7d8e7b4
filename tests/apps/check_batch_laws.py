# ctest apps_batch_laws: a batch whose phases name their own contact laws designs each phase
# under its law, as `dempc calibrate --law` does alone; bad per-phase laws are refused by name.
# SPDX-License-Identifier: MIT
#
#   python3 check_batch_laws.py DEMPC DATA WORKDIR
import json
import os
import shutil
import sys

from cli_check import expect, run

SMALL = ["--particles", "1500", "--no-cache"]
SURROGATE = ["--samples", "48", "--max-degree", "6"]


def refused(command, text):
    err = run(command, expect_ok=False)
    expect(text in err, "refused without naming '%s': %s" % (text, err))


def calibrate_alone(dempc, work, phase):
    """`dempc calibrate` of one phase under its law (or the default), as a user runs it."""
    out = os.path.join(work, phase["name"] + "_alone.json")
    command = [dempc, "calibrate", "--name", phase["name"], "--E", str(phase["E"]), "--nu",
               str(phase["nu"]), "--out", out] + SMALL
    if "law" in phase:
        command += ["--law", phase["law"]["name"], "--law-parameters",
                    json.dumps(phase["law"].get("parameters", {}))]
    run(command)
    return json.load(open(out))["phases"][0]


def main(dempc, data, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    phases_file = os.path.join(data, "batch_law_phases.json")
    phases = json.load(open(phases_file))["phases"]
    table = os.path.join(work, "table.json")
    summary_file = os.path.join(work, "summary.json")
    run([dempc, "batch", phases_file, "--table", table, "--out", summary_file] + SMALL +
        SURROGATE)
    summary = json.load(open(summary_file))
    expect(len(summary["surrogate"]) == 2, "one surrogate per law")
    expect(len({s["law"] for s in summary["surrogate"]}) == 2, "the surrogates name their laws")
    designed = {p["name"]: p["calibration"] for p in summary["phases"]}
    tabled = {p["name"]: p for p in json.load(open(table))["phases"]}
    for phase in phases:
        got, alone = designed[phase["name"]], calibrate_alone(dempc, work, phase)
        # The same law with the same common parameters, the row in the table as designed.
        expect(got.get("law", {}).get("name") == alone.get("law", {}).get("name"),
               phase["name"] + ": law %s, calibrate --law gives %s" % (got.get("law"),
                                                                       alone.get("law")))
        strip = lambda law: {k: v for k, v in law.get("parameters", {}).items()
                             if k not in ("young", "poisson", "Kr", "Ks", "Kt", "Kb")}
        expect(strip(got.get("law", {})) == strip(alone.get("law", {})),
               phase["name"] + ": common law parameters differ from calibrate's")
        expect(tabled[phase["name"]]["local"] == got["local"], phase["name"] + ": table row")
        for row in (got, alone):
            expect(abs(row["achieved"]["nu_error"]) <= 1e-4 and
                   abs(row["achieved"]["E_error"]) <= 1e-4,
                   phase["name"] + ": misses E, nu by more than 1e-4: %s" % row["achieved"])
        # Both within 1e-4 of nu, and d nu / d ln K* is about 0.06 here: K* within 4e-3, E* by
        # E's proportionality within the same. The two laws' K* differ by 2.5 %, E* by 30 %.
        for key in ("K_star", "E_star"):
            a, b = got["local"][key], alone["local"][key]
            expect(abs(a - b) <= 4e-3 * b,
                   phase["name"] + ": %s = %r, calibrate --law gives %r" % (key, a, b))

    bad = os.path.join(work, "bad.json")

    def write_bad(law):
        doc = json.load(open(phases_file))
        doc["phases"][1]["law"] = law
        json.dump(doc, open(bad, "w"))

    write_bad({"name": "yade_cohfrict", "parameters": {"interactionDetectionFactor": 0.5}})
    refused([dempc, "batch", bad] + SMALL, "phases[1].law.parameters.interactionDetectionFactor")
    write_bad({"name": "yade_cohfrict", "parameters": {"alpha": 2}})
    refused([dempc, "batch", bad] + SMALL, "phases[1].law.parameters.alpha")
    write_bad({"name": "pfc_linearpbond"})
    refused([dempc, "batch", bad] + SMALL, "phases[1].law.name")
    write_bad({"name": "lammps_bpm_rotational", "parameters": {"rmin": 0}})
    refused([dempc, "batch", bad] + SMALL, "phases[1].law.parameters.")
    refused([dempc, "batch", phases_file, "--surrogate", os.path.join(work, "s.json")] + SMALL,
            "--surrogate names one file")
    refused([dempc, "calibrate", "--phases", phases_file] + SMALL, "phases[1].law")
    print("batch with per-phase laws: each phase as calibrate --law gives it")


if __name__ == "__main__":
    main(*sys.argv[1:4])
