"""HuggingFace-style access: ``vicdata.load_dataset(name_or_path, split="train")``.

Names resolve through the ``datasets/`` catalogue (one folder per dataset with a card and a
recipe) to a local cache, ``$VICDATA_HOME/datasets/<name>`` (default ``~/.cache/vicdata``);
``vicdata generate --recipe NAME`` fills it. Paths load directly — vicdata datasets and LeRobot
v3.0 datasets written by LeRobot itself.

Splits are by episode and deterministic: vicdata datasets store theirs (a seeded 80/10/10
permutation); other datasets get the same rule with seed 0. ``"train"``, ``"validation"``,
``"test"``, ``"all"``, and slices ``"train[:80%]"``, ``"train[10:20]"`` (of that split's
episodes, in order) are understood.
"""
from __future__ import annotations

import hashlib
import os
import warnings
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import torch

from vicdata import documents
from vicdata.data.home import named_folders, vicdata_home
from vicdata.data.lerobot_v3 import column_matrix, episode_ranges
from vicdata.data.publish import staging_dir
from vicdata.data.splits import make_splits, select_episodes
from vicdata.errors import VicdataError
from vicdata.data.validate import validate
from vicdata.data.provenance import recover
from vicdata.extras import require


class DatasetError(VicdataError):
    """A dataset that cannot be found, is incomplete or does not match the format."""


class NotGenerated(DatasetError):
    """A catalogue dataset whose recipe has not been run on this machine yet."""

    def __init__(self, name: str, path: Path):
        super().__init__(f"dataset {name!r} is in the catalogue but not generated yet: "
                         f"run `vicdata generate --recipe {name}` (writes {path})")
        self.name, self.path = name, path


def catalogue_dir() -> Path:
    """The ``datasets/`` catalogue: ``$VICDATA_CATALOGUE`` or the one beside the package."""
    env = os.environ.get("VICDATA_CATALOGUE")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "datasets"


def catalogue() -> dict[str, Path]:
    return named_folders(catalogue_dir(), "recipe.yaml")


def resolve(name_or_path: str | Path) -> Path:
    """A dataset directory from a path or a catalogue name."""
    path = Path(name_or_path)
    if path.exists():
        return path
    if staging_dir(path).exists():
        raise DatasetError(f"{path}: not a complete dataset; an interrupted run is in "
                           f"{staging_dir(path)}: rerun `vicdata generate` with --resume")
    name = str(name_or_path)
    if name in catalogue():
        cached = vicdata_home() / "datasets" / name
        if not (cached / "meta" / "info.json").exists():
            raise NotGenerated(name, cached)
        return cached
    raise DatasetError(f"{name_or_path}: no such directory and not a catalogue dataset "
                       f"(catalogue: {', '.join(catalogue()) or 'empty'})")


def check_complete(root: Path) -> dict:
    """info.json of a complete dataset, or a one-line error saying what is wrong."""
    staging = staging_dir(root)
    info_path = root / "meta" / "info.json"
    if not info_path.exists():
        hint = f"; an interrupted run is in {staging}: rerun `vicdata generate` with --resume" \
            if staging.exists() else ""
        raise DatasetError(f"{root}: meta/info.json is missing, not a complete dataset{hint}")
    info = documents.load_mapping(info_path, DatasetError, "dataset info")
    problems = validate(root, deep=False)
    if problems:
        raise DatasetError(f"{root}: {problems[0]} ({len(problems)} problem(s); "
                           f"`vicdata validate {root}` lists them)")
    return info


PROVENANCE_SECTIONS = {"splits": dict, "pipeline": dict, "generate": dict, "sim": dict, "episodes": list}
"""The sections of ``meta/vicdata.json`` readers rely on, and the type each has where present."""


