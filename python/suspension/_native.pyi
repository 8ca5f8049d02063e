"""Type stubs of the native module (PyO3): see the functions' docstrings."""

from typing import Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

OUTPUT_NAMES: list[str]
SWEEP_COLUMNS: list[str]

_Schedule = Tuple[npt.ArrayLike, npt.ArrayLike]

class Controller:
    def __init__(
        self,
        law: str,
        *,
        c_sky: Optional[float] = None,
        c_gnd: Optional[float] = None,
        gain: Optional[float] = None,
        alpha: Optional[float] = None,
        c1_min: Optional[float] = None,
        c1_max: Optional[float] = None,
        rate_limit: Optional[float] = None,
    ) -> None: ...
    def update(
        self, dt: float, z_dot: float, y_dot: float, damper_velocity: float, z_ddot: float
    ) -> float: ...
    def reset(self) -> None: ...
    @property
    def last(self) -> Optional[float]: ...
    @property
    def bounds(self) -> Tuple[float, float]: ...
    @property
    def rate_limit(self) -> Optional[float]: ...
    @property
    def law(self) -> str: ...

def simulate(
    time: npt.ArrayLike,
    x: npt.ArrayLike,
    c1: Optional[Union[float, _Schedule]] = None,
    dt: Optional[float] = None,
    t_end: Optional[float] = None,
    model: str = "cs",
    openings: Optional[int] = None,
    controller: Optional[Controller] = None,
    params: Optional[dict[str, float]] = None,
) -> dict[str, npt.NDArray[np.float64]]: ...
def response(
    freqs: npt.ArrayLike,
    c1: Optional[float] = None,
    model: str = "cs",
    openings: Optional[int] = None,
) -> dict[str, npt.NDArray[np.complex128] | npt.NDArray[np.float64]]: ...
def sweep_json(cases: str, first: int = 0) -> list[dict[str, object]]: ...
def check_cases_json(cases: str) -> str: ...
