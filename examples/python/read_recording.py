"""Read a granular recording's scalar series and long-term profiles into pandas.

Usage:
    pip install "rerun-sdk[datafusion]==0.36.3"
    granular run scenarios/couette.toml --duration 1 --set run.average_from=0.5
    python examples/python/read_recording.py recordings/couette.rrd

Uses rerun-sdk's dataframe API: `RrdReader(path).store()` loads the file
(a cut-short `.partial.rrd` too), `.stream().collect()` materialises the
chunks and `ChunkStore.reader(index, contents=...)` is a DataFusion query
whose `.to_pandas()` (or `.to_arrow_table()`) is a pandas DataFrame with one row per `step` and one
column per component (`/scalars/energy/kinetic:Scalars:scalars`, ...).
Entity paths: docs/recording.md.
"""

from __future__ import annotations

import sys

import pandas as pd
from rerun.experimental import RrdReader


def load(path: str):
    """The recording store of the .rrd at `path`, in memory."""
    reader = RrdReader(path)
    return reader.store(store=reader.recordings()[0]).stream().collect()


def scalar_series(store):
    """Every `/scalars/**` series over `step`: a column per series, one value a row."""
    df = store.reader("step", contents="/scalars/**").to_pandas()
    columns = {c: c.split(":")[0] for c in df.columns if c.endswith(":Scalars:scalars")}
    out = df[["step", *columns]].rename(columns=columns).set_index("step")
    # Each cell holds the row's batch of one scalar; unwrap it.
    return out.apply(lambda col: col.map(lambda v: None if v is None else float(v[0])))


def long_term_profiles(store):
    """The last long-term profile of each quantity: a column per quantity, a row per y-zone.

    BarChart values are tensors (an Arrow union of typed buffers), which pandas
    cannot hold as a column: they go through pyarrow's `to_pylist` instead.
    """
    table = store.reader("step", contents="/profiles/long_term/**").to_arrow_table()
    profiles = {}
    for c in table.column_names:
        if not c.endswith(":BarChart:values"):
            continue
        rows = [r for r in table.column(c).to_pylist() if r]
        if not rows:
            continue
        name = c.split(":")[0].removeprefix("/profiles/long_term/")
        if name == "vy_of_x":  # strips along x, not y-zones
            continue
        profiles[name] = pd.Series(rows[-1][0]["buffer"], dtype=float)
    return pd.DataFrame(profiles)


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    store = load(sys.argv[1])
    series = scalar_series(store)
    print(f"{len(series.columns)} scalar series over {len(series)} steps")
    print(series.describe().T[["count", "mean", "min", "max"]].to_string())
    profiles = long_term_profiles(store)
    print(f"{len(profiles.columns)} long-term profiles (last frame, a row per y-zone):")
    print(profiles.to_string(float_format=lambda v: f"{v:.4g}"))
    if series.empty or profiles.empty:
        print("no scalar series or no long-term profile found", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
