"""A LeRobot policy checkpoint in vicdata's closed loop: ``--policy lerobot:CHECKPOINT_DIR``.

``CHECKPOINT_DIR`` is a pretrained-model directory as ``lerobot-train`` writes it
(``outputs/.../checkpoints/NNNNNN/pretrained_model``: ``config.json``, ``model.safetensors``,
the pre/post-processor pipelines, ``train_config.json``). Each control step builds the inputs
the policy declares (``config.json`` ``input_features``) from the episode's observations the
way its training dataset stored them — ``observation.state`` by that dataset's feature pipeline
(its ``meta/vicdata.json``), ``observation.environment_state`` by the fixed
``environment-state`` set, every other ``observation.<signal>`` as the raw signal — runs
LeRobot's own pre-processor, ``select_action`` (with the policy's own action chunking) and
post-processor, and returns the gains clipped to [0, 1]. The simulator's safety layer (gain
low-pass and slew limit) then applies to them as to every policy.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vicdata import documents
from vicdata.policies.base import PolicyError
from vicdata.data.schema import ENV_STATE, env_state_pipeline
from vicdata.features.pipeline import FeaturePipeline
from vicdata.data.load import read_provenance
from vicdata.data.provenance import recover
import torch
from vicdata.extras import require

PREFIX = "lerobot:"


def lerobot_label(directory: str | Path) -> str:
    """``lerobot TYPE (RUN)``: the policy type and the training run's output directory
    (``RUN/checkpoints/NNNNNN/pretrained_model``), or the directory's own name."""
    d = Path(directory)
    try:
        kind = documents.load_mapping(d / "config.json", PolicyError).get("type", "policy")
    except PolicyError:
        kind = "policy"
    return f"lerobot {kind} ({d.parent.parent.parent.name if d.name == 'pretrained_model' else d.name})"


def _read(path: Path, what: str) -> dict:
    if not path.exists():
        raise PolicyError(f"{path}: missing ({what}); a LeRobot pretrained_model directory holds config.json, "
                          "model.safetensors, train_config.json and the processor files")
    return documents.load_mapping(path, PolicyError, what)


class LeRobotPolicy:
    """A LeRobot ``PreTrainedPolicy`` with its processors, as a vicdata policy (``act``)."""

    def __init__(self, directory: str | Path):

        self.directory = Path(directory)
        if not self.directory.is_dir():
            raise PolicyError(f"policy {PREFIX}{directory}: not a directory")
        config = _read(self.directory / "config.json", "the policy's config")
        train = _read(self.directory / "train_config.json", "the training run's config, which names its dataset")
        self.type = config.get("type", "?")
        self.name = lerobot_label(self.directory)
        root = (train.get("dataset") or {}).get("root")
        prov = read_provenance(root) if isinstance(root, str) and root else None
        if prov is None and isinstance(root, str) and root and (Path(root) / "meta" / "info.json").is_file():
            # a copy LeRobot's tools rewrote (e.g. a slim training copy): the provenance they dropped
            prov = recover(Path(root), documents.load_mapping(Path(root) / "meta" / "info.json", PolicyError,
                                                              "dataset info"))
        if not prov or "pipeline" not in prov:
            raise PolicyError(f"{self.directory / 'train_config.json'}: its dataset.root {root!r} holds no vicdata "
                              "provenance here (meta/vicdata.json, or a vicdata.source column whose run is in this "
                              "machine's registry); vicdata needs the feature pipeline the training data used")
        fps = float(prov.get("sim", {}).get("task", {}).get("control_hz", 100.0))
        self.pipeline = FeaturePipeline(prov["pipeline"], fps)
        self.env_pipeline = env_state_pipeline(prov["pipeline"].get("contact"), fps)
        self.inputs = {}
        for key, feat in (config.get("input_features") or {}).items():
            shape = list(feat.get("shape") or [])
            if key == "observation.state":
                self.inputs[key] = ("state", len(self.pipeline.names))
            elif key == ENV_STATE:
                self.inputs[key] = ("env", len(self.env_pipeline.names))
            elif key.startswith("observation."):
                self.inputs[key] = ("raw", int(np.prod(shape)))
            else:
                raise PolicyError(f"{self.directory / 'config.json'}: input {key!r} is not a vicdata observation")
            if [self.inputs[key][1]] != shape:
                raise PolicyError(f"{self.directory / 'config.json'}: input {key!r} has shape {shape}, but "
                                  f"vicdata builds {self.inputs[key][1]} values for it (from {root})")
        out = (config.get("output_features") or {}).get("action", {}).get("shape")
        if out != [2]:
            raise PolicyError(f"{self.directory / 'config.json'}: action shape {out}, expected [2] (k_l, k_a)")
        self._load()
        self._state = self._env = None
        self._batch = None

    def _load(self):
        require("lerobot", "a lerobot: policy")
        from lerobot.configs.policies import PreTrainedConfig
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors

        try:
            cfg = PreTrainedConfig.from_pretrained(self.directory)
            cfg.device = "cpu"
            self.policy = get_policy_class(cfg.type).from_pretrained(self.directory, config=cfg)
            self.pre, self.post = make_pre_post_processors(
                cfg, pretrained_path=str(self.directory),
                preprocessor_overrides={"device_processor": {"device": "cpu"}})
        except PolicyError:
            raise
        except Exception as exc:  # noqa: BLE001 - any LeRobot failure to load is a bad checkpoint
            raise PolicyError(f"{self.directory}: LeRobot cannot load this checkpoint "
                              f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})") from None
        self.policy.eval()
        self._torch = torch

    def __getstate__(self):                     # sent to worker processes / Ray by its directory
        return {"directory": str(self.directory)}

    def __setstate__(self, state):
        self.__init__(state["directory"])

    def act(self, observation: dict) -> np.ndarray:
        torch = self._torch
        t = np.asarray(observation["time"])
        b = t.shape[0]
        if self._state is None or self._batch != b or float(t[0, 0]) == 0.0:   # a new batch of episodes
            self.policy.reset()
            self._state, self._env, self._batch = self.pipeline.start(), self.env_pipeline.start(), b
        feats = {"state": self.pipeline.step(observation, self._state),
                 "env": self.env_pipeline.step(observation, self._env)}
        batch = {}
        for key, (kind, n) in self.inputs.items():
            value = feats[kind] if kind != "raw" else np.asarray(observation[key[len("observation."):]]).reshape(b, n)
            batch[key] = torch.as_tensor(np.asarray(value, dtype=np.float32))
        with torch.inference_mode():
            action = self.post(self.policy.select_action(self.pre(batch)))
        return np.clip(np.asarray(action.detach().cpu().numpy(), dtype=np.float64).reshape(b, 2), 0.0, 1.0)
