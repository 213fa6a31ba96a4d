"""The store of a study: one record per case, written as the case finishes.

A :class:`CaseStore` on a folder holds

- ``records/<case>.json``: the case's id, parameters, status (``done`` or ``failed``), metrics,
  error message and wall time, and a token of its inputs;
- ``data/<case>.nc``: the data the case returned, if any (netCDF);
- ``index.csv``: one row per case (id, status, parameters, metrics with their units, error,
  wall time), rebuilt from the records.

Every file is written atomically (temporary name, then rename), data before record, so that a
study killed at any instant leaves only complete files and every record's data exist. The
records are the truth; ``index.csv`` is derived from them and may lag by the cases of the last
second when a study is killed (it is rewritten on the next run). ``CaseStore(None)`` keeps
everything in memory.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Mapping

from ..results.io import atomic_path

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    import xarray as xr

#: Status of a finished case.
DONE, FAILED = "done", "failed"
INDEX_FILE = "index.csv"
#: Shortest interval between two rewrites of ``index.csv`` while a study runs (s).
INDEX_INTERVAL = 1.0


@dataclass
class CaseRecord:
    """What the store keeps of a finished case.

    Parameters
    ----------
    id : str
        The case id (unique in the study).
    params : dict
        The case's parameters (JSON scalars), as given by the study.
    status : str
        ``"done"`` or ``"failed"``.
    metrics : dict
        Scalar results (SI), empty for a failed case.
    error : str
        One-line error message of a failed case (the exception, or how the worker died).
    traceback : str
        Traceback of a failed case, if any.
    wall_s : float
        Wall time of the case in its worker (s).
    token : str
        Hash of the case's inputs; a stored case counts as done only for the same token.
    worker : str
        Where it ran (host:pid).
    has_data : bool
        Whether the case's data were stored.
    """

    id: str
    params: dict
    status: str
    metrics: dict = field(default_factory=dict)
    error: str = ""
    traceback: str = ""
    wall_s: float = 0.0
    token: str = ""
    worker: str = ""
    has_data: bool = False

    @property
    def ok(self) -> bool:
        """True if the case finished without error."""
        return self.status == DONE


def file_stem(case_id: str) -> str:
    """A file name for ``case_id``: the id itself if it is plain, else a slug and a short hash."""
    if re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._=+-]{0,100}", case_id):
        return case_id
    slug = re.sub(r"[^A-Za-z0-9._=+-]+", "_", case_id).strip("_.")[:80] or "case"
    return f"{slug}-{hashlib.sha1(case_id.encode()).hexdigest()[:10]}"


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON types (numpy scalars to Python, tuples to lists)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalar
        return value.item()
    return value


class CaseStore:
    """Records and data of the cases of one study, on a folder or in memory.

    Parameters
    ----------
    path : path-like or None
        The study's folder (created if missing); ``None`` keeps the store in memory.
    """

    def __init__(self, path: str | os.PathLike | None = None):
        self.path = None if path is None else Path(path)
        self._records: dict[str, CaseRecord] = {}
        self._data: dict[str, "xr.Dataset"] = {}
        self._index_written = 0.0
        if self.path is not None:
            if self.path.exists() and not self.path.is_dir():
                from ..errors import ConfigError

                raise ConfigError("store", f"{self.path} exists and is not a folder")
            (self.path / "records").mkdir(parents=True, exist_ok=True)
            (self.path / "data").mkdir(parents=True, exist_ok=True)
            self._clean_temporaries()
            self._read_records()

    def __repr__(self) -> str:
        where = self.path or "memory"
        return f"<gearrotor.CaseStore {where}: {len(self._records)} cases>"

    # ------------------------------------------------------------------ reading
    def _clean_temporaries(self) -> None:
        """Remove the temporary files that a killed study may have left."""
        for folder in (self.path, self.path / "records", self.path / "data"):
            for tmp in folder.glob(".*.tmp"):
                tmp.unlink(missing_ok=True)

    def _read_records(self) -> None:
        for f in sorted((self.path / "records").glob("*.json")):
            try:
                rec = CaseRecord(**json.loads(f.read_text()))
            except (ValueError, TypeError):
                continue  # not a record of ours: ignored, and rewritten if its case runs
            self._records[rec.id] = rec

    def get(self, case_id: str) -> CaseRecord | None:
        """The record of ``case_id``, or None."""
        return self._records.get(case_id)

    def records(self) -> dict[str, CaseRecord]:
        """All records, by case id."""
        return dict(self._records)

    def data(self, case_id: str) -> "xr.Dataset | None":
        """The data stored for ``case_id`` (loaded into memory), or None."""
        if case_id in self._data:
            return self._data[case_id]
        rec = self._records.get(case_id)
        if self.path is None or rec is None or not rec.has_data:
            return None
        import xarray as xr

        with xr.open_dataset(self._data_path(case_id), engine="netcdf4") as ds:
            return ds.load()

    def _data_path(self, case_id: str) -> Path:
        return self.path / "data" / f"{file_stem(case_id)}.nc"

    def _record_path(self, case_id: str) -> Path:
        return self.path / "records" / f"{file_stem(case_id)}.json"

    # ------------------------------------------------------------------ writing
    def put(self, record: CaseRecord, data: "xr.Dataset | None" = None) -> None:
        """Store a finished case: its data (if any), then its record, each atomically."""
        record.has_data = data is not None
        record.params = jsonable(record.params)
        record.metrics = {k: float(v) for k, v in record.metrics.items()}
        if self.path is None:
            if data is not None:
                self._data[record.id] = data
            else:
                self._data.pop(record.id, None)
        else:
            if data is not None:
                with atomic_path(self._data_path(record.id)) as tmp:
                    data.to_netcdf(tmp, engine="netcdf4")
            with atomic_path(self._record_path(record.id)) as tmp:
                tmp.write_text(json.dumps(asdict(record), indent=1, allow_nan=True))
        self._records[record.id] = record

    def table(self, ids: Iterable[str] | None = None) -> "pd.DataFrame":
        """One row per stored case (in the order of ``ids``, default all): id, status, parameters,
        metrics (SI, the unit in the column name for the metrics of
        :data:`~gearrotor.results.metrics.METRICS`), error, wall time."""
        import pandas as pd

        from ..results.metrics import METRICS

        recs = [self._records[i] for i in (ids if ids is not None else self._records) if i in self._records]
        params: list[str] = []
        metrics: list[str] = []
        for r in recs:
            params += [k for k in r.params if k not in params]
            metrics += [k for k in r.metrics if k not in metrics]
        taken = {"id", "status", "error", "wall_s", *params}
        names = {k: _metric_column(k, METRICS, taken) for k in metrics}
        rows = []
        for r in recs:
            row = {"id": r.id, "status": r.status}
            row.update({k: r.params.get(k) for k in params})
            row.update({names[k]: r.metrics.get(k, math.nan) for k in metrics})
            row.update({"error": r.error, "wall_s": r.wall_s})
            rows.append(row)
        columns = ["id", "status", *params, *names.values(), "error", "wall_s"]
        return pd.DataFrame(rows, columns=columns)

    def write_index(self, ids: Iterable[str] | None = None, force: bool = True) -> Path | None:
        """Rewrite ``index.csv`` atomically (at most once per :data:`INDEX_INTERVAL` unless ``force``)."""
        if self.path is None:
            return None
        now = time.monotonic()
        if not force and now - self._index_written < INDEX_INTERVAL:
            return None
        path = self.path / INDEX_FILE
        table = self.table(ids)
        with atomic_path(path) as tmp:
            table.to_csv(tmp, index=False)
        self._index_written = now
        return path


def _metric_column(name: str, known: Mapping[str, tuple[str, str]], taken: set[str]) -> str:
    column = f"{name} [{known[name][0]}]" if name in known else name
    return f"{column} (result)" if column in taken else column


__all__ = ["CaseStore", "CaseRecord", "DONE", "FAILED", "INDEX_FILE", "file_stem"]
