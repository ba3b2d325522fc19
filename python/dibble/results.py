"""Results files (results.h5, dem/h5_writer.h) and the CSV tables of campaigns and the loop, as
NumPy arrays with column names and units; pandas DataFrames when pandas is installed."""
import csv
import re

import numpy as np

_UNIT = re.compile(r"^(.*?)\s*\[(.*)\]\s*$")


def _split(col):
    m = _UNIT.match(col)
    return (m.group(1), m.group(2)) if m else (col, "")


class Series:
    """A time series: ``data`` (rows x columns), ``columns`` (names), ``units``; ``series["time"]``
    is a column by name (with or without its unit)."""

    def __init__(self, name, columns, data):
        self.name = name
        self.labels = list(columns)  # as stored: "name [unit]"
        self.columns = [_split(c)[0] for c in columns]
        self.units = dict(_split(c) for c in columns)
        self.data = np.asarray(data, dtype=float).reshape(-1, len(columns)) if len(columns) else np.zeros((0, 0))

    def __getitem__(self, col):
        name = _split(col)[0]
        if name not in self.columns:
            raise KeyError(f"series {self.name!r} has no column {col!r} (columns: {', '.join(self.columns)})")
        return self.data[:, self.columns.index(name)]

    def __len__(self):
        return self.data.shape[0]

    def to_pandas(self):
        import pandas as pd
        return pd.DataFrame(self.data, columns=self.columns)

    def __repr__(self):
        return f"<dibble.Series {self.name!r}: {len(self)} rows, {', '.join(self.labels)}>"


# The units of a frame's arrays (dem/h5_writer.h).
FRAME_UNITS = {"position": "m", "velocity": "m/s", "angular_velocity": "rad/s", "radius": "m", "id": "-",
               "material": "-", "bonds": "-", "bond_count": "-", "time": "s"}


class Results:
    """A results file written by `dibble run` or ``dibble.Run(out=...)``.

    ``series_names()``, ``series(name)``; ``frame_times()``, ``frame(i)`` (a dict of arrays:
    position, velocity, angular_velocity, radius, id, material, ... and ``time``);
    ``scenario``, ``model``, ``summary`` (texts). Readable while a run still writes it."""

    def __init__(self, path):
        import h5py  # Debian's python3-h5py
        self.path = str(path)
        self._f = h5py.File(self.path, "r", locking=False)

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.close()

    def _text(self, name):
        if name not in self._f:
            return ""
        v = self._f[name][()]
        return v.decode() if isinstance(v, bytes) else str(v)

    scenario = property(lambda self: self._text("meta/scenario"))
    model = property(lambda self: self._text("meta/model"))
    summary = property(lambda self: self._text("meta/summary"))

    def series_names(self):
        return sorted(self._f["series"].keys()) if "series" in self._f else []

    def series(self, name):
        if name not in self.series_names():
            raise KeyError(f"{self.path}: no series {name!r} (series: {', '.join(self.series_names()) or 'none'})")
        g = self._f["series"][name]
        cols = g.attrs["columns"]  # "time [s];name [unit];..."
        cols = (cols.decode() if isinstance(cols, bytes) else str(cols)).split(";")
        return Series(name, cols, g["data"][()])

    def _frames(self):
        return sorted(self._f["frames"].keys()) if "frames" in self._f else []

    def frame_times(self):
        return np.array([float(self._f["frames"][k].attrs["time"]) for k in self._frames()])

    frame_units = FRAME_UNITS

    def frame(self, i):
        """Frame `i` (negative counts from the end) as a dict of NumPy arrays, with its time
        (units: ``Results.frame_units``)."""
        names = self._frames()
        g = self._f["frames"][names[i]]
        d = {k: g[k][()] for k in g.keys() if hasattr(g[k], "shape")}
        d["time"] = float(g.attrs["time"])
        return d

    def __len__(self):
        return len(self._frames())

    def __repr__(self):
        return f"<dibble.Results {self.path}: {len(self)} frames, series {', '.join(self.series_names())}>"


class Table:
    """A CSV table (sweep.csv, compare.csv, diagnosis.csv, ...): ``records`` (a list of dicts, numbers
    as floats), ``columns``; ``to_pandas()``."""

    def __init__(self, path):
        self.path = str(path)
        with open(self.path, newline="") as f:
            rows = list(csv.reader(f))
        self.columns = rows[0] if rows else []
        self.records = [{c: _num(v) for c, v in zip(self.columns, r)} for r in rows[1:] if r]

    def __len__(self):
        return len(self.records)

    def __iter__(self):
        return iter(self.records)

    def __getitem__(self, i):
        return self.records[i]

    def column(self, name):
        return [r.get(name) for r in self.records]

    def to_pandas(self):
        import pandas as pd
        return pd.DataFrame(self.records, columns=self.columns)

    def __repr__(self):
        return f"<dibble.Table {self.path}: {len(self)} rows x {len(self.columns)} columns>"


def read_table(path):
    return Table(path)


def _num(v):
    try:
        return float(v)
    except ValueError:
        return v
