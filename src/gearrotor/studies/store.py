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

A store on a folder holds an exclusive lock on ``<folder>/.lock`` (``flock``) while it is open
in a process: a second study run on the same folder (another process) is refused with a
:class:`~gearrotor.errors.ConfigError` instead of deleting the first one's temporary files. The
lock dies with its process, so a killed study never leaves the folder locked.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import socket
import time
import weakref
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Mapping

from ..results.io import atomic_path, write_netcdf

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    import xarray as xr

#: Status of a finished case.
DONE, FAILED = "done", "failed"
INDEX_FILE = "index.csv"
#: The identity of the study that owns a store's folder (:meth:`CaseStore.claim`).
STUDY_ID_FILE = "study-id.json"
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
            self.path.mkdir(parents=True, exist_ok=True)
            self._lock_key = _acquire(self.path)
            weakref.finalize(self, _release, self._lock_key)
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

    # ------------------------------------------------------------------ ownership
    def claim(self, identity: Mapping[str, Any]) -> None:
        """Mark the folder as the store of the study ``identity`` (JSON data: kind, name,
        parameter paths); refuse if it already holds the cases of a different study.

        Two studies with the same case ids would otherwise overwrite each other's records.
        """
        if self.path is None:
            return
        path = self.path / STUDY_ID_FILE
        mine = jsonable(dict(identity))
        if path.is_file():
            try:
                theirs = json.loads(path.read_text())
            except ValueError:
                theirs = None
            if theirs is not None and theirs != mine:
                from ..errors import ConfigError

                def show(d):
                    return ", ".join(f"{k} {v!r}" for k, v in d.items())

                raise ConfigError("--out", f"the folder {self.path} holds another study ({show(theirs)}), not this one "
                                           f"({show(mine)}): expected an empty folder or one of the same study "
                                           "(to resume it)")  # fmt: skip
            if theirs == mine:
                return
        with atomic_path(path) as tmp:
            tmp.write_text(json.dumps(mine, indent=1))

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
                write_netcdf(data, self._data_path(record.id))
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


#: Study folders locked by this process: real path -> [file descriptor, number of open stores].
_LOCKS: dict[str, list[int]] = {}
LOCK_FILE = ".lock"


def _acquire(folder: Path) -> str:
    """Lock ``folder`` for this process (re-entrant within it); refuse if another process holds it."""
    import fcntl

    from ..errors import ConfigError

    key = os.path.realpath(folder)
    held = _LOCKS.get(key)
    if held is not None:
        held[1] += 1
        return key
    fd = os.open(os.path.join(key, LOCK_FILE), os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        owner = os.pread(fd, 200, 0).decode(errors="replace").strip() or "another process"
        os.close(fd)
        raise ConfigError("--out", f"the study folder {folder} is in use by a running study ({owner}): expected "
                                   "one run per folder; wait for it to end, or give another --out") from None  # fmt: skip
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()}\n".encode(), 0)
    _LOCKS[key] = [fd, 1]
    return key


def _release(key: str) -> None:
    held = _LOCKS.get(key)
    if held is None:
        return
    held[1] -= 1
    if held[1] <= 0:
        del _LOCKS[key]
        os.close(held[0])  # closing the descriptor releases the flock


def _metric_column(name: str, known: Mapping[str, tuple[str, str]], taken: set[str]) -> str:
    column = f"{name} [{known[name][0]}]" if name in known else name
    return f"{column} (result)" if column in taken else column


__all__ = ["CaseStore", "CaseRecord", "DONE", "FAILED", "INDEX_FILE", "file_stem"]
