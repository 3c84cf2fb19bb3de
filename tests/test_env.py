"""The dm_control task, the batched stepper and the gymnasium wrapper."""
import gymnasium
import numpy as np
import pytest
from conftest import flat_wall

from vicdata.config import SimConfig
from vicdata.policies import ConstantPolicy, HandcraftedTeacher
from vicdata.sim.batched import run_batch
from vicdata.sim.episode import DEPLOYABLE_KEYS, PRIVILEGED_KEYS, sample_params
from vicdata.sim.wallslide import load
from vicdata.surfaces import load_surfaces

SHORT = SimConfig().replace(task=dict(duration_s=5.0))



def env_episode(seed, surface_index=0, cfg=SHORT, surfaces="train-rock", policy=HandcraftedTeacher()):
    env = load(surfaces, cfg=cfg)
    env.task.set_next_episode(seed, surface_index)
    ts = env.reset()
    positions, ctrl_ok = [], True
    while not ts.last():
        obs = {k: v[None] for k, v in ts.observation.items()}
        ts = env.step(policy.act(obs)[0])
        positions.append(ts.observation["position"])
        ctrl_ok &= bool(np.array_equal(env.physics.data.ctrl, env.task.batch.last_wrench[0]))
    return np.array(positions), ctrl_ok


def test_same_seed_same_trajectory_and_different_seed_different_randomisation():
    a, ctrl_ok = env_episode(5)
    b, _ = env_episode(5)
    np.testing.assert_array_equal(a, b)
    assert ctrl_ok                                   # what the body receives is the actuator output
    p = sample_params(np.array([5, 6]), SimConfig())
    for name in ("mass", "inertia", "com_offset", "force_limit", "map_error"):
        assert not np.allclose(getattr(p, name)[0], getattr(p, name)[1]), name
    c, _ = env_episode(6)
    assert np.abs(a - c).max() > 1e-4


def test_batched_stepper_equals_the_dm_control_env_exactly_whatever_the_batch():
    surfaces = load_surfaces("train-rock")
    single, _ = env_episode(11, 3)
    alone = run_batch([surfaces[3]], [11], HandcraftedTeacher(), SHORT, nthread=0)[0]
    mixed = run_batch([surfaces[0], surfaces[3], surfaces[5]], [2, 11, 4], HandcraftedTeacher(), SHORT,
                      nthread=2)[1]
    np.testing.assert_array_equal(alone.steps["position"][1:], single[:-1])
    np.testing.assert_array_equal(mixed.steps["position"], alone.steps["position"])
    np.testing.assert_array_equal(mixed.steps["wrench"], alone.steps["wrench"])


def test_observation_keeps_deployable_and_privileged_apart():
    env = load("eval-3patch", cfg=SHORT, seed=1)
    obs = env.reset().observation
    assert set(obs) == set(DEPLOYABLE_KEYS) | set(PRIVILEGED_KEYS)
    assert not any(k.startswith("privileged") for k in DEPLOYABLE_KEYS)
    assert obs["privileged_friction"][0] in {p.friction for p in load_surfaces("eval-3patch")[0].patches}
    assert obs["privileged_heights"].shape == (4,)
    assert env.action_spec().shape == (2,)


def test_instability_terminates_with_zero_discount():
    # a 90 ms delay with a pitch stiffness far above the bound diverges
    unstable = SHORT.replace(actuator=dict(delay_s=0.09, torque_limit=50.0), randomisation=dict(enabled=False),
                             controller=dict(k_a_range=(8.0, 40.0)), task=dict(init_attitude_offset_deg=(0.0, 10.0, 0.0)))
    r = run_batch([flat_wall(0.5)], [0], ConstantPolicy(1.0, 1.0), unstable)[0]
    assert r.terminated and r.length < unstable.task.n_steps
    env = load([flat_wall(0.5)], cfg=unstable)
    ts = env.reset()
    while not ts.last():
        ts = env.step(np.array([1.0, 1.0]))
    assert ts.discount == 0.0


def test_gymnasium_make_spaces_and_terminated_vs_truncated():
    env = gymnasium.make("vicdata/WallSlide-v0", surfaces="eval-3patch", cfg={"task": {"duration_s": 4.0}})
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs) and isinstance(env.action_space, gymnasium.spaces.Box)
    assert env.action_space.low.tolist() == [0, 0] and env.action_space.high.tolist() == [1, 1]
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(np.array([0.5, 0.5], dtype=np.float32))
        steps += 1
    assert truncated and not terminated and steps == 400
    assert set(info["reward_terms"]) >= {"r_attitude", "r_position", "r_distance", "r_rate", "r_action"}
    bad = gymnasium.make("vicdata/WallSlide-v0", surfaces=[flat_wall(0.5)],
                         cfg={"task": {"duration_s": 4.0, "init_attitude_offset_deg": [0, 10, 0]},
                              "actuator": {"delay_s": 0.09, "torque_limit": 50.0},
                              "randomisation": {"enabled": False},
                              "controller": {"k_a_range": [8.0, 40.0]}})
    bad.reset(seed=0)
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, _ = bad.step(np.array([1.0, 1.0], dtype=np.float32))
    assert terminated and not truncated


