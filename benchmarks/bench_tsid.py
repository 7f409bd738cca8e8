"""Peer benchmark: the whole-body QP tick against TSID's on the same recorded states.

Usage: python benchmarks/bench_tsid.py [--rounds N]

Records the states and task references of three simulated kicks (1 m/s forward, 0.7 m/s at 45 deg inward,
the thesis case), then times, state by state and interleaved (the order swapped every round), the
project's tick (:meth:`WholeBodyController.step`: Pinocchio terms, QP build, daqp solve, servo targets)
and TSID's (``InverseDynamicsFormulationAccForce`` with eiquadprog, driven from Python as well: references
set, problem data, solve, read-out). Prints the ratio project / TSID of the median, p90 and p99 per-tick
time, separately for single and double support, each problem's size, and where the two pose the same
problem, how far their solutions differ (:func:`agreement`).

TSID is optional and not a dependency. Without it the benchmark says so and times the project alone.
Its PyPI wheel does not run against the installed ``pin``; a build from source is in docs/results.md.

The TSID problem poses the same tasks with the same gains and weights: CoM, kick-foot position and
orientation (world-aligned; TSID's SE3 error is the project's translation error and ``log3(R_ref R^T)``),
torso orientation, posture; a ``Contact6d`` per support sole whose four points are the corners of the
project's sole rectangle (``ControllerConfig.sole_x`` and the inner and outer edges: the flat part of the
sole, not the outline to the rounded toe) shrunk by ``cop_margin``, with the per-point friction pyramid
at ``mu / sqrt 2`` (the project's pyramid) and the contact damping ``contact_kd``; joint acceleration
bounds from the project's own limits; the stall torques times ``torque_margin``. It lacks what TSID
cannot pose: the coupled hip yaw-pitch equality (and its shared motor: TSID bounds each joint by the
motor's torque), the torque-speed lines, the yaw-moment bound and the acceleration regularisation of the
floating base; the posture task absorbs the joints' ``w_qdd``. A foot's unloading cap bounds each of its
four points by a quarter of the project's bound on the foot. The kicking foot's orientation target at its
ankle's roll stop (:mod:`nao_kick.controller.ankle_stop`), which the project's tick computes from the state, is
TSID's reference, computed before the timing (:func:`peer_reference`).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import qpsolvers

from nao_kick.controller import ControllerConfig, WholeBodyController
from nao_kick.controller.qp import TickReference
from nao_kick.planner import KickRequest
from nao_kick.robot import Robot
from nao_kick_env.runner import KickSimulation

try:
    import tsid
except ImportError:  # optional peer
    tsid = None

S = 0.5**0.5
REQUESTS = {
    "forward 1 m/s": KickRequest(ball=(0.2, -0.055, 0.05), velocity=(1.0, 0, 0), foot="right"),
    "45 deg inward": KickRequest(ball=(0.2, -0.02, 0.05), velocity=(S, S, 0), foot="right"),
    "thesis": KickRequest(foot_target=(0.08, -0.06, 0.04), velocity=(0.3, 0, 0), foot="right"),
}
#: Normal force bound of a contact point where the project has none [N] (several times NAO's weight).
FZ_MAX = 1e3
#: Agreement tolerances: joint and base accelerations [rad/s^2, m/s^2]; total normal force [fraction of the weight].
TOL_QDD = 1e-4
TOL_FZ = 1e-5
#: Slack below which an inequality of the project's QP counts as active; the same for TSID's contact points [N].
ACTIVE = 1e-7
ACTIVE_N = 1e-6
MASK_LINEAR = np.array([1.0, 1, 1, 0, 0, 0])
MASK_ANGULAR = np.array([0.0, 0, 0, 1, 1, 1])


@dataclass(frozen=True)
class Sample:
    """One recorded tick: the measured state, the task references and TSID's (:func:`peer_reference`)."""

    q: np.ndarray
    v: np.ndarray
    ref: TickReference
    peer_ref: TickReference | None = None


def peer_reference(ctrl: WholeBodyController, s: Sample) -> TickReference:
    """``s.ref`` with the swinging foot's orientation target the project's tick computes from the state.

    At the kicking ankle's roll stop the project's target rolls with the shank (:mod:`nao_kick.controller.ankle_stop`);
    TSID is given that target as its reference, computed once before the timing, so that both pose one task.
    """
    if s.ref.kick_frame is None:
        return s.ref
    terms = ctrl.evaluate(s.q, s.v, local=s.ref.support, world=(s.ref.kick_frame, "torso"))
    target = ctrl.builder.kick_rotation_target(terms, s.ref)
    return dataclasses.replace(s.ref, kick_rotation=target, roll_at_ankle_stop=False)


