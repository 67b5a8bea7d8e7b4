"""dempc from Python: DEM periodic-cell homogenization and calibration of bonded-particle models.

A thin layer over dempc's C++ libraries: every call runs the code path of the matching command
(`dempc run`, `dempc homogenize`, `dempc calibrate`, `dempc table`, `dempc surrogate`) and gives
the same values, bit for bit. Units are SI throughout (Pa, m); arrays are float64 and
C-contiguous. Packing.x and Packing.r are read-only views of the packing's memory; every other
array is a new copy owned by the caller.

The five most used calls::

    import dempc
    r = dempc.run("data/scenes/glass_20k.json")          # r.C (6x6, Pa), r.E, r.nu, r.G
    rve = dempc.homogenize("data/scenes/ga_50.json", fraction=0.3)
    glass = dempc.calibrate("glass", E=78e9, nu=0.206, packing=2000)   # a Phase record
    s = dempc.Surrogate.load("data/calibrations/surrogates/c974f6ae04547e3a.json")
    out = dempc.evaluate(params, names=["E_star", "K_star"], packing=2000)   # (m, 4)

Long calls take progress=callable, which receives one line (str) at a time. Errors:
InputError (a ValueError) for bad input, NumericalError (an ArithmeticError) for a state that
cannot be computed, both with dempc's own messages.
"""

import os as _os

# OpenMP threads that spin at barriers slow runs many-fold on shared cores; the command line
# restarts itself with a short spin (apps/main.cpp). libgomp reads this when it loads, which is
# when _core is imported below, so the module sets the same default first.
if "OMP_WAIT_POLICY" not in _os.environ and "GOMP_SPINCOUNT" not in _os.environ:
    _os.environ["GOMP_SPINCOUNT"] = "2000"

from ._core import (  # noqa: E402
    InputError,
    NumericalError,
    Packing,
    Phase,
    Scene,
    Surrogate,
    Table,
    __version__,
    calibrate,
    evaluate,
)
from . import _core

__all__ = [
    "InputError", "NumericalError", "Packing", "Phase", "Result", "Scene", "Surrogate", "Table",
    "calibrate", "evaluate", "homogenize", "run", "__version__",
]


class Result:
    """The result of run() or homogenize(): the command's JSON report, with NumPy accessors.

    report: the dict `dempc run --out` (format "dempc-result") or `dempc homogenize --out`
    (format "dempc-rve-result") writes, key for key. Every number in it is the double the C++
    code computed (JSON numbers are written in shortest round-trip form).
    Definitions (README "Definitions every number depends on"): Voigt order 11 22 33 23 13 12,
    engineering shear strains, Love-Weber stress with tension positive; E, nu, G are lab-test
    means: E of the three uniaxial (lateral-stress-free) tests, nu of the six nu_ij =
    -eps_j/eps_i, G of C44, C55, C66.
    """

    def __init__(self, report):
        self.report = report

    @property
    def C(self):
        """Stiffness, (6, 6) float64 [Pa], a new array; None when only the normal load cases ran
        (then see C_normal)."""
        stiffness = self.report.get("stiffness", {})
        if "voigt" not in stiffness:
            return None
        return _array(stiffness["voigt"])

    @property
    def C_normal(self):
        """The normal 3x3 block of C, (3, 3) float64 [Pa], a new array."""
        stiffness = self.report.get("stiffness", {})
        if "voigt" in stiffness:
            return _array(stiffness["voigt"])[:3, :3].copy()
        if "voigt_normal_block" in stiffness:
            return _array(stiffness["voigt_normal_block"])
        return None

    @property
    def E(self):
        """Apparent Young's modulus, lab-test mean [Pa]."""
        return self.report["isotropic"]["E"]

    @property
    def nu(self):
        """Apparent Poisson ratio, lab-test mean [-]."""
        return self.report["isotropic"]["nu"]

    @property
    def G(self):
        """Apparent shear modulus, lab-test mean of C44, C55, C66 [Pa] (0 without shear cases)."""
        return self.report["isotropic"]["G"]

    @property
    def tension_E(self):
        """E_1, E_2, E_3 of uniaxial tension along each axis, (3,) float64 [Pa]."""
        return _array(self.report["tension"]["E"])

    @property
    def tension_nu(self):
        """nu[i, j] = -eps_j/eps_i in tension along i, (3, 3) float64 [-]; diagonal 0."""
        nu = _array([[0.0] * 3] * 3)
        for key, value in self.report["tension"]["nu"].items():
            nu[int(key[0]) - 1, int(key[1]) - 1] = value
        return nu

    @property
    def shear_G(self):
        """G_23, G_13, G_12 of simple shear, (3,) float64 [Pa]; None without shear cases."""
        shear = self.report.get("shear")
        if shear is None:
            return None
        return _array([shear["G23"], shear["G13"], shear["G12"]])

    @property
    def network(self):
        """Network counts: bonds, loaded_bonds, loaded_spheres, coordination_number, rattlers,
        floating_clusters, floating_spheres, spanning_components (RVEs add matrix, inclusion,
        interface and removed bonds)."""
        return self.report["network"]

    @property
    def timings(self):
        """Wall times [s]: bonding, setup, solve, packing, total (RVEs: rve_total, total)."""
        return self.report["timings"]

    @property
    def solver(self):
        """The solver's report: path, why, converged, iterations, estimated_error, ..."""
        return self.report["solver"]

    def __repr__(self):
        return "<dempc.Result %s: E = %.6g GPa, nu = %.6g>" % (
            self.report.get("format"), self.E / 1e9, self.nu)


def _array(values):
    # NumPy is imported on first use: run(...).E works in an interpreter without it.
    import numpy

    return numpy.array(values, dtype=numpy.float64)


def _as_scene(scene):
    return scene if isinstance(scene, Scene) else Scene(scene)


def run(scene, progress=None):
    """Stiffness and lab tests of one scene, as `dempc run SCENE` computes them.

    scene: a Scene, a scene file path or a scene dict. progress: optional callable receiving
    one line (str) at a time. Returns a Result: C (6x6, Pa), E [Pa], nu [-], G [Pa], tension_E,
    tension_nu, shear_G, network counts, timings, and the full report dict. The GIL is released
    while it computes. Raises InputError, NumericalError.
    """
    return Result(_core._run(_as_scene(scene), progress))


def homogenize(scene, fraction=None, rule=None, realisations=1, free_boundary=False,
               progress=None):
    """A two-phase or porous RVE (scene key "inclusions"), as `dempc homogenize SCENE` does.

    fraction: override of the inclusion fraction [-] (--fraction, in [0, 0.75]); rule: the
    interface rule for solid inclusions or the pore rule for pores (--interface-rule,
    --pore-rule); realisations: placements averaged (--realisations); free_boundary: also the
    free-boundary tension tests (--fbc). Returns a Result whose report is the command's
    --out document: C, lab tests, report["fractions"] (geometric, sphere_volume, bond_count),
    report["hashin_shtrikman"][definition]["lower"/"upper"] (E [Pa], nu, G, K) and deviations.
    """
    return Result(_core._homogenize(_as_scene(scene), fraction, rule or "", realisations,
                                    free_boundary, progress))
