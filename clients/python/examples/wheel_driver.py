"""A Python stand-in for a reaction-wheel driver: consumes the disturbance service's wheel
commands and publishes wheel telemetry, as the hardware (or `edm-sim`) would.

Each wheel command's `applied_nm` (N·m per wheel, cluster order) is applied for one
period `--step` (s): the rotor momentum grows by `applied · step` (N·m·s) and its speed
relative to the spacecraft is `momentum / rotor inertia` (rad/s). After each command the
driver publishes the new state on `wheel_telemetry`; the service replaces its own wheel
estimate with it.

    edm-disturbance --prefix lab --mode on-command
    python wheel_driver.py --prefix lab --step 0.001
"""

from __future__ import annotations

import argparse
import sys

from edm_client import OutputMode, Pipeline


class WheelDriver:
    """Rotor state of `wheel_count` wheels with one rotor inertia (kg·m²)."""

    def __init__(self, rotor_inertia_kg_m2: float, step_s: float) -> None:
        if not (rotor_inertia_kg_m2 > 0 and step_s > 0):
            raise ValueError("rotor inertia and step must be positive")
        self.inertia = rotor_inertia_kg_m2
        self.step_s = step_s
        self.momentum_nms: list[float] = []
        self.commands = 0

    def apply(self, command) -> None:
        """One period of a `WheelCommand` (zero torque in safe mode: `applied_nm` is zero then)."""
        m = command.wheel_count
        if len(self.momentum_nms) != m:
            self.momentum_nms = [0.0] * m
        for i in range(m):
            self.momentum_nms[i] += command.applied_nm[i] * self.step_s
        self.commands += 1

    def speeds_rad_s(self) -> list[float]:
        return [h / self.inertia for h in self.momentum_nms]


def run(p: Pipeline, driver: WheelDriver, max_commands: int, idle_timeout_s: float) -> WheelDriver:
    """Serves wheel commands until `max_commands` (0: no limit) or none came for `idle_timeout_s`."""
    last_sequence = 0
    for command in p.wheel_commands(timeout_s=idle_timeout_s):
        if command.output_mode != OutputMode.FEEDFORWARD or command.command_sequence == 0:
            continue  # the safe output before the first command, or while commands are stale
        if command.command_sequence == last_sequence:
            # The service republishes the newest command's output when it steps without a new
            # command (housekeeping in on-command mode): the same torque, not another period.
            continue
        last_sequence = command.command_sequence
        driver.apply(command)
        p.publish_wheel_telemetry(driver.speeds_rad_s(), driver.momentum_nms)
        if max_commands and driver.commands >= max_commands:
            break
    return driver


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--prefix", default="default")
    ap.add_argument("--ipc-prefix")
    ap.add_argument("--ipc-root")
    ap.add_argument("--step", type=float, default=0.001, help="period each command is applied for (s)")
    ap.add_argument("--rotor-inertia", type=float, default=0.05, help="kg·m² (pyramid4: 0.05)")
    ap.add_argument("--max-commands", type=int, default=0, help="stop after this many (0: no limit)")
    ap.add_argument("--idle-timeout", type=float, default=10.0, help="stop after this long without commands (s)")
    args = ap.parse_args(argv)
    driver = WheelDriver(args.rotor_inertia, args.step)
    with Pipeline.join(
        args.prefix, ipc_prefix=args.ipc_prefix, ipc_root=args.ipc_root,
        node_name="py-wheel-driver", subscribe=("wheel_command",),
    ) as p:
        p.publisher("wheel_telemetry")
        print("ready", flush=True)
        run(p, driver, args.max_commands, args.idle_timeout)
    print(f"commands applied: {driver.commands}")
    print("momentum (N·m·s): " + ", ".join(f"{h:.6e}" for h in driver.momentum_nms))
    return 0


if __name__ == "__main__":
    sys.exit(main())
