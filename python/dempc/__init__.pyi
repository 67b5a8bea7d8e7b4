# Type stub of the dempc package (SI units: Pa, m; arrays float64, C-contiguous).
from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Path = Union[str, PathLike]
Progress = Optional[Callable[[str], Any]]
PackingArg = Union["Packing", Path, int, None]
CacheArg = Union[bool, Path, None]

class InputError(ValueError):
    """Bad input: the message names the field, the value and the allowed range."""

class NumericalError(ArithmeticError):
    """A state dempc cannot compute with (network not spanning, solver not converging)."""

class Packing:
    """A periodic cell and its spheres. x, r: read-only views (no copy); cell: a copy."""
    @staticmethod
    def generate(n: int, seed: int = 1, mean_radius: float = 1e-4, radius_ratio: float = 1.66,
                 packing_fraction: float = 0.62, progress: Progress = None) -> "Packing": ...
    @staticmethod
    def load(path: Path) -> "Packing": ...
    @staticmethod
    def from_arrays(x: npt.ArrayLike, r: npt.ArrayLike, cell: npt.ArrayLike) -> "Packing": ...
    def save(self, path: Path, format: str = "json") -> None: ...
    @property
    def x(self) -> npt.NDArray[np.float64]:
        """(N, 3) centres [m], read-only view."""
    @property
    def r(self) -> npt.NDArray[np.float64]:
        """(N,) radii [m], read-only view."""
    @property
    def cell(self) -> npt.NDArray[np.float64]:
        """(3, 3) edge matrix [m], column d = edge d; a copy."""
    @property
    def spec(self) -> Dict[str, Any]: ...
    @property
    def content_hash(self) -> str: ...
    def __len__(self) -> int: ...

class Scene:
    """A scene from a "dempc-scene" file or dict; calibrated materials resolved."""
    def __init__(self, source: Union[Path, Dict[str, Any]], base_dir: Optional[Path] = None,
                 progress: Progress = None) -> None: ...
    @property
    def source(self) -> str: ...
    @property
    def matrix(self) -> str: ...
    @property
    def materials(self) -> Dict[str, Dict[str, float]]:
        """E_star [Pa], K_star [-], radius_factor [-] per material."""
    @property
    def gap_ratio(self) -> float:
        """Bonding gap / MEAN sphere radius [-]."""
    @property
    def is_rve(self) -> bool: ...

class Result:
    """run()/homogenize() result: the command's JSON report plus NumPy accessors."""
    report: Dict[str, Any]
    def __init__(self, report: Dict[str, Any]) -> None: ...
    @property
    def C(self) -> Optional[npt.NDArray[np.float64]]:
        """(6, 6) stiffness [Pa], Voigt 11 22 33 23 13 12, engineering shear; a copy."""
    @property
    def C_normal(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def E(self) -> float:
        """Lab-test mean Young's modulus [Pa]."""
    @property
    def nu(self) -> float:
        """Lab-test mean Poisson ratio [-]."""
    @property
    def G(self) -> float:
        """Lab-test mean shear modulus [Pa]."""
    @property
    def tension_E(self) -> npt.NDArray[np.float64]: ...
    @property
    def tension_nu(self) -> npt.NDArray[np.float64]: ...
    @property
    def shear_G(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def network(self) -> Dict[str, Any]: ...
    @property
    def timings(self) -> Dict[str, float]:
        """Wall times [s]."""
    @property
    def solver(self) -> Dict[str, Any]: ...

def run(scene: Union[Scene, Path, Dict[str, Any]], progress: Progress = None) -> Result: ...
def homogenize(scene: Union[Scene, Path, Dict[str, Any]], fraction: Optional[float] = None,
               rule: Optional[str] = None, realisations: int = 1, free_boundary: bool = False,
               progress: Progress = None) -> Result: ...

class Phase:
    """A calibrated phase (table row). E, G [Pa]; nu, K_star, gap_ratio [-]; E_star [Pa]."""
    name: str
    E_target: float
    nu_target: float
    E_star: float
    K_star: float
    radius_factor: float
    gap_ratio: float
    E: float
    nu: float
    G: float
    E_error: float
    nu_error: float
    coordination: float
    is_converged: bool
    gap_mode: str
    evaluations: int
    @property
    def C(self) -> npt.NDArray[np.float64]: ...
    def as_dict(self) -> Dict[str, Any]: ...

class Table:
    """A calibration table ("dempc-calibration" JSON)."""
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: Path) -> "Table": ...
    def save(self, path: Path) -> None: ...
    def __getitem__(self, name: str) -> Phase: ...
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    @property
    def names(self) -> List[str]: ...
    def add(self, phase: Phase) -> None: ...
    def as_dict(self) -> Dict[str, Any]: ...

def calibrate(name: str, E: float, nu: float, packing: PackingArg = None,
              gap: Optional[float] = None, table: Optional[Path] = None, seed: int = 1,
              coordination: Optional[float] = None, free_gap: bool = False,
              modulus_ratio: float = 0.0, keep_gap: bool = False, cache: CacheArg = True,
              solver_tolerance: float = 1e-5, progress: Progress = None) -> Phase:
    """Local (E* [Pa], K*, gap) for apparent E [Pa] and nu [-], as `dempc calibrate`."""

class Surrogate:
    """(K*, gap) -> (nu, E/E*, G/E*, Z) surrogate of one packing."""
    @staticmethod
    def load(path: Path) -> "Surrogate": ...
    def predict(self, K: npt.ArrayLike, gap: npt.ArrayLike) -> Dict[str, npt.NDArray[np.float64]]:
        """nu, E_ratio, G_ratio, coordination, dnu_dlnK, dlnE_dlnK, broadcast shape."""
    def invert(self, *, nu: float, gap: float) -> float:
        """K* [-] giving nu at gap."""
    @property
    def domain(self) -> Dict[str, Tuple[float, float]]: ...
    @property
    def gap_nodes(self) -> Tuple[float, ...]: ...
    @property
    def cv_errors(self) -> Dict[str, Dict[str, Any]]: ...
    @property
    def packing_identity(self) -> str: ...
    @property
    def solver_tolerance(self) -> float: ...
    @property
    def radius_factor(self) -> float: ...

def evaluate(params: npt.ArrayLike, names: Sequence[str], packing: PackingArg = None,
             outputs: Sequence[str] = ("E", "nu", "G", "coordination"),
             load_cases: str = "all", jobs: Optional[int] = None, seed: int = 1,
             cache: CacheArg = True, solver_tolerance: float = 1e-5,
             progress: Progress = None) -> npt.NDArray[np.float64]:
    """(m, len(outputs)) DEM outputs of the (m, k) params named by names, in parallel."""
