"""The Gymnasium environment: API contract, determinism, zero action == model-based kick, bad input."""

from __future__ import annotations

import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import nao_kick_env  # noqa: F401  (registers the environments)
from nao_kick.planner import InfeasibleRequest, KickRequest, PlannerConfig, StepConfig, plan_kick
from nao_kick.robot import JOINT_NAMES
from nao_kick_env.config import EnvConfig, PushConfig, RandomizationConfig, RewardScales, RunnerConfig, TaskConfig
from nao_kick_env.env import REWARD_TERMS, TIMING_METRICS, NaoKickEnv
from nao_kick_env.measure import polygon_margin
from nao_kick_env.mismatch import NominalModel
from nao_kick_env.observation import phase_name
from nao_kick_env.runner import KickSimulation, run_kick
from nao_kick_env.tasks import sample_request


def _metrics(m: dict) -> dict:
    return {k: v for k, v in m.items() if k not in TIMING_METRICS}


def _episode(env: NaoKickEnv, seed: int, policy, max_steps: int = 10_000):
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, info)]
    for _ in range(max_steps):
        obs, r, term, trunc, info = env.step(policy(obs))
        out.append((obs, r, info))
        if term or trunc:
            break
    return out, term, trunc


@pytest.fixture(scope="module")
def env():
    e = gym.make("NaoKick-v0").unwrapped
    yield e
    e.close()


def test_registered_spaces_and_layout(env):
    n = len(env.residual_joints)
    assert n == 11 and "RHipYawPitch" not in env.residual_joints
    assert env.action_space.shape == (n,) and env.observation_space.dtype == np.float32
    # The slices tile the observation exactly, in order.
    pos = 0
    for sl in env.observation_structure.values():
        assert sl.start == pos
        pos = sl.stop
    assert pos == env.observation_space.shape[0] == 84 + 2 * n
    # The privileged block (critic only) is the observation's tail: the actor's mask relies on it.
    priv = NaoKickEnv(EnvConfig(privileged_observation=True))
    tail = priv.observation_structure["privileged"]
    assert tail.start == pos and tail.stop == priv.observation_space.shape[0] == pos + 6 + 2 * n
    assert gym.spec("NaoKickRandomized-v0").kwargs == {"randomize": True}


def test_check_env_passes():
    # Built directly (no spec): check_env does not re-make the env in "human" mode, which raises on a
    # headless machine by design. The rgb_array env gets the render checks.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(NaoKickEnv())
        check_env(NaoKickEnv(randomize=True))
        check_env(NaoKickEnv(render_mode="rgb_array"))


def test_zero_action_reproduces_model_based_kick_exactly(env):
    steps, term, _ = _episode(env, 7, lambda o: np.zeros(env.action_space.shape))
    assert term and not steps[-1][2]["fell"] and not steps[-1][2]["aborted"]
    got = _metrics(steps[-1][2]["metrics"])
    ref, _ = run_kick(env.request, sim=KickSimulation())
    assert got == _metrics(ref)  # bit-identical: ball velocity, tracking, slip, CoP margin, ...
    assert got["ball_touched"] and got["ball_velocity"] is not None


def test_observation_matches_the_simulator(env):
    obs, _ = env.reset(seed=5)
    s, sim = env.observation_structure, env.sim
    assert sim.step_record is None  # kicked from the standing stance (after steps the feet still settle)
    q = [sim.data.joint(n).qpos[0] for n in JOINT_NAMES]
    np.testing.assert_allclose(obs[s["joint_pos"]], q, atol=1e-6)
    # Standing: gravity points down the torso's z; both feet together carry the robot's weight.
    assert obs[s["gravity"]][2] < -0.99
    assert obs[s["left_foot"]][0] + obs[s["right_foot"]][0] == pytest.approx(1.0, abs=0.03)
    assert obs[s["phase"]].tolist() == [1, 0, 0, 0, 0, 0, 0, 0] and obs[s["time"]][0] == 0.0
    # Ball relative to the kicking sole, kick frame: sole + relative = the requested ball.
    sole = sim.to_kick(sim.sole_position(sim.plan.kick_foot))
    np.testing.assert_allclose(obs[s["ball"]] + sole, env.request.ball, atol=1e-6)
    np.testing.assert_allclose(obs[s["target_velocity"]], env.request.velocity, atol=1e-6)
    # In the swing the kick foot carries nothing and the support foot everything.
    while phase_name(env.sim) != "swing":
        obs, *_ = env.step(np.zeros(env.action_space.shape))
    kick, support = sim.plan.kick_foot, sim.plan.support_foot
    assert obs[s[f"{kick}_foot"]].tolist() == [0.0, 0.0, 0.0]
    assert obs[s[f"{support}_foot"]][0] == pytest.approx(1.0, abs=0.3)
    assert obs[s["phase"]][2] == 1.0