def record() -> tuple[list[Sample], Robot]:
    """Run the kicks of :data:`REQUESTS` with the model-based engine; keep every tick's input and the robot."""
    sim = KickSimulation()
    samples = []
    for request in REQUESTS.values():
        sim.reset(request)
        while not sim.done:
            q, v = sim.state()
            samples.append(Sample(q.copy(), v.copy(), sim.engine.reference(sim.phase_tick)))
            sim.apply(sim.baseline())
    return samples, sim.robot


def _sample(pos: np.ndarray | pin.SE3, vel: np.ndarray, acc: np.ndarray) -> tsid.TrajectorySample:
    """A TSID trajectory sample (an SE3 sample if ``pos`` is a placement)."""
    if isinstance(pos, pin.SE3):
        s = tsid.TrajectorySample(12, 6)
        s.value(pos)
    else:
        s = tsid.TrajectorySample(len(pos))
        s.value(pos)
    s.derivative(vel)
    s.second_derivative(acc)
    return s


class TsidTick:
    """TSID's formulation of the tick, one prebuilt per support set (no contact switching in the timing).

    Args:
        robot: The project's robot (TSID copies its Pinocchio model).
        controller: The project's controller (configuration and acceleration bounds).

    """

    def __init__(self, robot: Robot, controller: WholeBodyController) -> None:
        self.robot = robot
        self.ctrl = controller
        self.cfg = controller.config
        self.wrapper = tsid.RobotWrapper(robot.model, tsid.RootJointType.FLOATING_BASE_SYSTEM, False)
        # Joint order of the project (robot.joint_names) -> TSID's actuated order (the model's).
        self._joint = np.array([robot.idx_v(n) - 6 for n in robot.joint_names])
        self._t = 0.0
        self.forms: dict[frozenset, dict] = {}
        for support in (("l_sole", "r_sole"), ("l_sole",), ("r_sole",)):
            self.forms[frozenset(support)] = self._build(support)

    def _contact(self, frame: str) -> tsid.Contact6d:
        """The rigid contact of one sole: four corner points, no position feedback, damped velocity."""
        cfg, m = self.cfg, self.cfg.cop_margin
        x0, x1 = cfg.sole_x[0] + m, cfg.sole_x[1] - m
        if frame.startswith("l"):
            y0, y1 = -cfg.sole_y_inner + m, cfg.sole_y_outer - m
        else:
            y0, y1 = -cfg.sole_y_outer + m, cfg.sole_y_inner - m
        points = np.array([[x0, x0, x1, x1], [y0, y1, y0, y1], [0.0, 0, 0, 0]])
        mu = cfg.friction / np.sqrt(2.0)  # TSID's pyramid bounds |f_x|, |f_y| by mu f_z per point
        c = tsid.Contact6d(frame, self.wrapper, frame, points, np.array([0.0, 0, 1]), mu, 0.0, FZ_MAX)
        c.setKp(np.zeros(6))
        c.setKd(cfg.contact_kd * np.ones(6))
        c.setRegularizationTaskWeightVector(np.ones(6))
        c.setReference(pin.SE3.Identity())  # no position feedback (Kp = 0): only its velocity matters
        return c

    def _build(self, support: tuple[str, ...]) -> dict:
        """The formulation, contacts, tasks and solver of one support set."""
        cfg, w = self.cfg, self.wrapper
        form = tsid.InverseDynamicsFormulationAccForce("tsid", w, False)
        form.computeProblemData(0.0, pin.neutral(self.robot.model), np.zeros(self.robot.nv))
        contacts = {c: self._contact(c) for c in support}
        for c in contacts.values():
            form.addRigidContact(c, cfg.w_force, 1.0, 0)
        tasks = {}
        com = tsid.TaskComEquality("com", w)
        com.setKp(cfg.com_kp * np.ones(3))
        com.setKd(cfg.com_kd * np.ones(3))
        form.addMotionTask(com, cfg.w_com, 1, 0.0)
        tasks["com"] = com
        torso = tsid.TaskSE3Equality("torso", w, "torso")
        torso.useLocalFrame(False)
        torso.setMask(MASK_ANGULAR)
        torso.setKp(cfg.torso_kp * np.ones(6))
        torso.setKd(cfg.torso_kd * np.ones(6))
        form.addMotionTask(torso, cfg.w_torso, 1, 0.0)
        tasks["torso"] = torso
        if len(support) == 1:
            kick_frame = "r_sole" if support == ("l_sole",) else "l_sole"
            for name, mask, kp, kd, weight in (
                ("kick", MASK_LINEAR, cfg.kick_kp, cfg.kick_kd, cfg.w_kick),
                ("kick_rot", MASK_ANGULAR, cfg.foot_rot_kp, cfg.foot_rot_kd, cfg.w_kick_rot),
            ):
                t = tsid.TaskSE3Equality(name, w, kick_frame)
                t.useLocalFrame(False)
                t.setMask(mask)
                t.setKp(kp * np.ones(6))
                t.setKd(kd * np.ones(6))
                form.addMotionTask(t, weight, 1, 0.0)
                tasks[name] = t
        # w_p |a - a_p|^2 + w_qdd |a|^2 = (w_p + w_qdd) |a - s a_p|^2 + const, s = w_p / (w_p + w_qdd).
        scale = cfg.w_posture / (cfg.w_posture + cfg.w_qdd)
        posture = tsid.TaskJointPosture("posture", w)
        posture.setKp(scale * cfg.posture_kp * np.ones(w.na))
        posture.setKd(scale * cfg.posture_kd * np.ones(w.na))
        form.addMotionTask(posture, cfg.w_posture + cfg.w_qdd, 1, 0.0)
        tasks["posture"] = posture
        bounds = tsid.TaskJointBounds("joint-bounds", w, cfg.dt)
        form.addMotionTask(bounds, 1.0, 0, 0.0)
        tasks["bounds"] = bounds
        act = tsid.TaskActuationBounds("torque-bounds", w)
        limit = np.empty(w.na)
        limit[self._joint] = self.robot.torque_limit * cfg.torque_margin
        act.setBounds(-limit, limit)
        form.addActuationTask(act, 1.0, 0, 0.0)
        tasks["torques"] = act  # the formulation holds references only: keep every task alive
        solver = tsid.SolverHQuadProgFast("eiquadprog")
        solver.resize(form.nVar, form.nEq, form.nIn)
        return {"form": form, "contacts": contacts, "tasks": tasks, "solver": solver}

    def sizes(self, support: tuple[str, ...]) -> tuple[int, int, int]:
        """``(variables, equality rows, inequality rows)`` (TSID's rows are two-sided) of a support set."""
        form = self.forms[frozenset(support)]["form"]
        return form.nVar, form.nEq, form.nIn

    def step(self, q: np.ndarray, v: np.ndarray, ref: TickReference) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Solve one tick; return ``q_dd (n_v,)`` and each support sole's four point forces ``(12,)`` (sole axes).

        Raises:
            RuntimeError: eiquadprog found no solution.

        """
        f = self.forms[frozenset(ref.support)]
        tasks, zero3 = f["tasks"], np.zeros(3)
        for name, c in f["contacts"].items():
            c.setMaxNormalForce(min(FZ_MAX, ref.normal_force_max.get(name, FZ_MAX) / 4))
        tasks["com"].setReference(_sample(ref.com_position, ref.com_velocity, ref.com_acceleration))
        tasks["torso"].setReference(_sample(pin.SE3(ref.torso_rotation, zero3), np.zeros(6), np.zeros(6)))
        if "kick" in tasks:
            pose = pin.SE3(ref.kick_rotation, ref.kick_position)
            tasks["kick"].setReference(
                _sample(pose, np.r_[ref.kick_velocity, zero3], np.r_[ref.kick_acceleration, zero3])
            )
            tasks["kick_rot"].setReference(_sample(pose, np.zeros(6), np.zeros(6)))
        na = len(self._joint)
        posture = np.empty(na)
        posture[self._joint] = ref.posture
        tasks["posture"].setReference(_sample(posture, np.zeros(na), np.zeros(na)))
        lo, hi = self.ctrl.builder.acceleration_bounds(q, v)
        a_lo, a_hi = np.empty(na), np.empty(na)
        a_lo[self._joint], a_hi[self._joint] = lo, hi
        tasks["bounds"].setAccelerationBounds(a_lo, a_hi)
        self._t += self.cfg.dt
        hqp = f["form"].computeProblemData(self._t, q, v)
        sol = f["solver"].solve(hqp)
        if sol.status != 0:
            raise RuntimeError(f"eiquadprog status {sol.status}")
        form = f["form"]
        return form.getAccelerations(sol), {name: form.getContactForce(name, sol) for name in f["contacts"]}

    def wrench(self, support: tuple[str, ...], name: str, forces: np.ndarray) -> np.ndarray:
        """The wrench ``(6,)`` at the sole point (sole axes) of a sole's point forces ``(12,)``."""
        return self.forms[frozenset(support)]["contacts"][name].getForceGeneratorMatrix @ forces

    def active(self, forces: dict[str, np.ndarray]) -> bool:
        """Whether any contact point is unloaded or on its friction pyramid (TSID's inequalities, in newtons)."""
        mu = self.cfg.friction / np.sqrt(2.0)
        for f in forces.values():
            f = f.reshape(4, 3)
            slack = np.r_[f[:, 2], mu * f[:, 2] - np.abs(f[:, 0]), mu * f[:, 2] - np.abs(f[:, 1])]
            if slack.min() < ACTIVE_N:
                return True
        return False


