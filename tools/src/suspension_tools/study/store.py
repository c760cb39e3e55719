"""The results of a study: a Parquet dataset, ``<out>/results.parquet/part-*.parquet``.

Each batch of finished cases is one new file, written to a temporary name and renamed, so a
killed client or worker never leaves a half-written file and never loses a finished batch;
``pyarrow.parquet.read_table`` (and pandas, polars, duckdb, dask) read the folder as one table.
A rerun reads the keys already there and computes only the missing cases.
"""
from __future__ import annotations

import os
import pathlib
import uuid

import pyarrow as pa
import pyarrow.parquet as pq

from .evaluate import METRICS

CASE_COLUMNS = ["key", "design", "road_class", "speed_kmh", "seed", "duration", "discard", "member"]


class Store:
    def __init__(self, out_dir):
        self.dir = pathlib.Path(out_dir) / "results.parquet"

    def keys(self):
        """The keys of the finished cases (failed ones included: they are results too)."""
        if not self.dir.exists():
            return set()
        return set(self.read(columns=["key"]).column("key").to_pylist())

    def read(self, columns=None):
        parts = sorted(self.dir.glob("part-*.parquet"))
        if not parts:
            return pa.table({})
        return pa.concat_tables([pq.read_table(p, columns=columns) for p in parts],
                                promote_options="default")

    def append(self, rows, cases, varied, checksums):
        """Writes one batch: ``rows`` (key, metrics, error) of the ``cases`` (key -> case) with
        the varied parameters as columns ``param.<name>`` and the FMU checksums."""
        if not rows:
            return
        self.dir.mkdir(parents=True, exist_ok=True)
        cols = {c: [] for c in CASE_COLUMNS}
        cols.update({f"param.{n}": [] for n in varied})
        cols.update({m: [] for m in METRICS})
        cols["error"] = []
        cols["first_warning"] = []
        for r in rows:
            case = cases[r["key"]]
            for c in CASE_COLUMNS:
                cols[c].append(r["key"] if c == "key" else case[c])
            for n in varied:
                cols[f"param.{n}"].append(case["params"].get(n))
            for m in METRICS:
                cols[m].append(r[m])
            cols["error"].append(r["error"])
            cols["first_warning"].append(r["first_warning"])
        for name, digest in checksums.items():
            cols[f"sha256.{name}"] = [digest] * len(rows)
        table = pa.table(cols)
        final = self.dir / f"part-{uuid.uuid4().hex}.parquet"
        tmp = final.with_suffix(".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, final)
