"""Pinocchio's own reading of a URDF (free-flyer root), written as plain text for
bench_pinocchio.cpp, which rebuilds the same model header-only (no binary interface to the
wheel's compiled library, whose Eigen/Boost build flags a user's program cannot be sure to
match). Also writes Z2 at one joint state computed by this Python model, so the C++ program
checks that its rebuilt model is the same.

Usage: python dump_model.py URDF OUT.txt
Lines: `root MASS LEVER(3) INERTIA(9)`; `joint NAME KIND PARENT AXIS(3) ROT(9, row-major)
TRANS(3) MASS LEVER(3) INERTIA(9)` (KIND: Pinocchio's joint short name); `check Q... ` then
`z2 ROW-MAJOR(3 n)` (Q: joint angles, Z2 columns in these joints' order).
"""

import math
import sys

import numpy as np
import pinocchio as pin

KINDS = {
    "JointModelRX": (1, 0, 0), "JointModelRY": (0, 1, 0), "JointModelRZ": (0, 0, 1),
    "JointModelRUBX": (1, 0, 0), "JointModelRUBY": (0, 1, 0), "JointModelRUBZ": (0, 0, 1),
    "JointModelPX": (1, 0, 0), "JointModelPY": (0, 1, 0), "JointModelPZ": (0, 0, 1),
}
UNALIGNED = ("JointModelRevoluteUnaligned", "JointModelRevoluteUnboundedUnaligned",
             "JointModelPrismaticUnaligned")


def nums(values):
    return " ".join(repr(float(x)) for x in values)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: dump_model.py URDF OUT.txt")
    model = pin.buildModelFromUrdf(sys.argv[1], pin.JointModelFreeFlyer())
    lines = []
    root = model.inertias[1]
    lines.append(f"root {nums([root.mass])} {nums(root.lever)} {nums(root.inertia.flatten())}")
    angles = []
    for i in range(2, model.njoints):
        joint = model.joints[i]
        kind = joint.shortname()
        if kind in KINDS:
            axis = KINDS[kind]
        elif kind in UNALIGNED:
            axis = joint.extract().axis
        else:
            sys.exit(f"dump_model.py: joint {model.names[i]} is a {kind}: only 1-DOF joints")
        placement = model.jointPlacements[i]
        inertia = model.inertias[i]
        lines.append(
            f"joint {model.names[i]} {kind} {model.parents[i]} {nums(axis)} "
            f"{nums(placement.rotation.flatten())} {nums(placement.translation)} "
            f"{nums([inertia.mass])} {nums(inertia.lever)} {nums(inertia.inertia.flatten())}")
        angles.append(0.3 + 0.17 * len(angles))
    # Z2 at the check state, by this model: q in Pinocchio's layout, H by crba, Z = -A^-1 B.
    q = pin.neutral(model)
    for i, angle in zip(range(2, model.njoints), angles):
        idx, nq = model.idx_qs[i], model.nqs[i]
        q[idx:idx + nq] = [math.cos(angle), math.sin(angle)] if nq == 2 else [angle]
    data = model.createData()
    h = pin.crba(model, data, q, pin.Convention.LOCAL)
    h = np.triu(h) + np.triu(h, 1).T
    z = -np.linalg.solve(h[:6, :6], h[:6, 6:])
    lines.append(f"check {nums(angles)}")
    lines.append(f"z2 {nums(z[3:6, :].flatten())}")
    with open(sys.argv[2], "w", encoding="utf-8") as out:
        out.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
