"""Type stubs of the extension module `impactless` (src/python.rs; README "Python package").

Checked by `mypy --strict` on tests/python/example_fig4.py and tests/python/test_types.py
(.ci/peers). The dicts are those of the command line's JSON or CSV columns: `walk` gives every
CSV column as a numpy array (float64, or strings for `phase` and `standing_leg`), plus `text`
(a dict of string arrays) when `precision` is a number of bits.
"""

from os import PathLike
from collections.abc import Mapping
from typing import Any, Literal, Optional, Sequence, Union

import numpy
import numpy.typing

_Path = Union[str, "PathLike[str]"]
# A float is read as the decimal it prints as (0.05 is 1/20 exactly); a str as written.
_Decimal = Union[float, int, str]
# "f64", or a number of bits (53 ≤ bits ≤ 65536).
_Precision = Union[Literal["f64"], int, str]

def walk(
    config: Optional[_Path] = None,
    steps: Optional[int] = None,
    dt: Optional[_Decimal] = None,
    precision: Optional[_Precision] = None,
    coordinates: Literal["absolute", "joint"] = "absolute",
) -> dict[str, Any]: ...
def export(
    format: Literal["urdf", "mjcf"] = "urdf", config: Optional[_Path] = None, contact: bool = False
) -> str: ...
def drift(
    config: Optional[_Path] = None,
    steps: Optional[int] = None,
    dt: Optional[_Decimal] = None,
    precision: Union[int, str] = 256,
) -> dict[str, Any]: ...
def compare(
    file: _Path,
    config: Optional[_Path] = None,
    steps: Optional[int] = None,
    dt: Optional[_Decimal] = None,
    against: Optional[_Precision] = None,
    tol: float = 1e-9,
) -> dict[str, Any]: ...
def simulate(
    scenario: Optional[str] = None,
    feedback: bool = True,
    config: Optional[_Path] = None,
    steps: Optional[int] = None,
    dt: Optional[_Decimal] = None,
    step: Optional[_Decimal] = None,
    precision: Optional[_Precision] = None,
    seed: Optional[int] = None,
) -> dict[str, Any]: ...
def scenario(name: Optional[str] = None, config: Optional[_Path] = None) -> dict[str, Any]: ...

class Controller:
    """The feedback controller of Eqs. (10)-(13), one call per control step (spec/07 §7.7).

    q, v: joint coordinates (m, rad; m/s, rad/s) in the order of `joints`, or with
    coordinates="absolute" the paper's y, ẏ. wrench: the managed leg's ankle wrench
    [fx, fz, my] (N, N, N·m; absolute: [F_x, F_y, M]). Returns the six hinge torques, N·m.
    """

    def __init__(
        self,
        config: Optional[_Path] = None,
        feedback: bool = True,
        coordinates: Literal["joint", "absolute"] = "joint",
        steps: Optional[int] = None,
    ) -> None: ...
    @property
    def end(self) -> float: ...
    @property
    def feedback(self) -> bool: ...
    @property
    def joints(self) -> list[str]: ...
    def torque(
        self, t: float, q: Sequence[float], v: Sequence[float], wrench: Optional[Sequence[float]] = None
    ) -> "numpy.typing.NDArray[numpy.float64]": ...
    def last(self) -> Optional[dict[str, Any]]: ...
    def phase(self, t: float) -> dict[str, Any]: ...
    def nominal(self, t: float) -> dict[str, Any]: ...
    def reset(self) -> None: ...
# A sweep (README "impactless sweep"): the grid's points as config overrides, the CLI's header,
# one point's row (a dict in column order: float, bool, str or None per cell), and that row
# as the CLI's CSV line.
def sweep_grid(vary: list[str], config: Optional[_Path] = None) -> list[dict[str, str]]: ...
def sweep_header(vary: list[str], config: Optional[_Path] = None) -> str: ...
def sweep_point(
    config_overrides: Mapping[str, _Decimal],
    config: Optional[_Path] = None,
    steps: Optional[int] = None,
    dt: Optional[_Decimal] = None,
    point: int = 0,
    tau_max: Optional[float] = None,
    drift_bits: Optional[int] = None,
) -> dict[str, Union[float, bool, str, None]]: ...
def sweep_line(row: Mapping[str, Union[float, bool, str, None]]) -> str: ...
