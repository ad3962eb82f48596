"""The Python package as a typed library and a pandas source (README "Python package"): the
walk's dict goes into `pandas.DataFrame` as it is, one row per CSV row, one column per CSV
column. This file is also checked by `mypy --strict` against impactless.pyi (.ci/peers).
"""

import subprocess

import numpy as np
import pandas as pd

import impactless


def test_walk_is_a_dataframe_as_it_is(binary: str) -> None:
    w = impactless.walk(steps=2, dt=0.05)
    df = pd.DataFrame(w)
    csv = subprocess.run(
        [str(binary), "walk", "--steps", "2", "--dt", "0.05"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    header = csv.splitlines()[0].split(",")
    assert list(df.columns) == header
    assert len(df) == len(csv.splitlines()) - 1
    # The same float64 values, bit for bit, and the phase names as strings.
    assert df["tau_L2"].dtype == np.float64
    assert np.array_equal(df["tau_L2"].to_numpy(), w["tau_L2"])
    assert df["phase"].iloc[0] == "SS0"