def read_provenance(root: str | Path) -> dict | None:
    """A dataset's ``meta/vicdata.json`` (None without one), checked as far as readers rely on it:
    a mapping whose sections have their types, splits lists of episode indices and episodes
    mappings; anything else is a one-line error naming the file."""
    path = Path(root) / "meta" / "vicdata.json"
    if not path.exists():
        return None
    prov = documents.load_mapping(path, DatasetError, "dataset provenance")
    for key, tp in PROVENANCE_SECTIONS.items():
        if key in prov and not isinstance(prov[key], tp):
            raise DatasetError(f"{path}: {key}: expected {documents.describe(tp)}, got {documents.kind(prov[key])}")
    for name, eps in prov.get("splits", {}).items():
        if not isinstance(eps, list) or not all(isinstance(e, int) and not isinstance(e, bool) and e >= 0 for e in eps):
            raise DatasetError(f"{path}: splits.{name}: expected a list of episode indices, got {eps!r:.60}")
    for i, ep in enumerate(prov.get("episodes", [])):
        if not isinstance(ep, dict):
            raise DatasetError(f"{path}: episodes[{i}]: expected a mapping, got {documents.kind(ep)}")
    return prov


class VicDataset(torch.utils.data.Dataset):
    """Frames of the selected episodes, memory-mapped: opening costs memory independent of the
    dataset's length, and only the columns asked for (``columns=``) are ever read.

    Each column is converted once from the dataset's parquet files into a contiguous column file
    (``.npy``) in ``$VICDATA_HOME/cache/frames/`` — the way HuggingFace ``datasets`` keeps a
    memory-mapped Arrow cache beside the parquet it was given — streaming one parquet batch at a
    time, so converting needs no more memory than a batch either. Later opens map the files
    without reading them; the operating system pages in what is touched.

    ``ds[i]`` -> dict of tensors (works with a torch ``DataLoader``); ``ds.batch(idx)`` -> the
    same for many frames at once (one gather per column; what training loops use);
    ``ds.numpy(c)`` -> the selected frames of a column (a read-only view for ``split="all"``, a
    copy of the selected episodes otherwise); ``ds.episode_slices()`` -> each episode's frames in
    that array; ``ds.hf_dataset`` -> the underlying HuggingFace ``datasets.Dataset``;
    ``ds.to_lerobot()`` -> the real ``LeRobotDataset`` on the same episodes."""

    def __init__(self, root: Path, info: dict, episodes: list[int], columns: list[str] | None = None):
        self.root, self.info, self.episodes = Path(root), info, list(episodes)
        self.features = info["features"]
        self.fps = info["fps"]
        self.provenance = read_provenance(self.root)
        if self.provenance is None:            # rewritten by another tool: what is still true
            self.provenance = recover(self.root, info)
        wanted = list(self.features) if columns is None else list(columns)
        unknown = [c for c in wanted if c not in self.features]
        if unknown:
            raise DatasetError(f"{root}: no feature(s) {unknown} (available: {sorted(self.features)})")
        self.columns = wanted
        ranges = episode_ranges(self.root)
        missing = [e for e in self.episodes if e not in ranges]
        if missing:
            raise DatasetError(f"{root}: meta/episodes has no episode(s) {missing[:3]}")
        # the selected episodes, in order: where each starts in the files and in this selection
        self._start = np.array([ranges[e][0] for e in self.episodes], dtype=np.int64)
        self._length = np.array([ranges[e][1] - ranges[e][0] for e in self.episodes], dtype=np.int64)
        self._offset = np.concatenate([[0], np.cumsum(self._length)]).astype(np.int64)
        self._contiguous = bool(len(self.episodes)) and bool(np.all(self._start[1:] == self._start[:-1] + self._length[:-1]))
        self._files = frame_files(self.root)
        self._maps: dict[str, np.ndarray] = {}

    def column(self, name: str) -> np.ndarray:
        """Every frame of the dataset's column ``name`` (all episodes, file order): a read-only
        memory map."""
        if name not in self.columns:
            raise DatasetError(f"{self.root}: column {name!r} was not loaded (columns={self.columns})")
        if name not in self._maps:
            self._maps[name] = column_map(self.root, self._files, name, self.features[name], self.info)
        return self._maps[name]

    def __len__(self) -> int:
        return int(self._offset[-1])

    def positions(self, indices) -> np.ndarray:
        """Positions in the files of frames ``indices`` of this selection."""
        idx = np.asarray(indices, dtype=np.int64)
        n = len(self)
        if idx.size and (idx.min() < -n or idx.max() >= n):
            raise IndexError(f"frame index out of range for {n} frames")
        idx = np.where(idx < 0, idx + n, idx)
        ep = np.searchsorted(self._offset, idx, side="right") - 1
        return self._start[ep] + (idx - self._offset[ep])

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        pos = int(self.positions([i])[0])
        return {c: torch.from_numpy(np.array(self.column(c)[pos])) for c in self.columns}

    def batch(self, indices) -> dict[str, torch.Tensor]:
        pos = self.positions(indices)
        return {c: torch.from_numpy(np.asarray(self.column(c)[pos])) for c in self.columns}

    def numpy(self, column: str) -> np.ndarray:
        """The selected frames of ``column`` (N, D): a read-only view where the selection is one
        run of episodes (``split="all"``), else a copy of the selected episodes."""
        mm = self.column(column)
        if self._contiguous:
            return mm[self._start[0]:self._start[0] + len(self)]
        return np.concatenate([mm[a:a + n] for a, n in zip(self._start, self._length)]) if len(self._start) \
            else mm[:0]

    def episode_frames(self, episode: int, columns=None) -> dict[str, np.ndarray]:
        """One selected episode's frames, column by column: read-only views of the mapped files."""
        k = self.episodes.index(episode)
        a, n = int(self._start[k]), int(self._length[k])
        return {c: self.column(c)[a:a + n] for c in (self.columns if columns is None else columns)}

    @property
    def episode_index(self) -> np.ndarray:
        return np.repeat(np.asarray(self.episodes, dtype=np.int64), self._length)

    def episode_slices(self) -> dict[int, slice]:
        """Frames of each selected episode in :meth:`numpy`'s arrays (contiguous, in episode order)."""
        return {int(e): slice(int(a), int(a + n)) for e, a, n in zip(self.episodes, self._offset, self._length)}

    @property
    def hf_dataset(self):
        datasets = require("datasets", "VicDataset.hf_dataset")
        files = [str(p) for p in sorted((self.root / "data").glob("chunk-*/file-*.parquet"))]
        ds = datasets.load_dataset("parquet", data_files=files, split="train")
        keep = set(self.episodes)
        return ds.filter(lambda e: e in keep, input_columns="episode_index") if \
            len(keep) < self.info["total_episodes"] else ds

    def to_lerobot(self, **kwargs):
        LeRobotDataset = require("lerobot.datasets.lerobot_dataset", "VicDataset.to_lerobot").LeRobotDataset
        return LeRobotDataset(f"local/{self.root.name}", root=self.root, episodes=self.episodes, **kwargs)

    @property
    def stats(self) -> dict:
        return documents.load_mapping(self.root / "meta" / "stats.json", DatasetError, "dataset statistics")


