"""Type stubs of the velum module (the C++ core through pybind11)."""
from typing import Any, Callable, NamedTuple, Optional

import numpy as np

__version__: str

class InvalidInputError(ValueError): ...
class SolverError(RuntimeError): ...

class Mesh(NamedTuple):
    V: np.ndarray  # (n, 3) float64
    F: np.ndarray  # (m, 3) int32

class Design:
    @property
    def valid(self) -> bool: ...
    @property
    def reason(self) -> str: ...
    @property
    def membrane(self) -> Mesh: ...
    @property
    def target(self) -> Mesh: ...
    @property
    def patches(self) -> np.ndarray: ...
    @property
    def patterns(self) -> dict[int, dict[str, Any]]: ...
    @property
    def anchors(self) -> dict[str, Any]: ...
    @property
    def cables(self) -> list[dict[str, Any]]: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    def to_json(self) -> dict[str, Any]: ...
    def save(self, folder: str, force: bool = False) -> None: ...
    def simulate(
        self,
        *,
        material: str = "pvc",
        prestress: Optional[float] = None,
        gravity: bool = True,
        snow: float = 0.0,
        wind_pressure: float = 0.0,
        wind_direction: tuple[float, float, float] = (1.0, 0.0, 0.0),
        metres_per_unit: float = 1.0,
    ) -> "Simulation": ...

class Simulation:
    @property
    def valid(self) -> bool: ...
    @property
    def reason(self) -> str: ...
    @property
    def simulated(self) -> Mesh: ...
    @property
    def anchor_forces(self) -> np.ndarray: ...
    def to_json(self) -> dict[str, Any]: ...

def read_mesh(path: str) -> Mesh: ...
def example(name: str, resolution: Optional[int] = None) -> Mesh: ...
def example_names() -> list[str]: ...
def cross_field(
    V: np.ndarray, F: np.ndarray, *, alignment: float = 1.0, symmetry: str = "auto", rings: int = 0
) -> dict[str, Any]: ...
def layout(
    V: np.ndarray, F: np.ndarray, *, paths: Optional[int] = None, voronoi: Optional[int] = None, seeds: int = 40,
    seed: int = 1, smooth: bool = True, symmetry: str = "auto",
) -> dict[str, Any]: ...
def membrane(
    V: np.ndarray, F: np.ndarray, *, paths: int = 0, delta: float = 0.02, edges: str = "free",
    cable_tension: Optional[float] = None, prestress: float = 1.0, symmetry: str = "auto", exact: bool = False,
    seed: int = 1, threads: int = 0,
) -> dict[str, Any]: ...
def flatten(
    V: np.ndarray, F: np.ndarray, *, paths: int = 0, delta: float = 0.02, edges: str = "free",
    cable_tension: Optional[float] = None, prestress: float = 1.0, symmetry: str = "auto", exact: bool = False,
    seed: int = 1, threads: int = 0,
) -> dict[str, Any]: ...
def design(
    V: np.ndarray,
    F: np.ndarray,
    *,
    delta: float = 0.02,
    edges: str = "cable",
    symmetry: str = "auto",
    seed: int = 1,
    threads: int = 0,
    progress: Optional[Callable[[str, float, str], None]] = None,
    source: str = "python",
    units: str = "m",
    patterns: bool = True,
    simulate: bool = True,
    material: str = "pvc",
    edits: Optional[Any] = None,
) -> Design: ...
