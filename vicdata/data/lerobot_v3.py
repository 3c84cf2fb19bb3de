"""Writing the LeRobot dataset format, codebase v3.0, with pyarrow.

Layout: ``meta/info.json``, ``meta/stats.json``, ``meta/tasks.parquet``,
``meta/episodes/chunk-000/file-000.parquet``, ``data/chunk-XXX/file-YYY.parquet`` with one
row group per episode. The traps LeRobot loads silently and then misbehaves on are handled
here: tasks carry the pandas index metadata, episodes are sorted, ``index`` is the global row
position, timestamps are ``frame_index / fps``.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from vicdata.errors import VicdataError

CODEBASE_VERSION = "v3.0"
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
CHUNKS_SIZE = 1000
DATA_FILES_SIZE_MB = 100
DEFAULT_FEATURES = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
STAT_KEYS = ("min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99")
_ARROW = {"float32": pa.float32(), "float64": pa.float64(), "int64": pa.int64(), "bool": pa.bool_()}


FLOAT_DTYPES = ("float32", "float64")


class NonFiniteData(VicdataError):
    """A column the schema stores as finite numbers holds NaN or an infinity: the dataset is not
    published. ``detail`` names the column, the episode and the first frame; ``where`` is the
    output it was bound for, once known (:func:`vicdata.data.publish.staged_dataset`)."""

    def __init__(self, detail: str, where: Path | None = None):
        self.detail, self.where = detail, where
        super().__init__(f"{where}: {detail}" if where is not None else detail)


def nonfinite_cells(values: np.ndarray, dtype: str = "float64") -> tuple[int, int, float] | None:
    """(count of non-finite values, first row holding one, that value) of (N, D) values; None if
    every value is finite. A value too large for the stored ``dtype`` (``float32``: above 3.4e38)
    counts as non-finite: it would be stored as an infinity."""
    x = np.asarray(values, dtype=np.float64).reshape(len(values), -1)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(x) | (np.abs(x) > np.finfo(np.dtype(dtype)).max)
    count = int(bad.sum())
    if not count:
        return None
    row = int(np.flatnonzero(bad.any(1))[0])
    return count, row, float(x[row][bad[row]][0])


def arrow_type(feature: dict) -> pa.DataType:
    base = _ARROW[feature["dtype"]]
    dim = int(np.prod(feature["shape"]))
    return base if list(feature["shape"]) == [1] else pa.list_(base, dim)


def hf_features(features: dict[str, dict]) -> dict:
    """The ``huggingface`` schema metadata: lets plain ``datasets.load_dataset('parquet')``
    report fixed-length vectors."""
    out = {}
    for name, f in features.items():
        value = {"dtype": f["dtype"], "_type": "Value"}
        out[name] = value if list(f["shape"]) == [1] else {
            "feature": value, "length": int(np.prod(f["shape"])), "_type": "List"}
    return out


def data_schema(features: dict[str, dict]) -> pa.Schema:
    """Feature columns in info order, then the five defaults."""
    full = {**features, **DEFAULT_FEATURES}
    meta = {b"huggingface": json.dumps({"info": {"features": hf_features(full)}}).encode()}
    return pa.schema([pa.field(n, arrow_type(f)) for n, f in full.items()], metadata=meta)


def column_array(values: np.ndarray, feature: dict) -> pa.Array:
    typ = arrow_type(feature)
    np_dtype = {"float32": np.float32, "float64": np.float64, "int64": np.int64, "bool": np.bool_}[feature["dtype"]]
    v = np.asarray(values).astype(np_dtype, copy=False)
    if list(feature["shape"]) == [1]:
        return pa.array(v.reshape(-1), type=typ)
    dim = int(np.prod(feature["shape"]))
    flat = pa.array(np.ascontiguousarray(v.reshape(-1, dim)).reshape(-1), type=typ.value_type)
    return pa.FixedSizeListArray.from_arrays(flat, dim)


def episode_table(columns: dict[str, np.ndarray], features: dict[str, dict], episode_index: int,
                  global_start: int, task_index: int, fps: int) -> pa.Table:
    """One episode as an arrow table in the data-file schema."""
    length = len(next(iter(columns.values())))
    frame = np.arange(length, dtype=np.int64)
    arrays = [column_array(columns[n], f) for n, f in features.items()]
    arrays += [pa.array((frame / fps).astype(np.float32)), pa.array(frame),
               pa.array(np.full(length, episode_index, dtype=np.int64)),
               pa.array(global_start + frame), pa.array(np.full(length, task_index, dtype=np.int64))]
    return pa.Table.from_arrays(arrays, schema=data_schema(features))


def column_matrix(table: pa.Table, name: str) -> np.ndarray:
    """A column as a (N, D) numpy array (zero-copy for fixed-size lists without nulls)."""
    col = table.column(name).combine_chunks()
    if pa.types.is_fixed_size_list(col.type):
        return col.values.to_numpy(zero_copy_only=False).reshape(len(col), col.type.list_size)
    return col.to_numpy(zero_copy_only=False).reshape(-1, 1)


def feature_stats(values: np.ndarray, dtype: str) -> dict[str, list]:
    """min/max/mean/std/count and the five quantiles of (N, D) values, as JSON-able lists."""
    x = np.asarray(values, dtype=np.float64).reshape(len(values), -1)
    q = np.quantile(x, QUANTILES, axis=0) if len(x) else np.zeros((len(QUANTILES), x.shape[1]))
    out = {
        "min": x.min(0).tolist(), "max": x.max(0).tolist(), "mean": x.mean(0).tolist(),
        "std": x.std(0).tolist(), "count": [int(len(x))],
    }
    if dtype == "bool":
        out["min"], out["max"] = [bool(v) for v in out["min"]], [bool(v) for v in out["max"]]
    for key, row in zip(STAT_KEYS[5:], q):
        out[key] = row.tolist()
    return out


class DatasetFiles:
    """Streams episodes into data files (one row group each), then writes the metadata.

    Files are written under ``root``; the caller decides where ``root`` is (vicdata writes
    into a staging directory and moves it into place only when complete).

    Every float column is stored finite: an episode whose float column holds NaN or an infinity
    is refused (:class:`NonFiniteData`) before anything of it is written, except in the columns
    named in ``nonfinite_ok`` (none of vicdata's datasets has one: a flight's non-finite samples
    are dropped and flagged in ``flight.nonfinite``, its gaps interpolated and flagged in
    ``flight.dropout``)."""

    def __init__(self, root: Path, features: dict[str, dict], fps: int, robot_type: str | None = None,
                 data_files_size_mb: int = DATA_FILES_SIZE_MB, nonfinite_ok: tuple[str, ...] = ()):
        self.root, self.features, self.fps, self.robot_type = Path(root), features, int(fps), robot_type
        self.finite = [n for n, f in features.items() if f["dtype"] in FLOAT_DTYPES and n not in nonfinite_ok]
        self.limit = data_files_size_mb * 1024 * 1024
        self.schema = data_schema(features)
        self.tasks: list[str] = []
        self.episodes: list[dict] = []
        self.frames = 0
        self._writer: pq.ParquetWriter | None = None
        self._file = (0, 0)
        self._bytes = 0
        self._stat_parts: dict[str, list[np.ndarray]] = {n: [] for n in {**features, **DEFAULT_FEATURES}}

    def _open(self) -> None:
        path = self.root / DATA_PATH.format(chunk_index=self._file[0], file_index=self._file[1])
        path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = pq.ParquetWriter(path, self.schema, compression="snappy")
        self._bytes = 0

    def add_episode(self, columns: dict[str, np.ndarray], task: str) -> None:
        if task not in self.tasks:
            self.tasks.append(task)
        index = len(self.episodes)
        for name in self.finite:
            bad = nonfinite_cells(columns[name], self.features[name]["dtype"])
            if bad is not None:
                count, row, value = bad
                raise NonFiniteData(f"column {name!r} holds {count} non-finite value(s) in episode {index}, the "
                                    f"first ({value:g}) at frame {row}; the dataset stores finite numbers there, "
                                    "so nothing was written")
        table = episode_table(columns, self.features, index, self.frames, self.tasks.index(task), self.fps)
        if self._writer is not None and self._bytes + table.nbytes > self.limit:
            self._writer.close()
            chunk, file = self._file
            file += 1
            if file >= CHUNKS_SIZE:
                chunk, file = chunk + 1, 0
            self._file = (chunk, file)
            self._writer = None
        if self._writer is None:
            self._open()
        self._writer.write_table(table, row_group_size=max(1, table.num_rows))
        self._bytes += table.nbytes
        stats = {}
        for name, f in {**self.features, **DEFAULT_FEATURES}.items():
            values = column_matrix(table, name)
            self._stat_parts[name].append(values)
            stats[name] = feature_stats(values, f["dtype"])
        self.episodes.append({"episode_index": index, "tasks": [task], "length": table.num_rows,
                              "data/chunk_index": self._file[0], "data/file_index": self._file[1],
                              "dataset_from_index": self.frames,
                              "dataset_to_index": self.frames + table.num_rows,
                              "meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0,
                              "_stats": stats})
        self.frames += table.num_rows

    def finish(self) -> dict:
        """Close the data files and write tasks, episodes, stats and — last — info.json."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        meta = self.root / "meta"
        meta.mkdir(parents=True, exist_ok=True)
        tasks = pd.DataFrame({"task_index": np.arange(len(self.tasks), dtype=np.int64)},
                             index=pd.Index(self.tasks))
        tasks.to_parquet(meta / "tasks.parquet")
        self._write_episodes()
        stats = {}
        for name, f in {**self.features, **DEFAULT_FEATURES}.items():
            parts = self._stat_parts[name]
            stats[name] = feature_stats(np.concatenate(parts) if parts else np.zeros((0, 1)), f["dtype"])
        (meta / "stats.json").write_text(json.dumps(stats, indent=1))
        info = {
            "codebase_version": CODEBASE_VERSION, "robot_type": self.robot_type,
            "total_episodes": len(self.episodes), "total_frames": self.frames,
            "total_tasks": len(self.tasks), "chunks_size": CHUNKS_SIZE,
            "data_files_size_in_mb": self.limit // (1024 * 1024), "video_files_size_in_mb": 200,
            "fps": self.fps, "splits": {"train": f"0:{len(self.episodes)}"},
            "data_path": DATA_PATH, "video_path": None,
            "features": {**self.features, **DEFAULT_FEATURES},
        }
        (meta / "info.json").write_text(json.dumps(info, indent=4))
        return info

    def _write_episodes(self) -> None:
        rows = []
        for ep in self.episodes:
            row = {k: v for k, v in ep.items() if k != "_stats"}
            for name, st in ep["_stats"].items():
                for key, value in st.items():
                    row[f"stats/{name}/{key}"] = value
            rows.append(row)
        fields = [pa.field("episode_index", pa.int64()), pa.field("tasks", pa.list_(pa.string())),
                  pa.field("length", pa.int64()), pa.field("data/chunk_index", pa.int64()),
                  pa.field("data/file_index", pa.int64()), pa.field("dataset_from_index", pa.int64()),
                  pa.field("dataset_to_index", pa.int64()),
                  pa.field("meta/episodes/chunk_index", pa.int64()),
                  pa.field("meta/episodes/file_index", pa.int64())]
        for name, f in {**self.features, **DEFAULT_FEATURES}.items():
            for key in STAT_KEYS:
                typ = pa.int64() if key == "count" else (
                    pa.bool_() if f["dtype"] == "bool" and key in ("min", "max") else pa.float64())
                fields.append(pa.field(f"stats/{name}/{key}", pa.list_(typ)))
        table = pa.Table.from_pylist(rows, schema=pa.schema(fields))
        path = self.root / EPISODES_PATH.format(chunk_index=0, file_index=0)
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(table, path)


def episode_ranges(root: Path) -> dict[int, tuple[int, int]]:
    """Episode -> (first frame, end frame) in file order, from ``meta/episodes`` (LeRobot v3.0's
    ``dataset_from_index`` / ``dataset_to_index``)."""
    files = sorted((Path(root) / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    out = {}
    for f in files:
        t = pq.read_table(f, columns=["episode_index", "dataset_from_index", "dataset_to_index"])
        for e, a, b in zip(*(t.column(c).to_pylist() for c in t.column_names)):
            out[int(e)] = (int(a), int(b))
    return out
