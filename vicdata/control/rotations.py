"""Batch-first rotation helpers. Quaternions are MuJoCo's (w, x, y, z).

Written with few, large numpy operations: at a batch of one the cost of a numpy
call (microseconds) dominates, so each function is a handful of vectorised ops.
"""
from __future__ import annotations

import numpy as np

# R (row-major, 9) = C @ [ww, xx, yy, zz, wx, wy, wz, xy, xz, yz]
_I = np.array([0, 1, 2, 3, 0, 0, 0, 1, 1, 2])
_J = np.array([0, 1, 2, 3, 1, 2, 3, 2, 3, 3])
_C = np.zeros((10, 9))
for (_r, _c, _coef) in [
    (0, 0, 1), (1, 0, 1), (2, 0, -1), (3, 0, -1),            # R00 = ww + xx - yy - zz
    (7, 1, 2), (6, 1, -2), (8, 2, 2), (5, 2, 2),              # R01 = 2(xy - wz), R02 = 2(xz + wy)
    (7, 3, 2), (6, 3, 2),                                      # R10 = 2(xy + wz)
    (0, 4, 1), (1, 4, -1), (2, 4, 1), (3, 4, -1),             # R11 = ww - xx + yy - zz
    (9, 5, 2), (4, 5, -2),                                     # R12 = 2(yz - wx)
    (8, 6, 2), (5, 6, -2), (9, 7, 2), (4, 7, 2),              # R20 = 2(xz - wy), R21 = 2(yz + wx)
    (0, 8, 1), (1, 8, -1), (2, 8, -1), (3, 8, 1),             # R22 = ww - xx - yy + zz
]:
    _C[_r, _c] = _coef


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """(B, 4) unit quaternions -> (B, 3, 3) rotation matrices (body -> world)."""
    return ((q[:, _I] * q[:, _J]) @ _C).reshape(-1, 3, 3)


def quat_to_rotvec(q: np.ndarray) -> np.ndarray:
    """(B, 4) unit quaternions -> (B, 3) rotation vectors (axis * angle, angle in [0, pi])."""
    w, v = q[:, :1], q[:, 1:]
    n = np.sqrt((v * v).sum(-1, keepdims=True))
    # 2 atan2(|v|, |w|) / |v| -> 2 / |w| as |v| -> 0; at v = 0 the product below is 0 anyway
    scale = 2.0 * np.arctan2(n, np.abs(w)) / np.maximum(n, 1e-300)
    return v * np.where(w < 0, -scale, scale)


def euler_to_quat(rpy: np.ndarray) -> np.ndarray:
    """(B, 3) roll, pitch, yaw [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)) -> (B, 4)."""
    r, p, y = (0.5 * rpy[..., i] for i in range(3))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], -1)


def mat_to_euler(R: np.ndarray) -> np.ndarray:
    """(B, 3, 3) -> (B, 3) roll, pitch, yaw [rad] for R = Rz(yaw) Ry(pitch) Rx(roll)."""
    out = np.empty((R.shape[0], 3))
    out[:, 0] = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    out[:, 1] = np.arcsin(np.minimum(np.maximum(-R[:, 2, 0], -1.0), 1.0))
    out[:, 2] = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    return out


def rotate(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R (B,3,3) @ v (B,3)."""
    return (R @ v[:, :, None])[:, :, 0]


_YZX = np.array([1, 2, 0])
_ZXY = np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (B, 3) arrays (cheaper than np.cross for small batches)."""
    return a[:, _YZX] * b[:, _ZXY] - a[:, _ZXY] * b[:, _YZX]


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (B, 4) w-x-y-z quaternions (rows broadcast): R(a b) = R(a) R(b)."""
    a, b = np.broadcast_arrays(np.atleast_2d(a), np.atleast_2d(b))
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], -1)


def quat_conj(q: np.ndarray) -> np.ndarray:
    """The inverse rotation of unit quaternions (B, 4)."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def rpy_deg_to_mat(rpy_deg) -> np.ndarray:
    """One (3, 3) rotation R = Rz(yaw) Ry(pitch) Rx(roll) from roll, pitch, yaw in degrees."""
    return quat_to_mat(euler_to_quat(np.deg2rad(np.asarray(rpy_deg, dtype=float))[None]))[0]