def test_config_round_trip_and_unknown_key():
    cfg = SimConfig().replace(task=dict(duration_s=7.0))
    assert SimConfig.from_dict(cfg.to_dict()) == cfg
    from vicdata.config import ConfigError
    with pytest.raises(ConfigError, match="config.task: unknown key 'duration'"):
        SimConfig.from_dict({"task": {"duration": 3}})


def test_analytic_tip_kinematics_and_gap_match_mujoco_geometry():
    import mujoco

    from vicdata.control.rotations import euler_to_quat
    from vicdata.sim.model import patch_slots

    surfaces = load_surfaces("train-rock")
    env = load(surfaces, cfg=SHORT)
    env.task.set_next_episode(0, 4)
    env.reset()
    physics, batch = env.physics, env.task.batch
    model, data = physics.model.ptr, physics.data.ptr
    tip = model.geom("tip").id
    rng = np.random.default_rng(0)
    gaps = []
    for _ in range(40):
        s = rng.uniform(0.1, 2.5)
        qpos = np.zeros(7)
        qpos[3:] = euler_to_quat(np.deg2rad(rng.uniform(-10, 10, size=(1, 3))))[0]
        qpos[:3] = [-0.62 - rng.uniform(-0.04, 0.03), rng.uniform(-0.05, 0.05), 1.0 + s]
        data.qpos[:] = qpos
        obs = batch.observe(qpos[None], np.zeros((1, 6)), np.zeros((1, 12)))
        env.task.slots.update([model], batch.walls, batch.tip_path())     # the patches near the tip
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(obs["tip_position"][0], physics.tip_position(), atol=1e-9)
        # MuJoCo's own distance between the ball and the wall patches in the model
        dist = min(mujoco.mj_geomDistance(model, data, tip, model.geom(f"patch{i}").id, 0.5, None)
                   for i in range(patch_slots(model)))
        gaps.append((obs["privileged_gap"][0, 0], dist))
    gaps = np.array(gaps)
    outside = gaps[:, 1] > 0                  # compare where the ball is clear of the wall
    np.testing.assert_allclose(gaps[outside, 0], gaps[outside, 1], atol=1e-6)
    assert outside.sum() >= 20


def test_reference_is_consistent_and_puts_the_tip_delta_behind_the_map():
    from vicdata.sim.episode import EpisodeBatch

    cfg = SimConfig()
    surfaces = load_surfaces("train-step")[:2]
    batch = EpisodeBatch(surfaces, [1, 2], cfg)
    pos, vel, acc, rate = batch._ref
    dt = cfg.task.control_dt
    # the rate (the observation's reference_velocity) is the position's derivative throughout,
    # the press included; the feed-forward velocity equals it outside the press
    np.testing.assert_allclose(pos[:, :1] + np.concatenate([np.zeros_like(rate[:, :1]), np.cumsum(
        0.5 * (rate[:, 1:] + rate[:, :-1]) * dt, 1)], 1), pos, atol=1e-3)
    # the velocity integrates to the position, the acceleration to the velocity (trapezoid rule)
    def integral(x):
        return np.concatenate([np.zeros_like(x[:, :1]), np.cumsum(0.5 * (x[:, 1:] + x[:, :-1]) * dt, 1)], 1)
    # ... except along the normal during the quasi-static press, where the set point moves
    # delta into the wall with no rate fed forward
    t = np.arange(pos.shape[1]) * dt
    touch = cfg.task.hover_s + cfg.task.approach_s
    press = (t > touch) & (t <= touch + cfg.task.press_s + dt)
    jump = np.zeros_like(pos)
    jump[..., 0] = np.cumsum(np.where(press, np.diff(pos[..., 0], prepend=pos[:, :1, 0]), 0.0), axis=1)
    np.testing.assert_allclose(jump[:, -1, 0], cfg.task.penetration, atol=1e-9)
    np.testing.assert_allclose(vel[:, press, 0], 0.0)
    np.testing.assert_allclose(np.delete(rate, np.flatnonzero(press), axis=1)[..., 0],
                               np.delete(vel, np.flatnonzero(press), axis=1)[..., 0])
    assert rate[:, press, 0].max() > 0.1                 # the set point moves 0.07 m in 0.6 s
    np.testing.assert_allclose(pos[:, :1] + integral(vel) + jump, pos, atol=1e-3)
    # (the map's curvature is piecewise constant, so the rule errs by half a sample at each
    # jump: ~0.01 m/s; a wrong sign or factor would be 0.1-0.2 m/s across a step)
    np.testing.assert_allclose(vel[:, :1] + integral(acc), vel, atol=0.02)
    np.testing.assert_allclose(vel[:, -1, 2], cfg.task.slide_speed)
    np.testing.assert_allclose(pos[:, 0], batch.initial_state()[0][:, :3])
    # sliding: tip point = body + (l + r) along x sits delta behind the mapped surface
    k = int(6.0 / dt)
    s = pos[:, k, 2] - cfg.task.start_height
    mapped = np.array([surfaces[i].profile(np.array([s[i]]))[0] for i in range(2)]) + batch.params.map_error
    tip_x = pos[:, k, 0] + cfg.vehicle.pole_length + cfg.vehicle.tip_radius
    np.testing.assert_allclose(tip_x, -mapped + cfg.task.penetration, atol=1e-6)