def test_same_seed_bit_identical_and_reset_independent():
    cfg = EnvConfig(randomize=True, max_steps=60, metrics_every_step=True)
    a, b = NaoKickEnv(cfg), NaoKickEnv(cfg)

    def policy_factory():
        rng = np.random.default_rng(5)
        return lambda o: rng.uniform(-1, 1, 11)

    # Dirty env a first: a different episode, then the same seed as the fresh env b.
    _episode(a, 99, policy_factory(), max_steps=25)
    ea, *_ = _episode(a, 11, policy_factory())
    eb, *_ = _episode(b, 11, policy_factory())
    assert len(ea) == len(eb) == 61
    for (oa, ra, ia), (ob, rb, ib) in zip(ea, eb, strict=True):
        assert np.array_equal(oa, ob) and ra == rb
        if "metrics" in ia:
            ia, ib = dict(ia), dict(ib)
            assert _metrics(ia.pop("metrics")) == _metrics(ib.pop("metrics"))
        assert ia == ib
    assert "randomization" in ea[0][2] and "metrics" in ea[-1][2]


def test_observations_share_no_memory(env):
    o0, _ = env.reset(seed=1)
    o1, *_ = env.step(np.zeros(11))
    o2, *_ = env.step(np.zeros(11))
    assert not np.shares_memory(o0, o1) and not np.shares_memory(o1, o2)
    keep = o1.copy()
    o1[:] = 1e6
    o3, *_ = env.step(np.zeros(11))
    assert not np.array_equal(keep, o1) and np.all(np.abs(o3) < 1e5)


def test_random_actions_finite_and_reward_is_sum_of_terms(env):
    rng = np.random.default_rng(0)
    steps, term, trunc = _episode(env, 2, lambda o: rng.uniform(-1, 1, 11))
    assert term or trunc
    for obs, r, info in steps[1:]:
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
        assert r == sum(info[f"reward_{t}"] for t in REWARD_TERMS)
    assert "metrics" in steps[-1][2] and "metrics" not in steps[1][2]
    # Terms are scaled: the residual term is -scale * mean(a^2) <= 0, the ball terms are paid once.
    assert all(info["reward_residual"] <= 0 for _, _, info in steps[1:])
    assert sum(info["reward_direction"] != 0 for _, _, info in steps[1:]) <= 1


def test_randomized_env_draws_and_restores_the_model():
    env = gym.make("NaoKickRandomized-v0").unwrapped
    m = env.sim.model
    nominal = {f: getattr(m, f).copy() for f in NominalModel.FIELDS}
    _, info = env.reset(seed=4)
    r = info["randomization"]
    assert 0.0 <= r["latency_s"] <= 0.020 and max(abs(x) for x in r["ball_offset_m"]) <= 0.01
    assert not np.array_equal(m.body_mass, nominal["body_mass"])
    # Each motor's torque-speed line moved within the datasheet tolerances and the gear efficiency range.
    stall = (m.actuator_gainprm[:, 1] / m.actuator_gainprm[:, 0]) / (
        nominal["actuator_gainprm"][:, 1] / nominal["actuator_gainprm"][:, 0]
    )
    no_load = nominal["actuator_gainprm"][:, 1] / m.actuator_gainprm[:, 1]
    assert np.all((stall >= 0.92 * 0.35 / 0.5 - 1e-12) & (stall <= 1.08 * 0.65 / 0.5 + 1e-12))
    assert np.all((no_load >= 0.9 - 1e-12) & (no_load <= 1.1 + 1e-12)) and np.ptp(no_load) > 0
    assert np.all(m.actuator_delay == r["latency_s"])
    ratio = m.body_mass[1:-1] / nominal["body_mass"][1:-1]
    assert np.all((ratio >= 0.9) & (ratio <= 1.1))
    assert m.body_mass[m.body("ball").id] == nominal["body_mass"][m.body("ball").id]
    # The physical ball is displaced from where the controller plans it.
    ball = env.sim.to_kick(env.sim.ball_position())
    np.testing.assert_allclose(ball[:2] - np.asarray(env.request.ball)[:2], r["ball_offset_m"][:2], atol=1e-9)
    steps, term, trunc = _episode(env, 4, lambda o: np.zeros(11))
    assert (term or trunc) and all(np.all(np.isfinite(o)) for o, _, _ in steps)
    env.nominal.restore(m)
    for f, v in nominal.items():
        assert np.array_equal(getattr(m, f), v), f