def frame_files(root: Path) -> list[Path]:
    files = sorted((Path(root) / "data").glob("chunk-*/file-*.parquet"))
    if not files:
        raise DatasetError(f"{root}: no data files (data/chunk-*/file-*.parquet)")
    return files


def cache_dir() -> Path:
    return vicdata_home() / "cache" / "frames"


def _cache_key(root: Path, files: list[Path]) -> str:

    h = hashlib.sha256(str(Path(root).resolve()).encode())
    for f in files + [Path(root) / "meta" / "info.json"]:
        st = f.stat()
        h.update(f"{f.name}:{st.st_size}:{st.st_mtime_ns}".encode())
    return h.hexdigest()[:20]


def column_map(root: Path, files: list[Path], name: str, feature: dict, info: dict) -> np.ndarray:
    """The memory-mapped column file of ``name``, converted from the parquet files on first use
    (streamed one batch at a time, written beside and renamed into place when complete). A
    changed data file (size or time) gets a new cache entry; a damaged entry is rebuilt; where
    the cache cannot be written (full, read-only) the column is read without it, with one warning."""
    dtype = {"float32": np.float32, "float64": np.float64, "int64": np.int64, "bool": np.bool_}.get(feature["dtype"])
    if dtype is None:
        raise DatasetError(f"{root}: column {name!r} has dtype {feature['dtype']!r}; frames load "
                           "float32, float64, int64 and bool columns")
    width = int(np.prod(feature.get("shape") or [1]))
    total = int(info["total_frames"])
    folder = cache_dir() / _cache_key(root, files)
    path = folder / (name.replace("/", "_") + ".npy")
    if path.exists():
        try:
            cached = np.load(path, mmap_mode="r")
            if cached.shape == (total, width) and cached.dtype == dtype:
                return cached
        except (ValueError, OSError, EOFError):
            pass                                   # damaged: built again below
        try:
            path.unlink()
        except OSError:
            pass
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        out = np.lib.format.open_memmap(tmp, mode="w+", dtype=dtype, shape=(total, width))
        with open(tmp, "r+b") as fh:           # claim the space now: a full disk is an error here,
            os.posix_fallocate(fh.fileno(), 0, os.path.getsize(tmp))    # not a SIGBUS in a mapped write
    except OSError as exc:
        out = None
        tmp.unlink(missing_ok=True)
        return _uncached(root, files, name, dtype, total, width, exc)
    try:
        _convert(files, name, out, total)
        out.flush()
        del out
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        return _uncached(root, files, name, dtype, total, width, exc)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return np.load(path, mmap_mode="r")


