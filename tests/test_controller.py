"""The whole-body QP against independent truth: m g, finite differences, equations of motion."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
import qpsolvers

from nao_kick.constants import GRAVITY
from nao_kick.controller import ControllerConfig, QPFailure, TickReference, WholeBodyController
from nao_kick.controller.errors import InvalidState
from nao_kick.controller.qp import HIP_COUPLING_KD, HIP_COUPLING_KP
from nao_kick.robot import SOLE_FRAMES, keyframe_configuration, load_robot


@pytest.fixture(scope="module")
def robot():
    return load_robot()


@pytest.fixture
def controller(robot):
    """A fresh controller per test: it keeps a servo reference from tick to tick."""
    return WholeBodyController(robot)


def _stand_reference(robot, terms, support=("l_sole", "r_sole"), kick=None, **over):
    posture = terms.q[[robot.idx_q(n) for n in robot.joint_names]]
    zero = np.zeros(3)
    kw = dict(
        support=support,
        kick_frame=kick,
        kick_position=terms.frames[kick].placement.translation.copy() if kick else zero,
        kick_velocity=zero,
        kick_acceleration=zero,
        kick_rotation=terms.frames[kick].placement.rotation.copy() if kick else np.eye(3),
        com_position=terms.com.copy(),
        com_velocity=zero,
        com_acceleration=zero,
        torso_rotation=terms.frames["torso"].placement.rotation.copy(),
        posture=posture,
    )
    kw.update(over)
    return TickReference(**kw)


def test_controller_imports_neither_gymnasium_nor_mujoco():
    code = (
        "import sys, nao_kick.controller, nao_kick.planner, nao_kick.robot\n"
        "bad = [m for m in ('gymnasium', 'mujoco') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_standing_contact_forces_carry_m_g(robot, controller):
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    terms = controller.evaluate(q, v)
    cmd = controller.step(q, v, _stand_reference(robot, terms))
    fz = sum(w[2] for w in cmd.wrenches.values())
    mg = robot.total_mass * GRAVITY
    # Vertical force balance: sum f_z = m (g + a_com_z); a zero-motion reference gives a_com_z ~ 0.
    a_com_z = (terms.com_jacobian @ cmd.accelerations + terms.com_drift)[2]
    assert fz == pytest.approx(robot.total_mass * (GRAVITY + a_com_z), rel=1e-6)
    assert fz == pytest.approx(mg, rel=1e-3)
    # Symmetric stance: each foot carries half the weight, CoP inside the sole.
    for frame in SOLE_FRAMES.values():
        assert cmd.wrenches[frame][2] == pytest.approx(mg / 2, rel=0.05)
        cop = cmd.cop(frame)
        assert -0.048 < cop[0] < 0.071


def test_zero_motion_reference_gives_zero_tracking_error(robot, controller):
    """At rest, asking for the current state yields (near) zero accelerations of every task."""
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    terms = controller.evaluate(q, v)
    cmd = controller.step(q, v, _stand_reference(robot, terms))
    x = np.concatenate([cmd.accelerations, *cmd.wrenches.values()])
    for name, (a, b) in cmd.qp.task_rows.items():
        assert np.linalg.norm(a @ x - b) < 1e-4, name
    assert np.linalg.norm(cmd.accelerations) < 1e-3
    # The servo targets reproduce the QP torque through the servo stiffness (gravity compensation).
    names = list(robot.joint_names)
    for n in ("LKneePitch", "RAnklePitch"):
        i = names.index(n)
        kp = robot.servos[n].kp
        assert cmd.joint_targets[i] - q[robot.idx_q(n)] == pytest.approx(cmd.torques[i] / kp, abs=1e-6)


def test_solution_satisfies_equations_of_motion_and_limits(robot, controller):
    rng = np.random.default_rng(7)
    q = keyframe_configuration(robot)
    v = rng.normal(scale=0.05, size=robot.nv)
    v[:6] = 0
    terms = controller.evaluate(q, v)
    ref = _stand_reference(robot, terms, com_position=terms.com + np.array([0.0, 0.02, 0.0]))
    cmd = controller.step(q, v, ref)
    # M q_dd + h = S^T tau + sum J^T w, computed independently with Pinocchio's RNEA.
    tau_full = pin.rnea(robot.model, robot.model.createData(), q, v, cmd.accelerations)
    ext = sum(terms.frames[c].jacobian_local.T @ w for c, w in cmd.wrenches.items())
    gen = tau_full - ext
    assert np.allclose(gen[:6], 0, atol=1e-6)  # unactuated floating base
    joint_v = [robot.idx_v(n) for n in robot.joint_names]
    assert np.allclose(gen[joint_v], cmd.torques, atol=1e-6)
    # Motor torque limits (the coupled hip pair shares one motor).
    s, s0 = cmd.qp.motor_map
    x = np.concatenate([cmd.accelerations, *cmd.wrenches.values()])
    assert np.all(np.abs(s @ x + s0) <= cmd.qp.motor_limit + 1e-6)
    # Support soles do not accelerate (up to the drift damping).
    for c in cmd.qp.support:
        fr = terms.frames[c]
        acc = fr.jacobian_local @ cmd.accelerations + fr.drift_local
        assert np.allclose(acc, -controller.config.contact_kd * (fr.jacobian_local @ v), atol=1e-6)
    # Coupled hip yaw-pitch joints accelerate together (up to the coupling feedback).
    il, ir = robot.idx_v("LHipYawPitch"), robot.idx_v("RHipYawPitch")
    e = q[robot.idx_q("RHipYawPitch")] - q[robot.idx_q("LHipYawPitch")]
    kp, kd = HIP_COUPLING_KP, HIP_COUPLING_KD
    assert cmd.accelerations[ir] - cmd.accelerations[il] == pytest.approx(-kp * e - kd * (v[ir] - v[il]), abs=1e-6)


def test_wrench_cone_holds_in_the_solution(robot, controller):
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    terms = controller.evaluate(q, v)
    cfg = controller.config
    # Ask for a CoM far outside the support: the QP must keep the CoP inside anyway.
    ref = _stand_reference(robot, terms, com_position=terms.com + np.array([0.3, 0.0, 0.0]))
    cmd = controller.step(q, v, ref)
    for frame, w in cmd.wrenches.items():
        fz = w[2]
        assert fz >= -1e-7
        assert abs(w[0]) <= cfg.friction / np.sqrt(2) * fz + 1e-6
        cop = cmd.cop(frame)
        assert cfg.sole_x[0] + cfg.cop_margin - 1e-6 <= cop[0] <= cfg.sole_x[1] - cfg.cop_margin + 1e-6


def test_strict_and_fixed_balance_modes(robot):
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    strict = WholeBodyController(robot, ControllerConfig(balance="strict"))
    terms = strict.evaluate(q, v)
    cmd = strict.step(q, v, _stand_reference(robot, terms))
    for w in cmd.wrenches.values():
        assert np.allclose(w[[0, 1, 3, 4]], 0, atol=1e-7)  # thesis: no horizontal force or moment
    fixed = WholeBodyController(robot, ControllerConfig(balance="fixed"))
    cmd = fixed.step(q, v, _stand_reference(robot, terms, com_position=terms.com + np.array([0.3, 0, 0])))
    assert cmd.qp.problem.G.shape[0] == 4 * 23  # only torque limits (stall, torque-speed line): the wrench is free


def test_qp_shapes_and_symmetry(robot, controller):
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    terms = controller.evaluate(q, v)
    for support, kick in ((("l_sole", "r_sole"), None), (("l_sole",), "r_sole")):
        wbc = controller.builder.build(terms, _stand_reference(robot, terms, support=support, kick=kick))
        p = wbc.problem
        n = robot.nv + 6 * len(support)
        assert wbc.n_variables == n
        assert p.P.shape == (n, n) and p.q.shape == (n,)
        assert np.allclose(p.P, p.P.T, atol=1e-12)
        assert np.linalg.eigvalsh(p.P).min() > 0  # strictly convex (min ||q_dd||^2 + force regularisation)
        assert p.G.shape[1] == n and p.G.shape[0] == p.h.shape[0]
        assert p.A.shape == (6 + 6 * len(support) + 1, n) and p.b.shape == (p.A.shape[0],)
        assert p.lb.shape == p.ub.shape == (n,) and np.all(p.lb <= p.ub)
        assert ("kick" in wbc.task_rows) == (kick is not None)


def _fd_drift(robot, q, v, fn, h=1e-6):
    """Finite-difference d/dt of fn(q) @ v along q(t) = q + v t (v constant)."""
    qp = pin.integrate(robot.model, q, v * h)
    qm = pin.integrate(robot.model, q, -v * h)
    return (fn(qp) @ v - fn(qm) @ v) / (2 * h)


def test_jacobian_drift_terms_match_finite_differences(robot, controller):
    rng = np.random.default_rng(11)
    data = robot.model.createData()
    for _ in range(5):
        q = pin.randomConfiguration(robot.model, robot.model.lowerPositionLimit.clip(-3, 3),
                                    robot.model.upperPositionLimit.clip(-3, 3))  # fmt: skip
        v = rng.normal(size=robot.nv)
        terms = controller.evaluate(q, v)
        for name in ("l_sole", "r_sole", "torso"):
            fid = robot.frame_id(name)

            def jac(qq, fid=fid):
                pin.computeJointJacobians(robot.model, data, qq)
                pin.updateFramePlacements(robot.model, data)
                return pin.getFrameJacobian(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED)

            fd = _fd_drift(robot, q, v, jac)
            assert np.allclose(terms.frames[name].drift_world, fd, atol=1e-5 * (1 + np.abs(fd).max())), name

        def jcom(qq):
            return pin.jacobianCenterOfMass(robot.model, data, qq)

        fd = _fd_drift(robot, q, v, jcom)
        assert np.allclose(terms.com_drift, fd, atol=1e-5 * (1 + np.abs(fd).max()))


def test_bad_state_and_infeasible_qp_raise_typed_errors(robot, controller):
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    terms = controller.evaluate(q, v)
    ref = _stand_reference(robot, terms)
    with pytest.raises(InvalidState, match="NaN"):
        controller.step(np.full(robot.nq, np.nan), v, ref)
    with pytest.raises(InvalidState, match="shape"):
        controller.step(q[:10], v, ref)
    # 200 N per foot (4x the weight) with 1 % of the motor torque: no acceleration can produce it.
    weak = WholeBodyController(robot, ControllerConfig(torque_margin=0.01, min_normal_force=200.0))
    with pytest.raises(QPFailure, match="daqp"):
        weak.step(q, v, ref)


def test_config_rejects_bad_values():
    with pytest.raises(ValueError, match="ControllerConfig.balance:"):
        ControllerConfig(balance="wobbly")
    with pytest.raises(ValueError, match="ControllerConfig.cop_margin:"):
        ControllerConfig(cop_margin=0.2)
    with pytest.raises(ValueError, match="ControllerConfig.solver:"):
        ControllerConfig(solver="nope")
    with pytest.raises(ValueError, match="ControllerConfig.solver:"):
        ControllerConfig(solver="quadprog")  # not an installed dependency
    with pytest.raises(ValueError, match="ControllerConfig.kick_kp:"):
        ControllerConfig(kick_kp=-1.0)
    with pytest.raises(ValueError, match="ControllerConfig.sole_x:"):
        ControllerConfig(sole_x=(0.01, 0.07))
    with pytest.raises(ValueError, match="ControllerConfig.w_com:"):
        ControllerConfig(w_com=float("nan"))
    with pytest.raises(TypeError, match="ControllerConfig.torque_feedforward:"):
        ControllerConfig(torque_feedforward=1)
    with pytest.raises(TypeError, match="ControllerConfig.kick_kd:"):
        ControllerConfig(kick_kd="60")


@pytest.mark.parametrize(("c", "lead"), [(0.0, 1.0), (0.75, 1.0), (1.0, 1.0), (0.75, 0.5), (0.75, 0.0)])
def test_joint_targets_cancel_the_configured_share_of_servo_damping(robot, c, lead):
    """target = q + lead v dt/2 + q_dd dt^2/6 + (tau + c kv (v + q_dd dt/2)) / kp, joint by joint."""
    ctrl = WholeBodyController(robot, ControllerConfig(damping_compensation=c, velocity_lead=lead))
    rng = np.random.default_rng(3)
    names = list(robot.joint_names)
    q, v, qdd, tau = (rng.normal(0, s, len(names)) for s in (0.5, 1.0, 20.0, 2.0))
    targets = ctrl.joint_targets(q, v, qdd, tau)
    dt = ctrl.config.dt
    for n in ("LKneePitch", "RAnklePitch", "LShoulderRoll"):
        i, s = names.index(n), robot.servos[n]
        expected = q[i] + lead * v[i] * dt / 2 + qdd[i] * dt**2 / 6
        expected += (tau[i] + c * s.kv * (v[i] + qdd[i] * dt / 2)) / s.kp
        assert targets[i] == pytest.approx(expected, abs=1e-12)
    with pytest.raises(ValueError, match="ControllerConfig.damping_compensation:"):
        ControllerConfig(damping_compensation=1.5)
    with pytest.raises(ValueError, match="ControllerConfig.velocity_lead:"):
        ControllerConfig(velocity_lead=-0.1)


@pytest.mark.parametrize(("air", "floor", "kick"), [(1.0, 1.0, None), (0.4, 0.7, None), (0.4, 0.7, "r_sole")])
def test_servo_reference_blends_the_measurement_with_the_commanded_motion(robot, air, floor, kick):
    """Tick 2 builds on w * measured + (1 - w) * (tick 1 advanced by its q_dd), w per limb.

    ``w`` is ``measured_blend`` for the limbs in the air (arms, head, the kicking leg but its hip yaw-pitch)
    and ``measured_blend_support`` for the legs on the floor; tick 1, a tick after a reset and a tick after a
    failed one build on the measurement.
    """
    cfg = ControllerConfig(measured_blend=air, measured_blend_support=floor)
    ctrl = WholeBodyController(robot, cfg)
    names = list(robot.joint_names)
    jq, jv = [robot.idx_q(n) for n in names], [robot.idx_v(n) for n in names]
    kick_side = {"l_sole": "L", "r_sole": "R", None: ""}[kick]
    leg = ("Hip", "Knee", "Ankle")
    w = np.array([
        floor if n[1:].startswith(leg) and (n[0] != kick_side or n.endswith("HipYawPitch")) else air
        for n in names
    ])  # fmt: skip
    rng = np.random.default_rng(5)
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    v[6:] = rng.normal(0, 0.3, robot.nv - 6)
    support = ("l_sole", "r_sole") if kick is None else tuple(f for f in ("l_sole", "r_sole") if f != kick)
    ref = _stand_reference(robot, ctrl.evaluate(q, v), support=support, kick=kick)
    first = ctrl.step(q, v, ref)
    dt = ctrl.config.dt
    expected = ctrl.joint_targets(q[jq], v[jv], first.accelerations[jv], first.torques)
    assert np.array_equal(first.joint_targets, expected)
    # The measurement a tick later, off the commanded motion (as under latency or model error).
    q2, v2 = q.copy(), v.copy()
    q2[7:] += 0.01
    v2[6:] += 0.5
    second = ctrl.step(q2, v2, ref)
    a1 = first.accelerations[jv]
    q_cmd = q[jq] + v[jv] * dt + a1 * dt**2 / 2
    v_cmd = v[jv] + a1 * dt
    qb, vb = w * q2[jq] + (1 - w) * q_cmd, w * v2[jv] + (1 - w) * v_cmd
    expected = ctrl.joint_targets(qb, vb, second.accelerations[jv], second.torques)
    assert np.allclose(second.joint_targets, expected, atol=1e-12)
    # After reset (a new episode) and after a failed tick the targets build on the measurement again.
    ctrl.reset()
    third = ctrl.step(q2, v2, ref)
    assert np.allclose(third.joint_targets, ctrl.joint_targets(q2[jq], v2[jv], third.accelerations[jv], third.torques))
    solve = ctrl.solve
    ctrl.solve = lambda wbc: (_ for _ in ()).throw(QPFailure("daqp", "forced"))
    with pytest.raises(QPFailure):
        ctrl.step(q, v, ref)
    ctrl.solve = solve
    fourth = ctrl.step(q2, v2, ref)
    assert np.allclose(fourth.joint_targets, third.joint_targets, atol=1e-12)
    for name in ("measured_blend", "measured_blend_support"):
        with pytest.raises(ValueError, match=f"ControllerConfig.{name}:"):
            ControllerConfig(**{name: 0.0})


def test_dense_layout_and_qpsolvers_problem_pose_the_same_qp(robot, controller):
    """daqp on the dense layout and another solver (proxqp) on the one-sided qpsolvers problem agree, and the
    solution satisfies every row of the layout: the motor limits two-sided, the cones and the equalities."""
    rng = np.random.default_rng(3)
    q = keyframe_configuration(robot)
    v = rng.normal(scale=0.3, size=robot.nv)
    v[:6] = 0
    terms = controller.evaluate(q, v)
    cases = [
        _stand_reference(robot, terms),
        _stand_reference(robot, terms, normal_force_max={"r_sole": 5.0}),
        _stand_reference(robot, terms, support=("l_sole",), kick="r_sole"),
    ]
    for ref in cases:
        wbc = controller.builder.build(terms, ref)
        x, solver = controller.solve(wbc)
        assert solver == "daqp"
        (rows, lower, upper, sense) = wbc.constraints
        n, ni, nt = wbc.n_variables, wbc.n_ineq, wbc.n_two_sided
        assert rows.shape == (len(upper) - n, n) and lower.shape == upper.shape == sense.shape
        cx = np.concatenate([x, rows @ x])
        eq = sense == 5
        assert np.all(cx[~eq] <= upper[~eq] + 1e-7) and np.all(cx[~eq] >= lower[~eq] - 1e-7)
        np.testing.assert_allclose(cx[eq], upper[eq], atol=1e-7)
        assert np.all(lower[n + nt : n + ni] == -1e30) and eq.sum() == len(upper) - n - ni
        p = wbc.problem
        assert p.G.shape[0] == 2 * nt + (ni - nt)  # each two-sided row as a + and a - row
        sol = qpsolvers.solve_problem(p, solver="proxqp", eps_abs=1e-10, eps_rel=0.0)
        assert sol.found
        np.testing.assert_allclose(sol.x, x, atol=1e-5 * (1 + np.abs(x).max()))
        if ref.normal_force_max:
            assert wbc.wrenches(x)["r_sole"][2] <= 5.0 + 1e-7  # the unloading cap is the cone's last row


def _recorded_cycling_qp():
    """A tick's QP on which daqp's active set cycles (exit flag -2): the landing of a kick after a step under
    a model mismatch (the benchmark's randomized reset seed 1000059), recorded from the controller."""
    from pathlib import Path

    from nao_kick.controller.problem import WbcProblem

    d = np.load(Path(__file__).parent / "data" / "daqp_cycling_qp.npz")
    nv, support = int(d["nv"]), tuple(str(s) for s in d["support"])
    return WbcProblem(
        cost=(d["p"], d["c"]), constraints=(d["rows"], d["lower"], d["upper"], d["sense"]),
        n_ineq=int(d["n_ineq"]), n_two_sided=int(d["n_two_sided"]), nv=nv, support=support,
        torque_map=(np.zeros((0, 0)), np.zeros(0)), motor_map=(np.zeros((0, 0)), np.zeros(0)),
        motor_limit=np.zeros(0), task_names=(), task_jacobians=np.zeros((0, 3, nv)), task_targets=np.zeros((0, 3)),
        posture=(np.zeros((0, nv)), np.zeros(0)),
    )  # fmt: skip


def test_a_qp_daqp_cycles_on_is_solved_by_the_fallback_within_its_constraints(robot):
    """daqp fails on the recorded QP although it is feasible; the fallback (clarabel) solves it, every row
    satisfied to 1e-7, and says so; without a fallback the failure stands."""
    import daqp

    wbc = _recorded_cycling_qp()
    (p, c), (rows, lower, upper, sense) = wbc.cost, wbc.constraints
    assert daqp.solve(p, c, rows, upper, lower, sense)[2] == -2  # DAQP_EXIT_CYCLE
    x, solver = WholeBodyController(robot).solve(wbc)
    assert solver == "clarabel"
    n = wbc.n_variables
    cx = np.concatenate([x, rows @ x])
    eq = sense == 5
    assert np.all(cx[~eq] <= upper[~eq] + 1e-7) and np.all(cx[~eq] >= lower[~eq] - 1e-7)
    np.testing.assert_allclose(cx[eq], upper[eq], atol=1e-7)
    assert x.shape == (n,)
    with pytest.raises(QPFailure):
        WholeBodyController(robot, ControllerConfig(fallback_solver=None)).solve(wbc)


_FALLBACK_BITS = """
import hashlib, sys
import numpy as np
sys.path.insert(0, {tests!r})
from test_controller import _recorded_cycling_qp
from nao_kick.controller import ControllerConfig, WholeBodyController
x = WholeBodyController.solve_with(_recorded_cycling_qp(), ControllerConfig().fallback_solver)
junk = [np.empty(int(k)) for k in range(1, 40)]  # another allocation history before the second solve
y = WholeBodyController.solve_with(_recorded_cycling_qp(), ControllerConfig().fallback_solver)
print(hashlib.sha256(x.tobytes()).hexdigest(), hashlib.sha256(y.tobytes()).hexdigest())
"""


def test_the_fallbacks_solution_has_the_same_bits_in_every_process():
    """Same seed, same result, bit for bit, holds through a fallback tick: the fallback's solution of the
    recorded QP is identical in four fresh processes (each with its own hash seed and allocation history)."""
    from pathlib import Path

    code = _FALLBACK_BITS.format(tests=str(Path(__file__).parent))
    digests = set()
    for seed in range(4):
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True, env={"PYTHONHASHSEED": str(seed)}
        )
        digests.update(out.stdout.split())
    assert len(digests) == 1, digests