def test_push_knocks_the_robot_over_and_costs_the_fall_penalty():
    cfg = EnvConfig(push=PushConfig(probability=1.0, force=(20.0, 20.0), duration=0.2, start=(0.0, 0.0)))
    env = NaoKickEnv(cfg)
    steps, term, _ = _episode(env, 0, lambda o: np.zeros(11), max_steps=200)
    info = steps[-1][2]
    assert term and info["fell"] and info["metrics"]["fell"]
    assert info["reward_fall"] == -cfg.rewards.fall
    assert np.linalg.norm(steps[0][2]["push"]["force_n"]) == pytest.approx(20.0)


def test_controller_failure_aborts_the_episode(env, monkeypatch):
    from nao_kick.controller import QPFailure

    env.reset(seed=1)

    def fail(*_a, **_k):
        raise QPFailure("daqp", "forced for the test")

    monkeypatch.setattr(env.sim.engine.controller, "solve", fail)
    for _ in range(3):
        _, _, term, _, info = env.step(np.zeros(11))
    assert info["aborted"] and info["qp_failures"] == 3 and not term
    # After the abort the episode runs on (a fall still counts) with the last good targets held: the
    # action is ignored, no QP is tried any more.
    held = env.sim.engine.held_targets
    rng = np.random.default_rng(0)
    while not term:
        _, _, term, trunc, info = env.step(rng.uniform(-1, 1, 11))
        assert np.array_equal(env.sim.data.ctrl, held[env.sim.actuator_joint_index])
        term = term or trunc
    assert info["qp_failures"] == 3 and "metrics" in info
    assert info["metrics"]["aborted"] and isinstance(info["metrics"]["fell"], bool)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(11))


def test_natural_sampler_is_structured_and_mostly_feasible():
    rng = np.random.default_rng(1)
    task = TaskConfig(placement="natural", foot="both", direction_deg=(-45, 45), ball_x=(0.19, 0.23))
    pc = PlannerConfig()
    ok = 0
    for _ in range(60):
        req = sample_request(rng, task, pc)
        ang = np.degrees(np.arctan2(req.velocity[1], req.velocity[0]))
        assert -45 <= ang <= 45 and 0.3 <= np.linalg.norm(req.velocity) <= 1.0
        sole_y = pc.left_sole[1] if req.foot == "left" else pc.right_sole[1]
        assert 0.19 <= req.ball[0] <= 0.23 and abs(req.ball[1] - sole_y) < 0.08
        try:
            plan_kick(req, pc)
            ok += 1
        except InfeasibleRequest:
            pass
    assert ok >= 54  # >= 90 %


def test_workspace_sampler_is_uniform_over_the_workspace():
    """The default task draws the ball, the direction and the speed uniformly over the workspace, foot auto."""
    rng = np.random.default_rng(2)
    task, pc = TaskConfig(), PlannerConfig()
    reqs = [sample_request(rng, task, pc) for _ in range(4000)]
    ball = np.array([r.ball for r in reqs])
    vel = np.array([r.velocity for r in reqs])
    ang = np.degrees(np.arctan2(vel[:, 1], vel[:, 0]))
    speed = np.linalg.norm(vel, axis=1)
    assert all(r.foot == "auto" for r in reqs)
    for x, (lo, hi) in ((ball[:, 0], (0.17, 0.26)), (ball[:, 1], (-0.10, 0.10)), (ang, (-90, 90)), (speed, (0.3, 1.0))):
        assert lo <= x.min() and x.max() <= hi
        counts, _ = np.histogram(x, bins=5, range=(lo, hi))
        assert counts.min() > 0.8 * len(reqs) / 5  # each fifth of the range holds its share (uniform)