def _pct(t: list[float]) -> np.ndarray:
    """Median, p90 and p99 [ms] of times [s]."""
    return np.percentile(np.array(t) * 1e3, [50, 90, 99])


def main() -> None:
    """Record, time interleaved, print the ratios, the problem sizes and the agreement of the solutions."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5, help="timed passes over all recorded states")
    args = ap.parse_args()
    if tsid is None:
        print("TSID is not installed (import tsid failed; a build: docs/results.md): timing the project's tick alone.")
    samples, robot = record()
    ctrl = WholeBodyController(robot, ControllerConfig())
    peer = TsidTick(robot, ctrl) if tsid is not None else None
    samples = [dataclasses.replace(s, peer_ref=peer_reference(ctrl, s)) for s in samples]
    kinds = {"double": [], "single": []}
    for i, s in enumerate(samples):
        kinds["double" if len(s.ref.support) == 2 else "single"].append(i)
    times = {"wbc": [[] for _ in samples], "tsid": [[] for _ in samples]}
    failures = {"wbc": 0, "tsid": 0}

    def run(who: str, i: int, keep: bool) -> None:
        s = samples[i]
        t0 = time.perf_counter()
        try:
            ctrl.step(s.q, s.v, s.ref) if who == "wbc" else peer.step(s.q, s.v, s.peer_ref)
        except Exception:  # a failed tick is counted, not timed
            if keep:
                failures[who] += 1
            return
        dt = time.perf_counter() - t0
        if keep:
            times[who][i].append(dt)

    players = ["wbc"] + (["tsid"] if peer is not None else [])
    for r in range(args.rounds + 1):  # round 0 warms up
        for i in range(len(samples)):
            for who in players if r % 2 else players[::-1]:
                run(who, i, keep=r > 0)
    failures = {who: failures[who] // max(args.rounds, 1) for who in players}
    print(f"{len(samples)} recorded ticks ({len(kinds['double'])} double, {len(kinds['single'])} single support), "
          f"{args.rounds} rounds; failed ticks per round: {failures}")  # fmt: skip
    for kind, idx in kinds.items():
        pct = {who: _pct([t for i in idx for t in times[who][i]]) for who in players}
        p = pct["wbc"]
        line = f"{kind:>6} support: project median {p[0]:.3f} ms, p90 {p[1]:.3f}, p99 {p[2]:.3f}"
        if peer is not None:
            t = pct["tsid"]
            line += f"; TSID median {t[0]:.3f} ms, p90 {t[1]:.3f}, p99 {t[2]:.3f}"
            line += f"; ratio project/TSID median {p[0] / t[0]:.2f}, p90 {p[1] / t[1]:.2f}, p99 {p[2] / t[2]:.2f}"
        print(line)
    for kind, i in (("double", kinds["double"][0]), ("single", kinds["single"][0])):
        built = ctrl.builder.build(ctrl.evaluate(samples[i].q, samples[i].v), samples[i].ref)
        wbc = built.problem
        finite = int(np.sum(wbc.lb > -1e8) + np.sum(wbc.ub < 1e8))
        line = (f"{kind:>6} support sizes: project {wbc.P.shape[0]} variables, {wbc.A.shape[0]} equality rows, "
                f"{built.n_ineq} inequality rows ({built.n_two_sided} of them two-sided; {wbc.G.shape[0]} "
                f"one-sided) + {finite} finite bounds")  # fmt: skip
        if peer is not None:
            n, ne, ni = peer.sizes(samples[i].ref.support)
            line += f"; TSID {n} variables, {ne} equality rows, {ni} two-sided inequality rows"
        print(line)
    if peer is not None:
        for kind, idx in kinds.items():
            agreement(ctrl, peer, [samples[i] for i in idx], kind)


def agreement(ctrl: WholeBodyController, peer: TsidTick, samples: list[Sample], kind: str) -> None:
    """Compare TSID's solutions with the project's where both pose the same problem.

    The project's QP is solved again (daqp) less what TSID cannot pose: the hip yaw-pitch coupling row
    and the ``w_qdd`` term on the six floating-base accelerations. Where that solution leaves every
    inequality and bound inactive, TSID's leaves its contact points loaded inside their friction pyramids,
    and no normal-force cap applies, both are the optimum of one equality-constrained least squares. They
    then differ by eiquadprog's Hessian regularisation (``1e-8`` on every variable, against task weights of
    at least ``w_posture + w_qdd = 0.101``: a relative ``1e-7``) and the solvers' round-off: the check asks
    for :data:`TOL_QDD` on every acceleration and :data:`TOL_FZ` on the total normal force. How the load
    splits between two feet is set by the regularisation alone (``w_force`` on the wrenches against TSID's
    ``1e-8`` on its 24 point forces), so the split is shown, not checked. The project's own tick (with the
    coupling) is compared too, for scale.
    """
    weight = ctrl.robot.total_mass * 9.81
    coupled, same, total, split = [], [], [], []
    base = np.arange(6)
    for s in samples:
        cmd = ctrl.step(s.q, s.v, s.ref)
        a_t, forces = peer.step(s.q, s.v, s.peer_ref)
        coupled.append(np.abs(cmd.accelerations - a_t).max())
        pr = cmd.qp.problem
        p = pr.P.copy()
        p[base, base] -= ctrl.config.w_qdd
        x = qpsolvers.solve_qp(p, pr.q, pr.G, pr.h, pr.A[:-1], pr.b[:-1], pr.lb, pr.ub, solver="daqp")
        if x is None or np.isfinite(list(s.ref.normal_force_max.values())).any() or peer.active(forces):
            continue
        if np.any(pr.G @ x - pr.h > -ACTIVE) or np.any(x - pr.lb < ACTIVE) or np.any(pr.ub - x < ACTIVE):
            continue
        same.append(np.abs(x[: ctrl.robot.nv] - a_t).max())
        fz_p = {c: w[2] for c, w in cmd.qp.wrenches(x).items()}
        fz_t = {c: peer.wrench(s.ref.support, c, f)[2] for c, f in forces.items()}
        total.append(abs(sum(fz_p.values()) - sum(fz_t.values())) / weight)
        split.append(max(abs(fz_p[c] - fz_t[c]) for c in fz_p) / weight)
    c, d = np.array(coupled), np.array(same)
    print(f"{kind:>6} support, project tick against TSID: max |q_dd difference| median {np.median(c):.3g}, "
          f"p90 {np.percentile(c, 90):.3g}, max {c.max():.3g}"
          " rad/s^2 (its full problem: coupled hips, torque-speed lines)")  # fmt: skip
    if not len(d):
        print(f"{kind:>6} support, same problem: no tick without active inequalities")
        return
    ok = d.max() <= TOL_QDD and max(total) <= TOL_FZ
    print(f"{kind:>6} support, same problem ({len(d)} of {len(samples)} ticks): max |q_dd difference| median "
          f"{np.median(d):.2g}, max {d.max():.2g} rad/s^2 (tolerance {TOL_QDD:g}); total normal force difference "
          f"max {max(total):.2g} of the weight (tolerance {TOL_FZ:g}), per sole {max(split):.2g}: "
          f"{'agree' if ok else 'DISAGREE'}")  # fmt: skip


if __name__ == "__main__":
    main()
