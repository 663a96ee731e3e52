"""Fly the paper's Table 2 maneuver from Python and print the attitude the wheels hold.

Start the pipeline first (same model, same wheel cluster on both: `edm-disturbance` defaults
to `pyramid4`, `edm-sim` to `three_orthogonal`, so the simulator is told `--wheels pyramid4`):

    edm-disturbance --model table2_three_link --prefix lab --mode on-command
    edm-sim --model table2_three_link --prefix lab --mode lockstep --control wheels \\
            --feedforward external --feedback off --wheels pyramid4 --step 0.001
    python table2_commander.py --prefix lab

The arm moves from (0.3, 0.8, -0.6) to (1.6, -0.6, 1.2) rad in 2 s with a half-sine velocity
profile; one command per 1 ms simulator step (lockstep: the next command goes when the state
of the previous one arrived). Commands are C¹: each starts where the previous one's
constant-acceleration motion ends, with the acceleration of the profile at mid-step.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass

from edm_client import Pipeline

FROM = (0.3, 0.8, -0.6)
TO = (1.6, -0.6, 1.2)


def half_sine(t: float, a, b, duration: float):
    """`(q, q̇, q̈)` of the rest-to-rest half-sine profile at time `t` (s); rest outside."""
    if t <= 0.0:
        return list(a), [0.0] * len(a), [0.0] * len(a)
    if t >= duration:
        return list(b), [0.0] * len(a), [0.0] * len(a)
    tau = t / duration
    s = 0.5 * (1.0 - math.cos(math.pi * tau))
    s1 = 0.5 * math.pi * math.sin(math.pi * tau) / duration
    s2 = 0.5 * math.pi**2 * math.cos(math.pi * tau) / duration**2
    d = [bj - aj for aj, bj in zip(a, b)]
    return [aj + dj * s for aj, dj in zip(a, d)], [dj * s1 for dj in d], [dj * s2 for dj in d]


def c1_commands(a, b, duration: float, step_s: float):
    """The command stream: `(q, q̇, q̈)` per step, continuous in q and q̇."""
    q, qd, _ = half_sine(0.0, a, b, duration)
    steps = round(duration / step_s) + 1
    for k in range(steps):
        _, _, qdd = half_sine((k + 0.5) * step_s, a, b, duration)
        yield list(q), list(qd), qdd
        q = [qj + vj * step_s + 0.5 * aj * step_s * step_s for qj, vj, aj in zip(q, qd, qdd)]
        qd = [vj + aj * step_s for vj, aj in zip(qd, qdd)]


def rotation_angle(wxyz) -> float:
    """Rotation angle (rad) of a unit quaternion (w, x, y, z)."""
    v = math.sqrt(wxyz[1] ** 2 + wxyz[2] ** 2 + wxyz[3] ** 2)
    return 2.0 * math.atan2(v, abs(wxyz[0]))


@dataclass
class Result:
    commands: int
    max_attitude_rad: float
    final_attitude_rad: float
    max_sigma: float
    reports: int


def fly(p: Pipeline, duration: float = 2.0, step_s: float = 0.001, timeout_s: float = 5.0) -> Result:
    """Flies the maneuver in lockstep; raises RuntimeError if the simulator stops answering."""
    if p.wait_for("sim_state", lambda s: s.step == 0, timeout_s) is None:
        raise RuntimeError("no initial state from edm-sim (is it running in lockstep with this prefix?)")
    if p.health(timeout_s) is None:
        raise RuntimeError("no health from edm-disturbance (is it running with this prefix?)")
    p.subscriber("disturbance_report")
    worst, last, sigma, reports, k = 0.0, 0.0, 0.0, 0, 0
    for k, (q, qd, qdd) in enumerate(c1_commands(FROM, TO, duration, step_s), start=1):
        p.publish_command(q, qd, qdd)
        state = p.wait_for("sim_state", lambda s, k=k: s.step >= k, timeout_s)
        if state is None:
            raise RuntimeError(f"edm-sim did not step for command {k}")
        last = rotation_angle(state.attitude_wxyz)
        worst = max(worst, last)
        for r in p.subscriber("disturbance_report").poll():
            reports += 1
            sigma = max(sigma, r.sigma_max)
    return Result(k, worst, last, sigma, reports)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--prefix", default="default", help="topic namespace (edm/<prefix>/…)")
    ap.add_argument("--ipc-prefix", help="iceoryx2 file prefix (default: EDM_IPC_PREFIX or edm_)")
    ap.add_argument("--ipc-root", help="iceoryx2 root path (default: EDM_IPC_ROOT or /tmp/edm-iceoryx2/)")
    ap.add_argument("--duration", type=float, default=2.0, help="maneuver duration (s)")
    ap.add_argument("--step", type=float, default=0.001, help="simulator step = command period (s)")
    args = ap.parse_args(argv)
    with Pipeline.join(
        args.prefix, ipc_prefix=args.ipc_prefix, ipc_root=args.ipc_root,
        node_name="table2-commander", subscribe=("sim_state", "health"),
    ) as p:
        try:
            r = fly(p, args.duration, args.step)
        except RuntimeError as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
    print(f"commands sent:                    {r.commands}")
    print(f"reports received:                 {r.reports}")
    print(f"largest sigma_max on the way:     {r.max_sigma:.4f} rad/rad")
    print(f"largest attitude error (wheels):  {r.max_attitude_rad:.3e} rad")
    print(f"attitude error at the end:        {r.final_attitude_rad:.3e} rad")
    return 0


if __name__ == "__main__":
    sys.exit(main())
