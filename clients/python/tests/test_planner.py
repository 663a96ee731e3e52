"""The Python client asks the real `edm-planner` for plans over real shared memory."""

from __future__ import annotations

import math

from conftest import edm_json, join, wait_until

import edm_client as ec

MODEL = "table2_three_link"
FROM = [0.3, 1.0, 0.8]
TO = [1.2, -0.4, 0.9]


def start_planner(procs, domain, prefix: str):
    procs.start("edm-planner", "--model", MODEL, "--prefix", prefix)
    p = join(domain, prefix)
    wait_until("the planner serving", lambda: p.servers("plan") > 0, 20, procs)
    return p


def joint_request(request_id: int, to, duration_s: float) -> ec.PlanRequest:
    r = ec.PlanRequest()
    r.request_id = request_id
    r.dof = 3
    r.method = ec.PlanMethod.STRAIGHT
    r.profile = ec.PlanProfile.CONSTANT_ACCELERATION
    r.goal_kind = ec.PlanGoal.JOINTS
    r.duration_s = duration_s
    r.stream_rate_hz = 500.0
    for j in range(3):
        getattr(r, "from")[j] = FROM[j]  # `from` is a Python keyword
        r.to[j] = to[j]
    return r


def test_a_straight_plan_is_the_cli_s_plan_and_has_the_closed_form_peaks(procs, domain, bins):
    with start_planner(procs, domain, "pyplan") as p:
        r = p.plan(joint_request(7, TO, 2.0), timeout_s=30.0)
        assert r.request_id == 7
        assert r.status == ec.PlanStatus.PLANNED, ec.plan_note(r)
        assert r.dof == 3 and r.streaming == 0
        # Closed forms of a straight line with a constant-acceleration profile over T:
        # length |Δq|, peak joint speed 2 max|Δq_j| / T, peak acceleration 4 max|Δq_j| / T².
        dq = [b - a for a, b in zip(FROM, TO)]
        assert math.isclose(r.path_length_rad, math.hypot(*dq), rel_tol=1e-9)
        assert math.isclose(r.peak_joint_speed, 2 * max(map(abs, dq)) / 2.0, rel_tol=1e-3)
        assert math.isclose(r.peak_joint_acceleration, 4 * max(map(abs, dq)) / 4.0, rel_tol=1e-3)
        assert all(math.isclose(a, b, abs_tol=1e-12) for a, b in zip(r.final_q[:3], TO))
        assert math.isclose(r.duration_s, 2.0) and r.sample_period_ns == 2_000_000
        # The waypoints start at FROM and end at TO, in time order.
        n = r.waypoint_count
        assert 2 <= n <= ec.PLAN_WAYPOINTS
        assert all(math.isclose(a, b, abs_tol=1e-12) for a, b in zip(r.waypoints[0][:3], FROM))
        assert all(math.isclose(a, b, abs_tol=1e-12) for a, b in zip(r.waypoints[n - 1][:3], TO))
        assert all(r.waypoint_t_s[k] < r.waypoint_t_s[k + 1] for k in range(n - 1))
        # The same request through the CLI (the one planning entry point, run locally).
        cli = edm_json(
            bins, "plan", "--model", MODEL, "--method", "straight",
            f"--from={','.join(map(str, FROM))}", f"--to={','.join(map(str, TO))}",
            "--duration", "2", "--sample-period", "0.002", "--format", "json",
        )
        m = cli["metrics"]
        assert math.isclose(r.rotational_disturbance_rad, m["rotational_disturbance_rad"], rel_tol=1e-12)
        assert math.isclose(r.peak_wheel_torque_nm, m["peak_wheel_torque_nm"], rel_tol=1e-12)
        assert r.sample_count == len(cli["trajectory"]["t"])


def test_a_goal_outside_the_joint_limits_is_refused_with_the_reason(procs, domain):
    with start_planner(procs, domain, "pyrefuse") as p:
        r = p.plan(joint_request(8, [100.0, 0.0, 0.0], 2.0), timeout_s=30.0)
        assert r.request_id == 8
        assert r.status == ec.PlanStatus.INVALID_REQUEST
        note = ec.plan_note(r)
        assert "joint 'joint1' at 100 is outside its position limits" in note, note
        # And a bad argument never reaches the planner.
        try:
            p.plan("not a request")
        except ec.InvalidArgument as e:
            assert "PlanRequest" in str(e)
        else:
            raise AssertionError("a string was sent as a plan request")
