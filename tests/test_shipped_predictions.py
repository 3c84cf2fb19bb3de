"""Every committed student predicts what it predicted when its hash was recorded (a refactor
of the feature engine, the catalogue or the model loader must not move a single bit)."""
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from vicdata.policies.student import Student

ROOT = Path(__file__).resolve().parents[1]
HASHES = json.loads((ROOT / "tests" / "data" / "student_predictions.json").read_text())


def stream(steps=300, batch=2, seed=0):
    rng = np.random.default_rng(seed)
    keys = {"angular_velocity": 3, "attitude_error": 3, "position_error": 3, "linear_velocity": 3, "wrench": 6,
            "imu_accel": 3, "imu_gyro": 3, "attitude_rpy": 3, "gains": 2}
    for k in range(steps):
        obs = {key: rng.normal(size=(batch, n)) * 0.1 for key, n in keys.items()}
        obs["wrench"][:, 2] -= 3.0
        q = np.c_[np.ones(batch), rng.normal(size=(batch, 3)) * 0.02]
        obs["quaternion"] = q / np.linalg.norm(q, axis=1, keepdims=True)
        obs["time"] = np.full((batch, 1), 0.01 * k)
        yield obs


def test_every_committed_model_has_a_recorded_hash():
    dirs = {str(p.parent.relative_to(ROOT)) for p in
            [*ROOT.glob("models/*/config.json"), *ROOT.glob("research/candidates/*/config.json")]}
    assert dirs == set(HASHES)


@pytest.mark.parametrize("model", sorted(HASHES))
def test_committed_students_predict_bit_identically(model):
    student = Student.from_pretrained(ROOT / model)
    acts = np.stack([student.act(o) for o in stream()])
    assert acts.shape == (300, 2, 2) and np.isfinite(acts).all()
    assert hashlib.sha256(np.ascontiguousarray(acts, dtype=np.float64).tobytes()).hexdigest() == HASHES[model]