def test_a_refusal_is_raised_when_not_to_be_drawn_again():
    """With max_retries=0 the reset raises the planner's refusal (the benchmark counts it)."""
    hopeless = TaskConfig(foot="right", ball_y=(0.09, 0.10), direction_deg=(-90, -85), max_retries=0)
    env = NaoKickEnv(EnvConfig(task=hopeless))
    with pytest.raises(InfeasibleRequest):
        env.reset(seed=0)


def test_infeasible_draws_are_resampled_with_a_bound():
    """Without steps, a fast outward kick from the natural place is out of the stance's reach: redrawn up to
    the bound, then an error; a mixed range needs some redraws."""
    no_step = RunnerConfig(planner=PlannerConfig(step=StepConfig(enabled=False)))
    hopeless = TaskConfig(placement="natural", foot="right", direction_deg=(-45, -45), speed=(1.0, 1.0),
                          outward_speed_at_max=1.0, max_retries=1)  # fmt: skip
    env = NaoKickEnv(EnvConfig(task=hopeless, runner=no_step))
    with pytest.raises(RuntimeError, match="no feasible request after 2 draws"):
        env.reset(seed=0)
    mixed = TaskConfig(placement="natural", foot="right", direction_deg=(-45, -40), speed=(0.4, 1.0),
                       outward_speed_at_max=1.0)  # fmt: skip
    env = NaoKickEnv(EnvConfig(task=mixed, runner=no_step))
    retries = [env.reset(seed=s)[1]["sample_retries"] for s in range(4)]
    assert any(r > 0 for r in retries)


def test_given_request_option(env):
    req = KickRequest(ball=(0.2, -0.055, 0.05), velocity=(0.5, 0.0, 0.0), foot="right")
    _, info = env.reset(seed=0, options={"request": req})
    assert info["request"]["velocity"] == [0.5, 0.0, 0.0] and info["sample_retries"] == 0
    with pytest.raises(ValueError, match="options"):
        env.reset(seed=0, options={"speed": 1})


@pytest.mark.parametrize(
    "action,match",
    [(np.zeros(10), "action: expected shape"), (np.full(11, np.nan), "action: must be finite"),
     ("abc", "action")],
)  # fmt: skip
def test_bad_actions_raise(env, action, match):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


@pytest.mark.parametrize(
    "make,field",
    [
        (lambda: EnvConfig(residual_bound=-0.1), "residual_bound"),
        (lambda: EnvConfig(max_steps=0), "max_steps"),
        (lambda: TaskConfig(speed=(1.0, 0.5)), "speed"),
        (lambda: TaskConfig(foot="middle"), "foot"),
        (lambda: TaskConfig(direction_deg=(10.0, -10.0)), "direction_deg"),
        (lambda: RewardScales(fall=-1.0), "fall"),
        (lambda: RandomizationConfig(mass=-0.1), "mass"),
        (lambda: RandomizationConfig(latency=(0.02, 0.0)), "latency"),
        (lambda: PushConfig(probability=1.5), "probability"),
        (lambda: NaoKickEnv(render_mode="video"), "render_mode"),
    ],
)
def test_bad_configs_fail_at_construction_naming_the_field(make, field):
    with pytest.raises((ValueError, TypeError), match=field):
        make()


def test_residual_corrections_reach_the_servos(env):
    env.reset(seed=0)
    base = env._baseline.copy()
    a = np.zeros(11)
    a[2] = 1.0  # LHipPitch
    env.step(a)
    i = JOINT_NAMES.index("LHipPitch")
    ctrl = env.sim.data.ctrl[env.sim.model.actuator("LHipPitch").id]
    assert ctrl == pytest.approx(base[i] + env.config.residual_bound)


