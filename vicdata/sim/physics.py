"""Advancing MuJoCo by one control period, single or batched, with sensors averaged.

The force-torque and IMU readings are averaged over the physics substeps of each
control period (while sliding, MuJoCo's soft contact is active in only
a fraction of the steps; the mean force is right, the instantaneous one is not).

Both paths start every control period with a zero constraint warm-start, so a
single environment (Python substep loop) and the batched stepper (MuJoCo's
threaded ``rollout``) compute bit-identical trajectories, whatever the batch.
"""
from __future__ import annotations

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def initial_sensors(model: mujoco.MjModel, data: mujoco.MjData, qpos: np.ndarray,
                    qvel: np.ndarray, ctrl: np.ndarray) -> np.ndarray:
    """Set the state and the (hover) command; return the sensor readings there — the reading
    before the first period (with zero command the vehicle would be in free fall)."""
    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos, qvel, ctrl
    mujoco.mj_forward(model, data)
    return data.sensordata.copy()


def step_period(model: mujoco.MjModel, data: mujoco.MjData, ctrl: np.ndarray, nsub: int) -> np.ndarray:
    """Apply ``ctrl`` for ``nsub`` physics steps; return the mean sensordata over them."""
    data.ctrl[:] = ctrl
    data.qacc_warmstart[:] = 0.0
    acc = np.zeros(model.nsensordata)
    sensors, step = data.sensordata, mujoco.mj_step     # a view, valid across steps
    for _ in range(nsub):
        step(model, data)
        acc += sensors
    return acc / nsub


class BatchPhysics:
    """B independent simulations (one model each, same size signature) stepped together."""

    def __init__(self, models: list[mujoco.MjModel], qpos: np.ndarray, qvel: np.ndarray,
                 nsub: int, nthread: int = 2):
        self.models, self.nsub = models, nsub
        m = models[0]
        self.nq, self.nv = m.nq, m.nv
        self.nthread = max(0, int(nthread))
        self.pool = mj_rollout.Rollout(nthread=self.nthread)
        self.datas = [mujoco.MjData(m) for _ in range(max(1, self.nthread))]
        nstate = mujoco.mj_stateSize(m, STATE_SPEC)
        b = len(models)
        self.state = np.zeros((b, nstate))
        d = mujoco.MjData(m)
        for i in range(b):
            d.qpos[:], d.qvel[:] = qpos[i], qvel[i]
            d.time = 0.0
            mujoco.mj_getState(models[i], d, self.state[i], STATE_SPEC)
        self._ctrl = np.zeros((b, nsub, m.nu))
        self._out = np.zeros((b, nsub, nstate))
        self._sens = np.zeros((b, nsub, m.nsensordata))
        self._warm = np.zeros((b, m.nv))

    @property
    def substep_state(self) -> np.ndarray:
        """(B, nsub, nstate) state after each substep of the last period."""
        return self._out

    @property
    def substep_sensors(self) -> np.ndarray:
        """(B, nsub, nsensordata) sensor readings of each substep of the last period."""
        return self._sens

    @property
    def qpos(self) -> np.ndarray:
        return self.state[:, 1:1 + self.nq]

    @property
    def qvel(self) -> np.ndarray:
        return self.state[:, 1 + self.nq:1 + self.nq + self.nv]

    def step(self, ctrl: np.ndarray) -> np.ndarray:
        """Hold ``ctrl`` (B, nu) for one control period; return the mean sensordata (B, ns)."""
        self._ctrl[:] = ctrl[:, None, :]
        self._warm[:] = 0.0
        self.pool.rollout(self.models, self.datas, self.state, self._ctrl, nstep=self.nsub,
                          initial_warmstart=self._warm, skip_checks=True,
                          state=self._out, sensordata=self._sens)
        self.state[:] = self._out[:, -1]
        return self._sens.mean(axis=1)

    def close(self) -> None:
        if self.pool is not None:
            self.pool.close()
            self.pool = None
