"""A Python client of the Enhanced Disturbance Map pipeline (iceoryx2 0.10 shared memory).

`Pipeline.join(prefix, ipc_prefix, ipc_root)` connects; the payload structures (ctypes) come
from `_generated.py`, generated from the repository's `docs/interface.json`.
"""

from . import _generated as interface
from ._generated import *  # noqa: F401,F403  (the payload types and code tables)
from ._ipc import Domain, monotonic_ns
from .errors import ClosedError, ConnectError, EdmError, InvalidArgument, PublishError, QueryError, ReceiveError
from .pipeline import SERVICE_OUTPUTS, Pipeline, decode_name, joint_names, model_name, plan_note

__all__ = [
    "ClosedError",
    "ConnectError",
    "Domain",
    "EdmError",
    "InvalidArgument",
    "Pipeline",
    "PublishError",
    "QueryError",
    "ReceiveError",
    "SERVICE_OUTPUTS",
    "decode_name",
    "interface",
    "joint_names",
    "model_name",
    "monotonic_ns",
    "plan_note",
]
