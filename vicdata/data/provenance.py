"""Provenance that survives other tools: where each episode came from, even after LeRobot's
``lerobot-edit-dataset`` (delete, split, merge) has rewritten a dataset without our
``meta/vicdata.json``.

Every frame a vicdata dataset writes carries ``vicdata.source`` = (dataset key, episode): the
key is a 63-bit hash of the writing run's identity (for ``generate`` its config, for ``ingest``
its logs), the episode its index in that run. LeRobot's tools copy data columns and feature
definitions, so the pair survives every edit. The writing run's full provenance is kept in a
local registry, ``$VICDATA_HOME/provenance/KEY.json``; a dataset without ``meta/vicdata.json``
but with the column gets its provenance recovered from there (:func:`recover`): per episode
what is still true (its source dataset and episode, seed, surface, randomisation, whether it
ended unstable), per source its configuration, and — only where every episode comes from
sources of one configuration — the shared ``generate``/``sim``/``pipeline`` sections that
training reads. The splits are not still true (they index the old episodes): they are drawn
again by the rule for datasets vicdata did not write. A key missing from the registry (the
dataset was made on another machine) is reported as such.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from vicdata import documents
from vicdata.data.home import vicdata_home
from vicdata.data.lerobot_v3 import episode_ranges
from vicdata.data.splits import make_splits
from vicdata.errors import VicdataError

SOURCE = "vicdata.source"
"""The per-frame column (int64 x 2): the writing run's key and the episode's index in it."""
SOURCE_FEATURE = {"dtype": "int64", "shape": [2], "names": ["dataset", "episode"]}


def dataset_key(identity: dict) -> int:
    """A run's 63-bit key: a hash of what defines its content."""
    digest = hashlib.sha256(json.dumps(identity, sort_keys=True, default=str).encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def registry_dir() -> Path:
    return vicdata_home() / "provenance"


def register(key: int, provenance: dict) -> None:
    """Keep a run's provenance under its key (atomically; the same key is the same content)."""
    folder = registry_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{key}.json"
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(provenance, sort_keys=True))
    os.replace(tmp, path)


def lookup(key: int) -> dict | None:
    try:                                   # a damaged record is a missing one: reported as not on this machine
        return documents.load_mapping(registry_dir() / f"{key}.json", what="provenance record")
    except VicdataError:
        return None


def source_columns(key: int, episode: int, frames: int) -> np.ndarray:
    return np.tile(np.array([[key, episode]], dtype=np.int64), (frames, 1))


def recover(root: Path, info: dict) -> dict | None:
    """The provenance of a dataset whose ``meta/vicdata.json`` another tool dropped (see the
    module docstring); None without a ``vicdata.source`` column."""


    if SOURCE not in info.get("features", {}):
        return None
    ranges = episode_ranges(root)
    firsts = {a: e for e, (a, _) in ranges.items()}
    source = {}
    at = 0
    for f in sorted((Path(root) / "data").glob("chunk-*/file-*.parquet")):
        col = pq.read_table(f, columns=[SOURCE]).column(SOURCE)
        n = len(col)
        for a in [a for a in firsts if at <= a < at + n]:
            source[firsts[a]] = tuple(int(v) for v in col[a - at].as_py())
        at += n
    sources, episodes, missing = {}, [], set()
    for e in sorted(ranges):
        key, src_ep = source[e]
        if key not in sources and key not in missing:
            prov = lookup(key)
            if prov is None:
                missing.add(key)
            else:
                sources[key] = prov
        entry = {"index": e, "source_dataset": str(key), "source_episode": src_ep,
                 "length": ranges[e][1] - ranges[e][0]}
        if key in sources:
            old = next((x for x in sources[key].get("episodes", []) if int(x["index"]) == src_ep), None)
            if old:
                entry.update({k: v for k, v in old.items() if k not in ("index", "length")})
        episodes.append(entry)
    out = {"format": "vicdata dataset 1 (provenance recovered: the dataset was rewritten by another tool)",
           "recovered": True, "episodes": episodes,
           "sources": {str(k): {s: p.get(s) for s in ("generate", "source", "vicdata_version", "logs") if s in p}
                       for k, p in sources.items()},
           "missing_sources": sorted(str(k) for k in missing),
           "splits": make_splits(int(info["total_episodes"]), 0)}
    configs = {json.dumps({s: p.get(s) for s in ("generate", "sim", "pipeline")}, sort_keys=True)
               for p in sources.values()}
    if len(configs) == 1 and not missing:        # one configuration behind every episode: still true
        p = next(iter(sources.values()))
        out.update({s: p[s] for s in ("generate", "sim", "pipeline") if s in p})
        if "surfaces" in p:
            out["surfaces"] = p["surfaces"]
    return out


def model_sha256(directory: str | Path) -> str:
    """SHA-256 of a model directory's ``config.json`` and ``model.safetensors`` (what defines its
    actions; ``generate.teacher_sha256`` of a dataset it labelled)."""
    files = sorted(p for p in Path(directory).iterdir() if p.name in ("config.json", "model.safetensors"))
    return hashlib.sha256(b"".join(p.read_bytes() for p in files)).hexdigest()