def test_polygon_margin_matches_qhull():
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(0)
    for _ in range(20):
        corners = rng.uniform(-0.1, 0.1, (8, 2))
        p = rng.uniform(-0.1, 0.1, 2)
        eq = ConvexHull(corners).equations  # n . x + c <= 0 inside, unit outward normals
        expected = float(np.min(-(eq[:, :2] @ p + eq[:, 2])))
        assert polygon_margin(p, corners) == pytest.approx(expected, abs=1e-12)


def test_render_rgb_array_and_human_without_display(monkeypatch):
    env = NaoKickEnv(render_mode="rgb_array")
    env.reset(seed=0)
    try:
        frame = env.render()
    except mujoco.FatalError as exc:  # no GL backend on this machine
        pytest.skip(f"no offscreen GL: {exc}")
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8 and frame.std() > 1
    env.close()
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    human = NaoKickEnv(render_mode="human")
    with pytest.raises(RuntimeError, match="needs a display"):
        human.reset(seed=0)


def _reference_floor_loads(model: mujoco.MjModel, data: mujoco.MjData, foot_geoms: dict[str, set[int]]):
    """Per-foot floor load from MuJoCo's own ``mj_contactForce``, contact by contact (the independent truth)."""
    floor = model.geom("floor").id
    out = {}
    f6 = np.zeros(6)
    for side, geoms in foot_geoms.items():
        fz, moment = 0.0, np.zeros(3)
        for i in range(data.ncon):
            c = data.contact[i]
            if {c.geom1, c.geom2} & {floor} and {c.geom1, c.geom2} & geoms:
                mujoco.mj_contactForce(model, data, i, f6)
                fz += f6[0]
                moment += f6[0] * c.pos
        out[side] = (fz, moment / fz if fz > 1e-6 else None)
    return out


def test_foot_loads_match_mujoco_contact_forces(env):
    """Vectorised floor loads (shared by reward, observation and metrics) vs ``mj_contactForce`` per contact."""
    env.reset(seed=2)
    sim = env.sim
    checked_single = checked_double = 0
    for _ in range(80):
        env.step(np.zeros(11))
        ref = _reference_floor_loads(sim.model, sim.data, sim.contacts.foot_geoms)
        loaded = 0
        for side in ("left", "right"):
            fz, p = sim.floor_loads()[side]
            assert fz == pytest.approx(ref[side][0], rel=1e-9, abs=1e-9)
            if ref[side][1] is not None:
                np.testing.assert_allclose(p, ref[side][1], atol=1e-9)
                loaded += 1
        checked_single += loaded == 1
        checked_double += loaded == 2
    assert checked_single > 10 and checked_double > 10  # both support states were exercised


def _kick_with_swing_residual(env: NaoKickEnv, request: KickRequest, gains: dict[str, float]):
    """One episode with a fixed residual on some joints during the swing and impact phases.

    Returns:
        The episode's return per reward term (scaled, as summed into the reward) and the kick's metrics.
    """
    obs, info = env.reset(seed=0, options={"request": request})
    names = list(env.residual_joints)
    totals, done = dict.fromkeys(REWARD_TERMS, 0.0), False
    while not done:
        a = np.zeros(env.action_space.shape)
        if info["phase"] in ("swing", "impact"):
            for joint, g in gains.items():
                a[names.index(joint)] = g
        obs, r, term, trunc, info = env.step(a)
        for t in REWARD_TERMS:
            totals[t] += info[f"reward_{t}"]
        done = term or trunc
    return totals, info["metrics"]


def test_reward_prefers_outcome():
    """The default scales reward closing the ball-speed gap even though it leaves the planned path.

    With an impact model that overestimates the ball's speed (``ball_speed_gain`` 1.76 instead of the
    calibrated 1.26) a 0.4 m/s kick leaves the ball too slow (0.30 m/s); a knee-pitch residual of +0.6 of
    its bound during the swing speeds the foot up (ball 0.36 m/s, measured in MuJoCo) and, with the default
    scales, the speed term gains more than the tracking and residual terms lose although the foot departs
    from the plan. Guards the reward design against tracking dominating again.
    """
    from dataclasses import replace

    cfg = EnvConfig()
    cfg = replace(cfg, runner=replace(cfg.runner, planner=replace(cfg.runner.planner, ball_speed_gain=1.76)))
    env = NaoKickEnv(cfg)
    req = KickRequest(ball=(0.2, -0.055, 0.05), velocity=(0.4, 0.0, 0.0), foot="right")
    r0, m0 = _kick_with_swing_residual(env, req, {})
    r1, m1 = _kick_with_swing_residual(env, req, {"RKneePitch": 0.6})
    err0 = abs(m0["ball_speed_mps"] - 0.4) / 0.4
    err1 = abs(m1["ball_speed_mps"] - 0.4) / 0.4
    assert not m0["fell"] and not m1["fell"]
    assert err1 < 0.5 * err0
    assert m1["foot_tracking_rmse_m"] > m0["foot_tracking_rmse_m"]
    gain = r1["speed"] - r0["speed"]
    cost = (r0["tracking"] + r0["residual"]) - (r1["tracking"] + r1["residual"])
    assert cost > 0
    assert gain > cost


