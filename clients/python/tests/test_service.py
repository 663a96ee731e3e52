"""The Python client against the real `edm-disturbance` over real shared memory."""

from __future__ import annotations

import math
import random

import pytest
from conftest import edm_json, join, wait_until

import edm_client as ec
from edm_client import CommandRejection, EventCode

MODEL = "table2_three_link"


def start_service(procs, prefix: str, *extra: str):
    procs.start("edm-disturbance", "--model", MODEL, "--prefix", prefix, "--mode", "on-command", *extra)


def connect(procs, domain, prefix):
    p = join(domain, prefix, subscribe=ec.SERVICE_OUTPUTS)
    wait_until("the service's health", lambda: p.health(0.05) is not None, 15, procs)
    return p


def report_for(p, seq, procs):
    r = p.wait_for("disturbance_report", lambda r: r.command_sequence == seq, 5.0)
    if r is None:
        pytest.fail(f"no report for command {seq}\n{procs.log_text()}")
    return r


def close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(1.0, abs(b))


def test_reports_equal_edm_z2_for_the_same_states(procs, domain, bins):
    start_service(procs, "rep")
    rng = random.Random(7)
    with connect(procs, domain, "rep") as p:
        info = p.model_info()
        n = info.dof
        for _ in range(6):
            q = [rng.uniform(0.6 * info.position_min[j], 0.6 * info.position_max[j]) for j in range(n)]
            qd = [rng.uniform(-0.5, 0.5) * min(info.velocity_max[j], 2.0) for j in range(n)]
            qdd = [rng.uniform(-0.5, 0.5) * min(info.acceleration_max[j], 5.0) for j in range(n)]
            seq = p.publish_command(q, qd, qdd)
            r = report_for(p, seq, procs)
            # The reference: the kernel run by another process from the decimal text
            # (repr round-trips f64 exactly).
            ref = edm_json(
                bins, "z2", "--model", MODEL, "--format", "json",
                "--q", ",".join(map(repr, q)), "--qd", ",".join(map(repr, qd)), "--qdd", ",".join(map(repr, qdd)),
            )
            assert r.output_mode == ec.OutputMode.FEEDFORWARD
            assert (r.dof, r.rank, r.nullity) == (n, ref["rank"], ref["nullity"])
            for axis in range(3):
                for j in range(n):
                    assert close(r.z2[axis][j], ref["z2"][axis][j]), (axis, j)
            for k in range(min(n, 3)):
                assert close(r.singular_values[k], ref["singular_values"][k])
            assert close(r.sigma_max, max(ref["singular_values"]))
            for axis in range(3):
                assert close(r.omega_b_rad_s[axis], ref["omega_disturbance"][axis])
                assert close(r.wheel_momentum_b_nms[axis], ref["wheel_momentum"][axis])
                assert close(r.wheel_torque_b_nm[axis], ref["wheel_torque"][axis])
            # Null-space bases may differ by a rotation: compare the projectors N Nᵀ.
            ours = [[r.null_basis[k][j] for j in range(n)] for k in range(r.nullity)]
            theirs = ref["null_basis"]
            for a in range(n):
                for b in range(n):
                    pa = sum(v[a] * v[b] for v in ours)
                    pb = sum(v[a] * v[b] for v in theirs)
                    assert abs(pa - pb) <= 1e-12, (a, b)
            # An independent check of the report itself: ω = Z2 q̇.
            for axis in range(3):
                omega = sum(r.z2[axis][j] * qd[j] for j in range(n))
                assert abs(omega - r.omega_b_rad_s[axis]) <= 1e-12


def test_every_class_of_bad_command_is_rejected_and_counted(procs, domain):
    start_service(procs, "bad")
    with connect(procs, domain, "bad") as p:
        info = p.model_info()
        n = info.dof
        good = [0.1] * n
        seq = p.publish_command(good)
        report_for(p, seq, procs)

        def raw(sequence, q=None, qd=None, qdd=None, dof=n):
            c = ec.JointCommand()
            c.sequence, c.stamp_ns, c.dof = sequence, ec.monotonic_ns(), dof
            for j in range(n):
                c.q[j] = (q or good)[j]
                c.qd[j] = (qd or [0.0] * n)[j]
                c.qdd[j] = (qdd or [0.0] * n)[j]
            return c

        bad = {
            CommandRejection.NON_FINITE: raw(seq + 1, q=[math.nan] + good[1:]),
            CommandRejection.WRONG_DOF: raw(seq + 2, dof=n - 1),
            CommandRejection.POSITION_LIMIT: raw(seq + 3, q=[info.position_max[0] + 0.5] + good[1:]),
            CommandRejection.VELOCITY_LIMIT: raw(seq + 4, qd=[info.velocity_max[0] * 1.5] + [0.0] * (n - 1)),
            CommandRejection.ACCELERATION_LIMIT: raw(seq + 5, qdd=[info.acceleration_max[0] * 1.5] + [0.0] * (n - 1)),
        }
        assert math.isfinite(info.velocity_max[0]) and math.isfinite(info.acceleration_max[0])
        # The newest Health may predate the first command's: wait for one that counted it.
        before = p.wait_for("health", lambda h: h.commands_accepted >= 1, 5.0)
        assert before is not None and before.commands_accepted == 1, procs.log_text()
        assert before.rejected_by_reason[:] == [0] * ec.REJECTION_REASONS
        for reason, command in bad.items():
            p.publish_raw(command)
            # Health counts every rejection; events are rate-limited (see the interface).
            h = p.wait_for("health", lambda h, r=reason: h.rejected_by_reason[r] >= 1, 5.0)
            assert h is not None, f"{reason.name} not counted\n{procs.log_text()}"
        # The sequence rule: a good command, then at once its
        # repeat and an older one.
        accepted = p.publish_command(good)
        p.publish_raw(raw(accepted))
        p.publish_raw(raw(accepted - 1))
        bad[CommandRejection.DUPLICATE_SEQUENCE] = None
        bad[CommandRejection.OUT_OF_ORDER_SEQUENCE] = None
        h = p.wait_for("health", lambda h: sum(h.rejected_by_reason) >= len(bad), 2.0)
        # DISCONTINUOUS is edm-sim's check (next test): edm-disturbance never counts it.
        assert [h.rejected_by_reason[r] for r in range(ec.REJECTION_REASONS)] == [1, 1, 1, 1, 1, 1, 1, 0]
        assert h.commands_accepted == before.commands_accepted + 1
        details = {e.detail for e in p.receive("event", 0.5) if e.code == EventCode.COMMAND_REJECTED}
        assert details and details <= {int(r) for r in bad}
        # Still alive and computing.
        report_for(p, p.publish_command(good), procs)


