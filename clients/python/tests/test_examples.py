"""The examples against the real binaries: the closed-loop Table 2 commander (with `edm-sim`)
and the wheel-driver stand-in."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import REPO, join, wait_until

import edm_client as ec

EXAMPLES = REPO / "clients" / "python" / "examples"
sys.path.insert(0, str(EXAMPLES))

import table2_commander  # noqa: E402
import wheel_driver  # noqa: E402

MODEL = "table2_three_link"
CLUSTER = "pyramid4"


def start_pipeline(procs, tmp_path, prefix, control):
    # Known gap (issue 10 item 4): edm-disturbance defaults to pyramid4 and edm-sim to
    # three_orthogonal; both are given the same cluster explicitly here.
    config = tmp_path / "service.toml"
    config.write_text(f'[wheels]\nfile = "{REPO / "configs" / "wheels" / (CLUSTER + ".toml")}"\n')
    procs.start("edm-disturbance", "--model", MODEL, "--prefix", prefix, "--mode", "on-command", "--config", str(config))
    procs.start(
        "edm-sim", "--model", MODEL, "--prefix", prefix, "--mode", "lockstep", "--control", control,
        "--feedforward", "external", "--feedback", "off", "--wheels", CLUSTER, "--step", "0.001",
    )


def test_the_commander_half_sine_is_the_profile_it_claims():
    # The stream is C¹ and ends at rest at the goal; its q follows the closed form to O(dt²).
    dt, T = 0.001, 2.0
    commands = list(table2_commander.c1_commands(table2_commander.FROM, table2_commander.TO, T, dt))
    assert len(commands) == 2001
    worst = 0.0
    for k, (q, _qd, _qdd) in enumerate(commands):
        exact, _, _ = table2_commander.half_sine(k * dt, table2_commander.FROM, table2_commander.TO, T)
        worst = max(worst, max(abs(a - b) for a, b in zip(q, exact)))
    assert worst < 1e-5
    q_end, qd_end, _ = commands[-1]
    assert max(abs(a - b) for a, b in zip(q_end, table2_commander.TO)) < 1e-5
    assert max(abs(v) for v in qd_end) < 1e-5


@pytest.mark.parametrize("control", ["wheels", "free"])
def test_the_closed_loop_example_holds_the_table2_attitude(procs, domain, tmp_path, control):
    start_pipeline(procs, tmp_path, f"loop-{control}", control)
    with join(domain, f"loop-{control}", subscribe=("sim_state", "health")) as p:
        try:
            result = table2_commander.fly(p, timeout_s=15.0)
        except RuntimeError as e:
            pytest.fail(f"{e}\n{procs.log_text()}")
    assert result.commands == 2001
    if control == "wheels":
        assert result.max_attitude_rad < 1e-3, procs.log_text()
        assert result.reports >= 1
    else:
        # The same maneuver without wheels turns the spacecraft a lot: the check above can fail.
        assert result.max_attitude_rad > 0.05


def test_the_wheel_driver_example_turns_wheel_commands_into_telemetry(procs, domain, bins):
    procs.start("edm-disturbance", "--model", MODEL, "--prefix", "drv", "--mode", "on-command")
    n_commands, step = 40, 0.001
    driver = subprocess.Popen(
        [sys.executable, str(EXAMPLES / "wheel_driver.py"), "--prefix", "drv", "--ipc-prefix", domain.prefix,
         "--ipc-root", domain.root, "--step", str(step), "--max-commands", str(n_commands), "--idle-timeout", "10"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert driver.stdout.readline().strip() == "ready", driver.stderr.read()
        with join(domain, "drv", subscribe=("health", "wheel_command", "wheel_telemetry")) as p:
            wait_until("the service's health", lambda: p.health(0.05) is not None, 15, procs)
            expected: list[float] = []
            for k in range(n_commands):
                t = 0.01 * k
                seq = p.publish_command([0.3 + 0.2 * t, 0.8, -0.6], [0.2 + 0.3 * k / n_commands, -0.1, 0.05], [0.3, 0.0, 0.0])
                w = p.wait_for("wheel_command", lambda w, s=seq: w.command_sequence == s, 5.0)
                assert w is not None, procs.log_text()
                expected = expected or [0.0] * w.wheel_count
                expected = [h + w.applied_nm[i] * step for i, h in enumerate(expected)]
                tel = p.wait_for("wheel_telemetry", lambda _t: True, 5.0)
                assert tel is not None, driver.stderr.read() if driver.poll() is not None else "no telemetry"
                assert tel.wheel_count == w.wheel_count == 4
                assert all(abs(tel.momentum_nms[i] - expected[i]) <= 1e-12 for i in range(4)), (k, tel.momentum_nms[:4], expected)
                assert all(abs(tel.speed_rad_s[i] - expected[i] / 0.05) <= 1e-9 for i in range(4))
            assert max(abs(h) for h in expected) > 0, "a test with zero torque could not fail"
        out, err = driver.communicate(timeout=15)
    finally:
        if driver.poll() is None:
            driver.kill()
            driver.wait()
    assert driver.returncode == 0, err
    assert f"commands applied: {n_commands}" in out
    assert isinstance(ec.OutputMode.FEEDFORWARD, int)
