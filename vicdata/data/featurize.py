"""``vicdata featurize``: recompute ``observation.state`` of any dataset with another pipeline,
and ``observation.environment_state`` (LeRobot's non-image observation, the fixed
``environment-state`` set) from the same raw signals — e.g. to give a dataset written before
it existed what LeRobot's ACT and diffusion policies read. ``slim=True`` writes only what a
LeRobot policy trains on (:data:`SLIM`): LeRobot's loader reads every column of every sampled
frame, so a copy without the raw signals trains several times faster; vicdata still knows it
(its ``meta/vicdata.json`` names the pipeline and the source), but it cannot be featurized again."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from vicdata import outputs
from vicdata.data.lerobot_v3 import DEFAULT_FEATURES, DatasetFiles, column_matrix
from vicdata.data.load import check_complete, read_provenance
from vicdata.data.publish import staged_dataset
from vicdata.data.schema import ENV_STATE, env_state_feature, env_state_pipeline, signal_columns
from vicdata.data.provenance import SOURCE
from vicdata.errors import VicdataError
from vicdata.features.pipeline import FeaturePipeline
from vicdata.data.splits import make_splits

SLIM = ("observation.state", ENV_STATE, "action", SOURCE)
"""The columns of a slim copy (beside LeRobot's index columns): the policy inputs, the teacher's
gains and the per-frame provenance where the source has it."""


def episode_signals(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Dataset columns of one episode -> the observation-keyed signals the pipeline reads."""
    keys = signal_columns()
    return {keys[c]: v for c, v in columns.items() if c in keys}


def featurize(src: str | Path, pipeline: FeaturePipeline, out: str | Path, overwrite: bool = False,
              slim: bool = False, splits: tuple[str, ...] | None = None) -> Path:
    """Write ``out``: ``src`` with ``observation.state`` from ``pipeline`` and the environment
    state recomputed; ``slim`` keeps only :data:`SLIM`; ``splits`` (e.g. ``("train",
    "validation")``) keeps only those splits' episodes, renumbered from 0 in their order (the
    provenance maps them back: ``episodes[i].source_index``) — a training copy for tools that
    cannot filter episodes themselves."""
    src, out = Path(src), Path(out)
    info = check_complete(src)
    outputs.claim(out, "dataset", overwrite, inputs=[src])
    feats = {k: v for k, v in info["features"].items() if k not in DEFAULT_FEATURES}
    needed = [f"observation.{k}" for k in pipeline.sources]
    lacking = [c for c in needed if c not in feats]
    if lacking:
        raise VicdataError(f"{src}: pipeline {pipeline.spec['name']} needs {lacking}, which the dataset "
                           f"lacks (available: {sorted(feats)})")
    feats["observation.state"] = {"dtype": "float32", "shape": [len(pipeline.names)], "names": pipeline.names}
    prov = read_provenance(src) or {}
    # the tool parameters the dataset was projected with (its own pipeline's), else the simulated tool's
    env_pipe = env_state_pipeline((prov.get("pipeline") or {}).get("contact") or pipeline.spec.get("contact"), info["fps"])
    with_env = all(f"observation.{k}" in feats for k in env_pipe.sources)
    if with_env:
        feats[ENV_STATE] = env_state_feature()
    else:
        feats.pop(ENV_STATE, None)               # what it would be computed from is not there
    derived = ("observation.state", ENV_STATE)
    keep = _kept_episodes(src, prov, splits, info["total_episodes"])
    if slim and not with_env:
        raise VicdataError(f"{src}: a slim copy carries {ENV_STATE}, but the signals it is computed from "
                           f"({[f'observation.{k}' for k in env_pipe.sources]}) are not all in the dataset")
    written = {k: v for k, v in feats.items() if k in SLIM} if slim else feats
    ep_meta = pq.read_table(sorted((src / "meta" / "episodes").glob("chunk-*/file-*.parquet"))[0],
                            columns=["episode_index", "tasks"]).to_pylist()
    with staged_dataset(out) as final:
        files = DatasetFiles(final, written, fps=info["fps"], robot_type=info.get("robot_type"))
        for path in sorted((src / "data").glob("chunk-*/file-*.parquet")):
            table = pq.read_table(path)
            epi = table.column("episode_index").to_numpy()
            cols_all = {c: column_matrix(table, c) for c in feats if c not in derived}
            for e in np.unique(epi):
                if int(e) not in keep:
                    continue
                m = epi == e
                cols = {c: v[m] for c, v in cols_all.items()}
                signals = episode_signals(cols)
                cols["observation.state"] = pipeline.transform(signals)
                if with_env:
                    cols[ENV_STATE] = env_pipe.transform(signals)
                files.add_episode({c: v for c, v in cols.items() if c in written}, task=ep_meta[int(e)]["tasks"][0])
        files.finish()
        prov.update({"pipeline": pipeline.to_dict(), "featurized_from": str(src.resolve())})
        if slim:
            prov["slim"] = sorted(written)           # the raw signals are not in this copy
        prov.setdefault("splits", None)
        if prov["splits"] is None:
            prov["splits"] = make_splits(info["total_episodes"], 0)
        if splits is not None:                       # the kept episodes, renumbered in their order
            new = {old: i for i, old in enumerate(sorted(keep))}
            prov["splits"] = {k: [new[e] for e in v if e in new] for k, v in prov["splits"].items()}
            if isinstance(prov.get("episodes"), list):
                prov["episodes"] = [{**ep, "index": new[ep["index"]], "source_index": ep["index"]}
                                    for ep in prov["episodes"] if ep.get("index") in new]
            prov["kept_splits"] = list(splits)
        (final / "meta" / "vicdata.json").write_text(json.dumps(prov, indent=1, sort_keys=True))
    return out


def _kept_episodes(src: Path, prov: dict, splits, total: int) -> set[int]:
    if splits is None:
        return set(range(total))
    have = prov.get("splits") or {}
    unknown = [s for s in splits if s not in have]
    if unknown:
        raise VicdataError(f"{src / 'meta' / 'vicdata.json'}: no split {unknown} (it has {sorted(have) or 'none'})")
    return {int(e) for s in splits for e in have[s]}