def test_the_simulator_rejects_a_jump_of_its_prescribed_arm(procs, domain):
    # edm-sim has no Health stream: its rejections are Events (code, detail = reason, source).
    procs.start(
        "edm-sim", "--model", MODEL, "--prefix", "jump", "--mode", "lockstep", "--control", "free", "--step", "0.001"
    )
    with join(domain, "jump", subscribe=("sim_state", "event")) as p:
        wait_until("edm-sim's command subscriber", lambda: p.publisher("joint_command").subscriber_count() > 0, 15, procs)
        first = p.publish_command([0.2, 0.4, -0.3])
        assert p.wait_for("sim_state", lambda s: s.command_sequence == first, 5.0) is not None, procs.log_text()
        jump = p.publish_command([0.2 + 0.5, 0.4, -0.3])
        rejected = p.wait_for("event", lambda e: e.code == EventCode.COMMAND_REJECTED, 5.0)
        assert rejected is not None, procs.log_text()
        assert (rejected.detail, rejected.source) == (CommandRejection.DISCONTINUOUS, ec.Source.EDM_SIM)
        assert rejected.sequence == jump
        again = p.publish_command([0.2, 0.4, -0.3])  # continuous again: accepted
        state = p.wait_for("sim_state", lambda s: s.command_sequence == again, 5.0)
        assert state is not None, procs.log_text()
        assert state.commands_accepted == 2  # the first and the last, not the jump


def test_services_the_client_created_first_are_opened_by_the_rust_service(procs, domain):
    # The client creates every service it uses (QoS from the interface) before edm-disturbance
    # exists; other QoS would make the service's open_or_create fail (a known gap).
    with join(domain, "first", subscribe=ec.SERVICE_OUTPUTS) as p:
        p.publisher("joint_command")
        p.publisher("wheel_telemetry")
        assert p.subscriber("disturbance_report").publisher_count() == 0
        start_service(procs, "first")
        wait_until("the service's health", lambda: p.health(0.05) is not None, 15, procs)
        assert p.subscriber("disturbance_report").publisher_count() == 1
        seq = p.publish_command([0.2, 0.4, -0.3], [0.1, 0.0, 0.0])
        r = report_for(p, seq, procs)
        assert r.dof == 3 and any(abs(w) > 0 for w in r.omega_b_rad_s)


def test_model_query_is_answered(procs, domain, bins):
    start_service(procs, "info")
    with connect(procs, domain, "info") as p:
        info = p.model_info(timeout_s=2.0)
        ref = edm_json(bins, "z2", "--model", MODEL, "--format", "json", "--q", "0,0,0")
        assert ec.model_name(info) == ref["model"] == MODEL
        assert ec.joint_names(info) == ref["joint_names"]
        assert info.dof == ref["dof"] and info.period_ns == 0  # on-command mode
        assert info.pid == procs.children[0][1].pid
        for j in range(info.dof):
            assert info.position_min[j] < info.position_max[j]
            assert info.velocity_max[j] > 0 and info.acceleration_max[j] > 0


def test_a_query_without_a_server_fails_clearly(domain):
    with join(domain, "nobody") as p:
        with pytest.raises(ec.QueryError, match="no server"):
            p.model_info(timeout_s=0.2)


def test_bad_arguments_are_refused_with_their_names(domain):
    with pytest.raises(ec.InvalidArgument, match="prefix"):
        join(domain, "bad prefix")
    with pytest.raises(ec.InvalidArgument, match="ipc root"):
        ec.Domain(ipc_prefix="x_", ipc_root="relative/dir")
    with pytest.raises(ec.InvalidArgument, match="at most"):
        ec.Domain(ipc_prefix="x_", ipc_root="/tmp/" + "d" * 60)
    with join(domain, "args") as p:
        with pytest.raises(ec.InvalidArgument, match="equal"):
            p.publish_command([0.0, 0.0], [0.0])
        with pytest.raises(ec.InvalidArgument, match="at most"):
            p.publish_command([0.0] * (ec.MAX_JOINTS + 1))
        with pytest.raises(ec.InvalidArgument, match="timeout"):
            p.receive("health", math.nan)
        with pytest.raises(ec.InvalidArgument, match="unknown stream"):
            p.receive("nope", 0.0)
    with pytest.raises(ec.ClosedError):
        p.publish_command([0.0])
