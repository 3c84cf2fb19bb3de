"""``vicdata featurize``: recompute ``observation.state`` of any dataset with another pipeline,
and ``observation.environment_state`` (LeRobot's non-image observation, the fixed
``environment-state`` set) from the same raw signals — e.g. to give a dataset written before
it existed what LeRobot's ACT and diffusion policies read."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from vicdata.data.lerobot_v3 import DEFAULT_FEATURES, DatasetFiles, column_matrix
from vicdata.data.load import check_complete
from vicdata.data.publish import publish, staging_dir
from vicdata.data.schema import ENV_STATE, env_state_feature, env_state_pipeline, signal_columns
from vicdata.errors import VicdataError
from vicdata.features.pipeline import FeaturePipeline


def episode_signals(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Dataset columns of one episode -> the observation-keyed signals the pipeline reads."""
    keys = signal_columns()
    return {keys[c]: v for c, v in columns.items() if c in keys}


def featurize(src: str | Path, pipeline: FeaturePipeline, out: str | Path, overwrite: bool = False) -> Path:
    src, out = Path(src), Path(out)
    info = check_complete(src)
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise VicdataError(f"{out}: not empty; pass --overwrite to replace it")
    if out.resolve() == src.resolve():
        raise VicdataError(f"{out}: must differ from the source dataset")
    feats = {k: v for k, v in info["features"].items() if k not in DEFAULT_FEATURES}
    needed = [f"observation.{k}" for k in pipeline.sources]
    lacking = [c for c in needed if c not in feats]
    if lacking:
        raise VicdataError(f"{src}: pipeline {pipeline.spec['name']} needs {lacking}, which the dataset "
                           f"lacks (available: {sorted(feats)})")
    feats["observation.state"] = {"dtype": "float32", "shape": [len(pipeline.names)], "names": pipeline.names}
    prov_path = src / "meta" / "vicdata.json"
    prov = json.loads(prov_path.read_text()) if prov_path.exists() else {}
    # the tool parameters the dataset was projected with (its own pipeline's), else the simulated tool's
    env_pipe = env_state_pipeline((prov.get("pipeline") or {}).get("contact") or pipeline.spec.get("contact"), info["fps"])
    with_env = all(f"observation.{k}" in feats for k in env_pipe.sources)
    if with_env:
        feats[ENV_STATE] = env_state_feature()
    else:
        feats.pop(ENV_STATE, None)               # what it would be computed from is not there
    derived = ("observation.state", ENV_STATE)
    ep_meta = pq.read_table(sorted((src / "meta" / "episodes").glob("chunk-*/file-*.parquet"))[0],
                            columns=["episode_index", "tasks"]).to_pylist()
    staging = staging_dir(out)
    if staging.exists():
        shutil.rmtree(staging)
    files = DatasetFiles(staging / "dataset", feats, fps=info["fps"], robot_type=info.get("robot_type"))
    for path in sorted((src / "data").glob("chunk-*/file-*.parquet")):
        table = pq.read_table(path)
        epi = table.column("episode_index").to_numpy()
        cols_all = {c: column_matrix(table, c) for c in feats if c not in derived}
        for e in np.unique(epi):
            m = epi == e
            cols = {c: v[m] for c, v in cols_all.items()}
            signals = episode_signals(cols)
            cols["observation.state"] = pipeline.transform(signals)
            if with_env:
                cols[ENV_STATE] = env_pipe.transform(signals)
            files.add_episode(cols, task=ep_meta[int(e)]["tasks"][0])
    files.finish()
    prov.update({"pipeline": pipeline.to_dict(), "featurized_from": str(src.resolve())})
    prov.setdefault("splits", None)
    if prov["splits"] is None:
        from vicdata.data.splits import make_splits
        prov["splits"] = make_splits(info["total_episodes"], 0)
    (staging / "dataset" / "meta" / "vicdata.json").write_text(json.dumps(prov, indent=1, sort_keys=True))
    publish(staging / "dataset", out)
    shutil.rmtree(staging, ignore_errors=True)
    return out
