"""``vicdata validate``: check any LeRobot v3.0 dataset against the format, listing each problem
with its file (codebase version, task strings as the pandas index, no '/' in feature names,
column order and types as in info.json, index continuity, episode bounds, stats shape,
timestamps vs fps, float columns free of NaN and infinities)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from vicdata import documents
from vicdata.data.lerobot_v3 import (CODEBASE_VERSION, DEFAULT_FEATURES, FLOAT_DTYPES, STAT_KEYS, arrow_type,
                                     column_matrix, nonfinite_cells)
from vicdata.errors import VicdataError

INFO_KEYS = ("codebase_version", "total_episodes", "total_frames", "total_tasks", "fps", "features",
             "data_path", "chunks_size")
EPISODE_COLUMNS = ("episode_index", "tasks", "length", "data/chunk_index", "data/file_index",
                   "dataset_from_index", "dataset_to_index")


def _read(path: Path, problems: list[str], columns=None):
    try:
        return pq.read_table(path, columns=columns)
    except Exception as exc:  # noqa: BLE001 - every reader failure is reported the same way
        problems.append(f"{path}: cannot be read as parquet ({type(exc).__name__}: "
                        f"{str(exc).splitlines()[0] if str(exc) else 'damaged'})")
        return None


def validate(root: str | Path, deep: bool = True) -> list[str]:
    """Problems found (``"<file>: <problem>"``); empty when the dataset is valid.

    ``deep=False`` checks metadata and file footers only (fast; what loading does)."""
    root = Path(root)
    problems: list[str] = []
    info_path = root / "meta" / "info.json"
    if not info_path.exists():
        return [f"{info_path}: missing"]
    try:
        info = documents.load_json(info_path, what="dataset info")
    except VicdataError as exc:                    # unreadable, not UTF-8, not JSON: one line naming it
        return [str(exc)]
    if not isinstance(info, dict):
        return [f"{info_path}: expected a mapping, got {type(info).__name__}"]
    missing = [k for k in INFO_KEYS if k not in info]
    if missing:
        return [f"{info_path}: missing keys {missing}"]
    types = {"total_episodes": int, "total_frames": int, "total_tasks": int, "fps": int, "features": dict,
             "data_path": str, "chunks_size": int}
    wrong = [f"{k} ({type(info[k]).__name__}, expected {t.__name__})" for k, t in types.items()
             if not isinstance(info[k], t) or isinstance(info[k], bool)]
    if wrong:
        return [f"{info_path}: wrong types: {', '.join(wrong)}"]
    try:
        info["data_path"].format(chunk_index=0, file_index=0)
    except (KeyError, IndexError, ValueError, AttributeError) as exc:
        return [f"{info_path}: data_path {info['data_path']!r}: expected a pattern of {{chunk_index}} and "
                f"{{file_index}} ({type(exc).__name__}: {exc})"]
    if info["codebase_version"] != CODEBASE_VERSION:
        problems.append(f"{info_path}: codebase_version {info['codebase_version']!r}, expected {CODEBASE_VERSION!r}")
    if not isinstance(info["fps"], int) or info["fps"] <= 0:
        problems.append(f"{info_path}: fps must be a positive integer, got {info['fps']!r}")
    features = info["features"]
    for name in DEFAULT_FEATURES:
        if name not in features:
            problems.append(f"{info_path}: default feature {name!r} missing from features")
    for name, f in features.items():
        if "/" in name:
            problems.append(f"{info_path}: feature name {name!r} contains '/'")
        if not isinstance(f, dict) or not {"dtype", "shape"} <= set(f):
            problems.append(f"{info_path}: feature {name!r} needs dtype and shape")
        elif not (isinstance(f["shape"], list) and all(isinstance(d, int) and not isinstance(d, bool) and d > 0
                                                        for d in f["shape"]) and isinstance(f["dtype"], str)):
            problems.append(f"{info_path}: feature {name!r}: dtype must be a string and shape a list of positive "
                            f"integers, got {f['dtype']!r}, {f['shape']!r}")
    if problems:
        return problems

    # tasks: without the pandas index metadata LeRobot returns task as an int
    tasks_path = root / "meta" / "tasks.parquet"
    tasks = _read(tasks_path, problems) if tasks_path.exists() else None
    if not tasks_path.exists():
        problems.append(f"{tasks_path}: missing")
    elif tasks is not None:
        pandas_meta = json.loads((tasks.schema.metadata or {}).get(b"pandas", b"{}"))
        if not pandas_meta.get("index_columns"):
            problems.append(f"{tasks_path}: no pandas index metadata (task strings must be the index; "
                            "LeRobot would return task as an integer)")
        if tasks.num_rows != info["total_tasks"]:
            problems.append(f"{tasks_path}: {tasks.num_rows} tasks, info.json says {info['total_tasks']}")

    ep_files = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not ep_files:
        problems.append(f"{root / 'meta' / 'episodes'}: no episodes parquet")
        return problems
    eps = []
    for f in ep_files:
        t = _read(f, problems, columns=None)
        if t is None:
            continue
        lack = [c for c in EPISODE_COLUMNS if c not in t.column_names]
        if lack:
            problems.append(f"{f}: missing columns {lack}")
            continue
        eps += t.select(list(EPISODE_COLUMNS)).to_pylist()
    if problems:
        return problems
    index = [e["episode_index"] for e in eps]
    if index != sorted(index):
        problems.append(f"{ep_files[0]}: episodes are not sorted by episode_index")
    if index != list(range(len(index))):
        problems.append(f"{ep_files[0]}: episode_index is not 0..{len(index) - 1}")
    if len(eps) != info["total_episodes"]:
        problems.append(f"{info_path}: total_episodes {info['total_episodes']} but {len(eps)} episodes "
                        "in meta/episodes (LeRobot would go to the network)")
    pos = 0
    for e in sorted(eps, key=lambda e: e["episode_index"]):
        if e["dataset_from_index"] != pos or e["dataset_to_index"] - e["dataset_from_index"] != e["length"]:
            problems.append(f"{ep_files[0]}: episode {e['episode_index']} bounds "
                            f"[{e['dataset_from_index']}, {e['dataset_to_index']}) do not continue at {pos} "
                            f"with length {e['length']}")
            break
        pos = e["dataset_to_index"]
    if pos != info["total_frames"]:
        problems.append(f"{info_path}: total_frames {info['total_frames']} but episodes cover {pos}")

    stats_path = root / "meta" / "stats.json"
    if not stats_path.exists():
        problems.append(f"{stats_path}: missing")
    else:
        try:
            stats = documents.load_json(stats_path, what="dataset statistics")
        except VicdataError as exc:                # unreadable, not UTF-8, not JSON
            problems.append(str(exc))
            stats = {}
        if not isinstance(stats, dict):
            problems.append(f"{stats_path}: expected a mapping of feature -> stats, got {type(stats).__name__}")
            stats = {}
        for name, f in features.items():
            if name not in stats:
                problems.append(f"{stats_path}: no stats for {name!r}")
                continue
            if not isinstance(stats[name], dict):
                problems.append(f"{stats_path}: {name} should be a mapping of statistics, got {stats[name]!r:.60}")
                continue
            dim = int(np.prod(f["shape"]))
            for key in STAT_KEYS:
                want = 1 if key == "count" else dim
                got = stats[name].get(key)
                if not isinstance(got, list) or len(got) != want:
                    problems.append(f"{stats_path}: {name}.{key} should be a list of {want}, got {got!r:.60}")

    data_files = sorted({root / info["data_path"].format(chunk_index=e["data/chunk_index"],
                                                           file_index=e["data/file_index"]) for e in eps})
    for f in data_files:
        if not f.exists():
            problems.append(f"{f}: missing (referenced by meta/episodes)")
            continue
        try:
            pq.ParquetFile(f).metadata
        except Exception as exc:  # noqa: BLE001
            problems.append(f"{f}: damaged parquet ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})")
    if problems or not deep:
        return problems

    fps = info["fps"]
    row = 0
    for f in data_files:
        t = _read(f, problems)
        if t is None:
            continue
        names = list(features)
        if t.column_names != names:
            problems.append(f"{f}: columns {t.column_names} differ from info.json features order {names}")
            continue
        typed = True
        for name, feat in features.items():
            if t.schema.field(name).type != arrow_type(feat):
                problems.append(f"{f}: column {name!r} has type {t.schema.field(name).type}, "
                                f"expected {arrow_type(feat)}")
                typed = False
        for name, feat in features.items() if typed else ():
            if feat["dtype"] in FLOAT_DTYPES:      # NaN or inf: LeRobot's statistics and training break on it
                bad = nonfinite_cells(column_matrix(t, name))
                if bad is not None:
                    count, first, value = bad
                    problems.append(f"{f}: column {name!r} holds {count} non-finite value(s) of "
                                    f"{t.num_rows * int(np.prod(feat['shape']))} (the first, {value:g}, in "
                                    f"episode {t.column('episode_index')[first].as_py()} at frame "
                                    f"{t.column('frame_index')[first].as_py()})")
        idx = t.column("index").to_numpy()
        if not np.array_equal(idx, np.arange(row, row + len(idx))):
            problems.append(f"{f}: 'index' is not the global row position (expected {row}..{row + len(idx) - 1})")
        epi = t.column("episode_index").to_numpy()
        frame = t.column("frame_index").to_numpy()
        ts = t.column("timestamp").to_numpy()
        for e in np.unique(epi):
            m = epi == e
            bounds = eps[int(e)] if int(e) < len(eps) else None
            if bounds is None or not (bounds["dataset_from_index"] <= idx[m].min() and
                                      idx[m].max() < bounds["dataset_to_index"]):
                problems.append(f"{f}: rows of episode {e} fall outside its bounds in meta/episodes")
            if not np.array_equal(frame[m], np.arange(m.sum())):
                problems.append(f"{f}: frame_index of episode {e} is not 0..{m.sum() - 1}")
            if np.abs(ts[m] - frame[m] / fps).max(initial=0.0) > 1e-4:
                problems.append(f"{f}: timestamps of episode {e} do not equal frame_index / fps ({fps})")
        row += len(idx)
    return problems