_WARNED: set[str] = set()


def _uncached(root: Path, files: list[Path], name: str, dtype, total: int, width: int, exc: OSError) -> np.ndarray:
    """The column read into memory, for a cache that cannot be written (warned once per cache)."""
    where = str(cache_dir())
    if where not in _WARNED:
        _WARNED.add(where)
        warnings.warn(f"{where}: the column cache cannot be written ({exc.strerror or exc}); reading {root} "
                      "without it (in memory)", stacklevel=3)
    out = np.empty((total, width), dtype=dtype)
    _convert(files, name, out, total)
    return out


def _convert(files: list[Path], name: str, out: np.ndarray, total: int) -> None:
    at = 0
    for f in files:
        try:
            reader = pq.ParquetFile(f)
            for batch in reader.iter_batches(columns=[name], batch_size=65_536):
                block = column_matrix(pa.Table.from_batches([batch]), name)
                if at + len(block) > total:
                    raise DatasetError(f"{f}: more frames than meta/info.json's total_frames {total}")
                out[at:at + len(block)] = block.reshape(len(block), out.shape[1])
                at += len(block)
        except DatasetError:
            raise
        except Exception as exc:  # noqa: BLE001 - any reader failure is a damaged file
            raise DatasetError(f"{f}: cannot be read ({type(exc).__name__}: {str(exc).splitlines()[0]})") from None
    if at != total:
        raise DatasetError(f"{files[0].parent.parent.parent}: the data files hold {at} frames, meta/info.json "
                           f"says total_frames {total}")


def load_dataset(name_or_path: str | Path, split: str = "train", columns: list[str] | None = None) -> VicDataset:
    """Load a dataset by catalogue name or path; see the module docstring."""
    root = resolve(name_or_path)
    info = check_complete(root)
    splits = (read_provenance(root) or {}).get("splits") or make_splits(info["total_episodes"], 0)
    episodes = select_episodes(split, splits, info["total_episodes"])
    return VicDataset(root, info, episodes, columns)