def test_sole_outline_corners_follow_the_sole_pose(env):
    """Outline corners (plain-float fast path) vs the sole site's full 3-D pose, on a tilted swing foot."""
    from nao_kick.constants import SOLE_OUTLINE

    env.reset(seed=3)
    sim = env.sim
    for _ in range(70):  # well into single support: the kick foot is off the floor and turned
        env.step(np.zeros(11))
    d = sim.data
    for side in ("left", "right"):
        (x0, x1), (y0, y1) = SOLE_OUTLINE[side]
        local = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]], float)
        s = sim.contacts.sole_site[side]
        expected = (d.site_xpos[s] + local @ d.site_xmat[s].reshape(3, 3).T)[:, :2]
        np.testing.assert_allclose(sim.contacts.outline_corners(d, (side,)), expected, atol=1e-12)
    both = sim.contacts.outline_corners(d, ("left", "right"))
    assert both.shape == (8, 2)


def test_env_config_round_trips_through_json():
    """A run's saved env config rebuilds the same frozen config (nested dataclasses, tuples); typos are errors."""
    import dataclasses
    import json

    cfg = EnvConfig(randomize=True, residual_bound=0.03, task=TaskConfig(speed=(0.4, 0.9)),
                    push=PushConfig(probability=0.5))  # fmt: skip
    data = json.loads(json.dumps(dataclasses.asdict(cfg)))
    assert EnvConfig.from_dict(data) == cfg
    data["task"]["sped"] = (0.1, 0.2)
    with pytest.raises(ValueError, match="sped"):
        EnvConfig.from_dict(data)


def test_randomize_probability_mixes_nominal_and_mismatched_episodes():
    env = NaoKickEnv(EnvConfig(randomize=True, randomize_probability=0.5))
    drawn = []
    for seed in range(16):
        _, info = env.reset(seed=seed)
        drawn.append("randomization" in info)
        if not drawn[-1]:  # a nominal episode runs the nominal model: nothing of a draw is left behind
            assert env.sim.latency == 0.0 and env.mismatch is None
            np.testing.assert_array_equal(env.sim.model.body_mass, env.nominal.values["body_mass"])
    assert 3 <= sum(drawn) <= 13
    with pytest.raises(ValueError, match="randomize_probability"):
        EnvConfig(randomize_probability=1.5)


