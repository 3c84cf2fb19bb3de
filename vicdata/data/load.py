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

import json
import os
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import torch
import yaml

from vicdata.data.lerobot_v3 import column_matrix
from vicdata.data.publish import staging_dir
from vicdata.data.splits import make_splits, select_episodes
from vicdata.errors import VicdataError


class DatasetError(VicdataError):
    """A dataset that cannot be found, is incomplete or does not match the format."""


def vicdata_home() -> Path:
    return Path(os.environ.get("VICDATA_HOME", Path.home() / ".cache" / "vicdata"))


def catalogue_dir() -> Path:
    """The ``datasets/`` catalogue: ``$VICDATA_CATALOGUE`` or the one beside the package."""
    env = os.environ.get("VICDATA_CATALOGUE")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "datasets"


def catalogue() -> dict[str, Path]:
    root = catalogue_dir()
    if not root.is_dir():
        return {}
    return {p.name: p for p in sorted(root.iterdir()) if (p / "recipe.yaml").is_file()}


def read_recipe(name: str) -> dict:
    entries = catalogue()
    if name not in entries:
        raise DatasetError(f"recipe {name!r}: not in the catalogue {catalogue_dir()} "
                           f"(available: {', '.join(entries) or 'none'})")
    path = entries[name] / "recipe.yaml"
    try:
        recipe = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise DatasetError(f"{path}: not valid YAML: {str(exc).splitlines()[0]}") from None
    if not isinstance(recipe, dict) or "generate" not in recipe:
        raise DatasetError(f"{path}: expected a mapping with a 'generate' section")
    return recipe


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
            raise DatasetError(f"dataset {name!r} is in the catalogue but not generated yet: "
                               f"run `vicdata generate --recipe {name}` (writes {cached})")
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
    try:
        info = json.loads(info_path.read_text())
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{info_path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    from vicdata.data.validate import validate
    problems = validate(root, deep=False)
    if problems:
        raise DatasetError(f"{root}: {problems[0]} ({len(problems)} problem(s); "
                           f"`vicdata validate {root}` lists them)")
    return info


class VicDataset(torch.utils.data.Dataset):
    """Frames of the selected episodes, held as numpy arrays (float32 vectors).

    ``ds[i]`` -> dict of tensors (works with a torch ``DataLoader``); ``ds.batch(idx)`` ->
    the same for many frames at once (vectorised; what training loops use);
    ``ds.hf_dataset`` -> the underlying HuggingFace ``datasets.Dataset``;
    ``ds.to_lerobot()`` -> the real ``LeRobotDataset`` on the same episodes."""

    def __init__(self, root: Path, info: dict, episodes: list[int], columns: list[str] | None = None):
        self.root, self.info, self.episodes = Path(root), info, list(episodes)
        self.features = info["features"]
        self.fps = info["fps"]
        meta_path = self.root / "meta" / "vicdata.json"
        self.provenance = json.loads(meta_path.read_text()) if meta_path.exists() else None
        wanted = list(self.features) if columns is None else list(columns)
        unknown = [c for c in wanted if c not in self.features]
        if unknown:
            raise DatasetError(f"{root}: no feature(s) {unknown} (available: {sorted(self.features)})")
        files = sorted((self.root / "data").glob("chunk-*/file-*.parquet"))
        keep = set(self.episodes)
        parts: dict[str, list[np.ndarray]] = {c: [] for c in wanted}
        ep_col = []
        for f in files:
            try:
                table = pq.read_table(f, columns=sorted(set(wanted) | {"episode_index"}))
            except Exception as exc:  # noqa: BLE001 - any reader failure is a damaged file
                raise DatasetError(f"{f}: cannot be read ({type(exc).__name__}: {str(exc).splitlines()[0]})") from None
            epi = table.column("episode_index").to_numpy()
            mask = np.isin(epi, list(keep))
            if not mask.any():
                continue
            ep_col.append(epi[mask])
            for c in wanted:
                parts[c].append(column_matrix(table, c)[mask])
        self.columns = wanted
        self.arrays = {c: (np.concatenate(parts[c]) if parts[c] else np.zeros((0, 1))) for c in wanted}
        for c in wanted:
            if self.features[c]["dtype"] == "float32":
                self.arrays[c] = self.arrays[c].astype(np.float32, copy=False)
        self.episode_index = np.concatenate(ep_col) if ep_col else np.zeros(0, dtype=np.int64)
        self._tensors = {c: torch.from_numpy(np.ascontiguousarray(a)) for c, a in self.arrays.items()}

    def __len__(self) -> int:
        return len(self.episode_index)

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        return {c: t[i] for c, t in self._tensors.items()}

    def batch(self, indices) -> dict[str, torch.Tensor]:
        idx = torch.as_tensor(indices, dtype=torch.long)
        return {c: t[idx] for c, t in self._tensors.items()}

    def numpy(self, column: str) -> np.ndarray:
        return self.arrays[column]

    def episode_slices(self) -> dict[int, slice]:
        """Frames of each selected episode (contiguous, in episode order)."""
        out, start = {}, 0
        ids, counts = np.unique(self.episode_index, return_counts=True)
        for e, c in zip(ids, counts):
            out[int(e)] = slice(start, start + int(c))
            start += int(c)
        return out

    @property
    def hf_dataset(self):
        import datasets
        files = [str(p) for p in sorted((self.root / "data").glob("chunk-*/file-*.parquet"))]
        ds = datasets.load_dataset("parquet", data_files=files, split="train")
        keep = set(self.episodes)
        return ds.filter(lambda e: e in keep, input_columns="episode_index") if \
            len(keep) < self.info["total_episodes"] else ds

    def to_lerobot(self, **kwargs):
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
        return LeRobotDataset(f"local/{self.root.name}", root=self.root, episodes=self.episodes, **kwargs)

    @property
    def stats(self) -> dict:
        return json.loads((self.root / "meta" / "stats.json").read_text())


def load_dataset(name_or_path: str | Path, split: str = "train", columns: list[str] | None = None) -> VicDataset:
    """Load a dataset by catalogue name or path; see the module docstring."""
    root = resolve(name_or_path)
    info = check_complete(root)
    meta_path = root / "meta" / "vicdata.json"
    if meta_path.exists():
        splits = json.loads(meta_path.read_text())["splits"]
    else:
        splits = make_splits(info["total_episodes"], 0)
    episodes = select_episodes(split, splits, info["total_episodes"])
    return VicDataset(root, info, episodes, columns)
