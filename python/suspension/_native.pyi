"""Type stubs of the native module (PyO3): see the functions' docstrings."""

from typing import Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

OUTPUT_NAMES: list[str]
SWEEP_COLUMNS: list[str]

_Schedule = Tuple[npt.ArrayLike, npt.ArrayLike]

def simulate(
    time: npt.ArrayLike,
    x: npt.ArrayLike,
    c1: Optional[Union[float, _Schedule]] = None,
    dt: float = 1e-3,
    t_end: Optional[float] = None,
    model: str = "cs",
    openings: Optional[int] = None,
) -> dict[str, npt.NDArray[np.float64]]: ...
def response(
    freqs: npt.ArrayLike,
    c1: Optional[float] = None,
    model: str = "cs",
    openings: Optional[int] = None,
) -> dict[str, npt.NDArray[np.complex128] | npt.NDArray[np.float64]]: ...
def sweep_json(cases: str, first: int = 0) -> list[dict[str, object]]: ...
def check_cases_json(cases: str) -> str: ...