def test_foot_error_is_the_sole_against_the_plan_and_its_rate_matches_finite_differences(env):
    """``foot_error``: position from the sole site vs the plan; velocity vs the positions' central difference."""
    request = KickRequest(ball=(0.21, -0.056, 0.05), velocity=(0.42, 0.1, 0.0), foot="auto")  # a fast swing
    obs, _ = env.reset(seed=4, options={"request": request})
    s, sim = env.observation_structure, env.sim
    foot = sim.plan.kick_foot
    pos, vel, touched, acc = [], [], [], []
    while phase_name(env.sim) not in ("return", "hold"):
        k = sim.phase_tick
        touched.append(sim.metrics.ball_touched)
        acc.append(sim.plan.acceleration[k])
        e = obs[s["foot_error"]].astype(float)
        np.testing.assert_allclose(e[:3], sim.to_kick(sim.sole_position(foot)) - sim.plan.position[k], atol=1e-6)
        assert obs[s["time_to_impact"]][0] == pytest.approx((sim.plan.impact_index - k) * sim.dt, abs=1e-6)
        if phase_name(env.sim) == "impact":  # the plan's impact sample: 0 to go
            assert abs(obs[s["time_to_impact"]][0]) < sim.dt
        pos.append(e[:3] + sim.plan.position[k])
        vel.append(e[3:] + sim.plan.velocity[k])
        obs, *_ = env.step(np.zeros(env.action_space.shape))
    pos, vel, touched = np.array(pos), np.array(vel), np.array(touched)
    fd = (pos[2:] - pos[:-2]) / (2 * sim.dt)
    # Stencils that span the ball's first contact (the foot's velocity jumps) or a switch of the planned
    # acceleration (the velocity has a kink: a central difference is off by up to a * dt / 2) are left out;
    # on the rest the planned position is quadratic and its central difference exact.
    acc = np.array(acc)
    smooth = (touched[2:] == touched[:-2]) & np.all(acc[1:-1] == acc[:-2], axis=1)
    assert smooth.sum() > 20
    speed = np.linalg.norm(vel[1:-1][smooth], axis=1)
    assert speed.max() > 0.3  # the swing is in the window
    err = np.abs(fd - vel[1:-1])[smooth].max()
    print(f"max |FD - velocity| = {err:.4f} m/s over {smooth.sum()} stencils")
    assert err < 0.01  # 0.0034 measured (0.07 while the sole pose was read one MuJoCo step old)
    # After the plan there is nothing to compare with: zeros.
    while phase_name(env.sim) != "hold":
        obs, *_ = env.step(np.zeros(env.action_space.shape))
    assert obs[s["foot_error"]].tolist() == [0.0] * 6


def test_privileged_block_reports_the_draw_and_is_nominal_without_one():
    env = NaoKickEnv(EnvConfig(randomize=True, randomize_probability=0.5, privileged_observation=True))
    m, n = env.sim.model, len(env.residual_joints)
    seen = set()
    for seed in range(8):
        obs, info = env.reset(seed=seed)
        p = obs[env.observation_structure["privileged"]].astype(float)
        if "randomization" not in info:
            seen.add("nominal")
            assert p.tolist() == [0.0] * 3 + [1.0] * (3 + 2 * n)
            continue
        seen.add("mismatch")
        r = info["randomization"]
        np.testing.assert_allclose(p[:5], [r["latency_s"], *r["ball_offset_m"][:2], *r["friction_scale"]],
                                   rtol=1e-6, atol=1e-7)  # fmt: skip
        nominal = env.nominal.values
        robot = env.nominal.robot_bodies
        assert p[5] == pytest.approx(m.body_mass[robot].sum() / nominal["body_mass"][robot].sum(), rel=1e-6)
        for i, joint in enumerate(env.residual_joints):  # read back from the MuJoCo model, by actuator name
            a = m.actuator(joint).id
            g, g0 = m.actuator_gainprm[a], nominal["actuator_gainprm"][a]
            strength = (g[1] / g[0]) / (g0[1] / g0[0])  # stall torque K V / R
            stiffness = g[4] / g0[4]
            assert p[6 + i] == pytest.approx(strength, rel=1e-5) and p[6 + n + i] == pytest.approx(stiffness, rel=1e-5)
    assert seen == {"nominal", "mismatch"}


@pytest.mark.parametrize("foot", ["left", "right"])
def test_kick_leg_only_corrects_the_kicking_leg_mirrored_and_leaves_the_support_leg(foot):
    cfg = EnvConfig(kick_leg_only=True, privileged_observation=True)
    env = NaoKickEnv(cfg)
    assert env.action_space.shape == (5,)
    obs, info = env.reset(seed=0, options={"request": KickRequest(
        ball=(0.2, 0.055 if foot == "left" else -0.055, 0.05), velocity=(0.6, 0.0, 0.0), foot=foot)})  # fmt: skip
    p = foot[0].upper()
    assert env.residual_joints == tuple(f"{p}{j}" for j in ("HipRoll", "HipPitch", "KneePitch", "AnklePitch",
                                                            "AnkleRoll"))  # fmt: skip
    sent = []
    apply = env.sim.apply
    env.sim.apply = lambda t: (sent.append(np.array(t)), apply(t))[1]
    base = env._baseline.copy()
    env.step(np.array([1.0, 0.5, 0.0, 0.0, 0.0]))
    delta = dict(zip(JOINT_NAMES, sent[0] - base, strict=True))
    outward = 1.0 if foot == "left" else -1.0  # +roll moves the left leg outward, the right leg inward
    assert delta[f"{p}HipRoll"] == pytest.approx(outward * cfg.residual_bound)
    assert delta[f"{p}HipPitch"] == pytest.approx(0.5 * cfg.residual_bound)
    moved = {n for n, v in delta.items() if v != 0.0}
    assert moved == {f"{p}HipRoll", f"{p}HipPitch"}  # the support leg and the hip yaw-pitch motor untouched
    assert obs.shape == env.observation_space.shape == (84 + 2 * 5 + 6 + 2 * 5,)
    with pytest.raises(TypeError, match="kick_leg_only"):
        EnvConfig(kick_leg_only=1)