def test_friction_randomisation_scales_physics_privileged_signal_and_nothing_else():
    seeds = np.array([5, 6, 7, 8])
    base, rand = sample_params(seeds, SimConfig()), sample_params(seeds, SimConfig().replace(
        randomisation=dict(friction_rel=0.2)))
    np.testing.assert_array_equal(base.friction_scale, 1.0)           # off by default
    assert np.all(np.abs(rand.friction_scale - 1.0) <= 0.2) and np.ptp(rand.friction_scale) > 0.05
    for name in ("mass", "inertia", "com_offset", "delay_steps", "force_limit", "map_error"):
        np.testing.assert_array_equal(getattr(rand, name), getattr(base, name))   # other draws unchanged
    cfg = SHORT.replace(randomisation=dict(friction_rel=0.2))
    wall = flat_wall(0.5)
    r = run_batch([wall], [7], ConstantPolicy(0.0, 0.5), cfg)[0]
    k = r.params["friction_scale"]
    touching = r.steps["privileged_in_contact"][:, 0] > 0
    assert touching.sum() > 100
    np.testing.assert_allclose(r.steps["privileged_friction"][touching, 0], 0.5 * k, rtol=1e-12)
    # the dm_control env puts the same scaled friction into MuJoCo as the batched stepper
    env = load([wall], cfg=cfg)
    env.task.set_next_episode(7, 0)
    env.reset()
    assert env.physics.named.model.geom_friction["patch0", 0] == pytest.approx(0.5 * k, rel=1e-12)
    single = []
    env.task.set_next_episode(7, 0)
    ts = env.reset()
    while not ts.last():
        ts = env.step(np.array([0.0, 0.5]))
        single.append(ts.observation["position"])
    np.testing.assert_array_equal(r.steps["position"][1:], np.array(single)[:-1])


def test_the_near_tip_wall_equals_the_whole_wall(monkeypatch):
    """Three patch bodies moved along with the tip give the contacts, forces and trajectory of
    the whole wall in the model (one body per patch), on a rock wall of 23 patches."""
    from vicdata.policies import HandcraftedTeacher
    from vicdata.sim import batched, model as sim_model

    cfg = SimConfig().replace(task=dict(duration_s=12.0))
    wall = max(load_surfaces("train-rock"), key=lambda s: len(s.patches))
    assert len(wall.patches) > 20
    near = batched.run_batch([wall], [3], HandcraftedTeacher(), cfg, nthread=1)[0]
    monkeypatch.setattr(sim_model, "NEAR_PATCHES", sim_model.MAX_PATCHES)
    whole = batched.run_batch([wall], [3], HandcraftedTeacher(), cfg, nthread=1)[0]
    assert sim_model.patch_slots(sim_model.compile_model(cfg)) == sim_model.MAX_PATCHES
    assert near.length == whole.length == cfg.task.n_steps
    force = whole.steps["privileged_contact_force"][:, 0]
    assert (force > 0.5).sum() > 600                              # a long slide in contact
    from vicdata.sim.walls import Walls
    s = near.steps["tip_position"][:, 2] - cfg.task.start_height
    under = Walls.from_surfaces([wall], cfg.task.start_height).patch.nearest(s[None, :])[0]
    assert np.unique(under).size >= 8                             # the tip crossed many patches
    # the same to rounding (measured: 3e-15 m, 5e-12 N over 1200 periods)
    np.testing.assert_allclose(near.steps["privileged_contact_force"][:, 0], force, rtol=0, atol=1e-9)
    np.testing.assert_allclose(near.steps["position"], whole.steps["position"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(near.steps["wrench"], whole.steps["wrench"], rtol=0, atol=1e-9)