@pytest.mark.parametrize("from_lift_off", [False, True])
def test_residual_window_ignores_actions_outside_it(from_lift_off):
    """Random actions outside the window (before lift-off, after the stop) give exactly the run whose actions
    are zero there, and the window's actions do change the run."""
    stop = 0.1
    a_env = NaoKickEnv(EnvConfig(kick_leg_only=True, residual_stop_after_impact_s=stop,
                                 residual_from_lift_off=from_lift_off))  # fmt: skip
    b_env = NaoKickEnv(EnvConfig(kick_leg_only=True))
    rng = np.random.default_rng(3)
    actions = rng.uniform(-0.5, 0.5, (400, 5))
    a_env.reset(seed=21)
    b_env.reset(seed=21)
    cut = a_env.sim.plan.impact_index + round(stop / a_env.sim.dt)  # last tick that is still corrected
    first = a_env.sim.plan.lift_index if from_lift_off else a_env.sim.phase_tick
    out = []
    for env, outside in ((a_env, True), (b_env, False)):
        for t in range(400):
            k = env.sim.phase_tick
            inside = first <= k <= cut
            obs, r, term, trunc, info = env.step(actions[t] if outside or inside else np.zeros(5))
            if k in (cut + 1, first - 1):
                assert obs[env.observation_structure["previous_action"]].tolist() == [0.0] * 5
                assert info["reward_residual"] == 0.0
            if term or trunc:
                break
        out.append((t, _metrics(info["metrics"]), r))
    assert out[0] == out[1]
    assert cut < out[0][0]  # the episode went past the cut, so the late actions were there to ignore
    if from_lift_off:
        assert first > 10  # the weight shift's ticks were there to ignore
    zero = NaoKickEnv(EnvConfig(kick_leg_only=True))
    zero.reset(seed=21)
    for _ in range(400):
        *_, term, trunc, info = zero.step(np.zeros(5))
        if term or trunc:
            break
    assert _metrics(info["metrics"]) != out[0][1]  # the corrections inside the window did act


def test_action_smoothing_is_the_filtered_action_applied():
    """With ``action_smoothing = s`` the run equals the unfiltered run fed ``f_k = s f_(k-1) + (1 - s) a_k``
    inside the residual window (``f = 0`` outside it), observation for observation and bit for bit."""
    kw = dict(kick_leg_only=True, residual_from_lift_off=True, residual_stop_after_impact_s=0.05)
    smooth, plain = NaoKickEnv(EnvConfig(action_smoothing=0.5, **kw)), NaoKickEnv(EnvConfig(**kw))
    rng = np.random.default_rng(11)
    smooth.reset(seed=4)
    plain.reset(seed=4)
    f = np.zeros(5)
    inside = 0
    for _ in range(400):
        a = rng.uniform(-1, 1, 5)
        active = plain.residual_active
        f = 0.5 * f + 0.5 * a if active else np.zeros(5)
        inside += active
        o1, r1, t1, tr1, i1 = smooth.step(a)
        o2, r2, t2, tr2, i2 = plain.step(f)
        assert np.array_equal(o1, o2) and r1 == r2
        if t1 or tr1:
            break
    assert inside > 10 and _metrics(i1["metrics"]) == _metrics(i2["metrics"])
    with pytest.raises(ValueError, match="action_smoothing"):
        EnvConfig(action_smoothing=1.0)
