"""The generated payload module: up to date with docs/interface.json, and byte-identical
to the Rust layouts the JSON describes (sizes, alignments, offsets, element types, names)."""

from __future__ import annotations

import ctypes
import json
import subprocess
from pathlib import Path

import pytest
from conftest import REPO

import edm_client
from edm_client import _generated as gen
from edm_client import generate

INTERFACE = REPO / "docs" / "interface.json"
COMMITTED = REPO / "clients" / "python" / "src" / "edm_client" / "_generated.py"


def interface_text() -> str:
    if not INTERFACE.is_file():
        pytest.fail(f"{INTERFACE} is missing: produce it with `edm interface --format json > docs/interface.json`")
    return INTERFACE.read_text(encoding="utf-8")


def test_the_generated_module_is_up_to_date():
    expected = generate.render(interface_text())
    for path in (COMMITTED, Path(gen.__file__)):
        assert path.read_text(encoding="utf-8") == expected, f"{path} is stale: regenerate with `{generate.COMMAND}`"


def _element_and_shape(t):
    shape = []
    while issubclass(t, ctypes.Array):
        shape.append(t._length_)
        t = t._type_
    return iceoryx_name(t), shape


def iceoryx_name(t) -> str:
    from iceoryx2 import get_type_name

    return get_type_name(t)


def check_layouts(doc: dict) -> int:
    checked = 0
    for m in doc["messages"]:
        cls = getattr(gen, m["name"])
        assert cls.type_name() == m["type_name"], m["name"]
        assert ctypes.sizeof(cls) == m["size"], m["name"]
        assert ctypes.alignment(cls) == m.get("align", m.get("alignment")), m["name"]
        names = [f for f, _t in cls._fields_]
        assert names == [f["name"] for f in m["fields"]], m["name"]
        for (fname, ftype), f in zip(cls._fields_, m["fields"]):
            descriptor = getattr(cls, fname)
            assert (descriptor.offset, descriptor.size) == (f["offset"], f["size"]), f"{m['name']}.{fname}"
            element, shape = _element_and_shape(ftype)
            assert (element, shape) == (f["element"], list(f.get("shape", []))), f"{m['name']}.{fname}"
            checked += 1
        # Every byte is a field's (no hidden padding the Rust side would not have).
        assert sum(f["size"] for f in m["fields"]) == m["size"], m["name"]
    return checked


def test_ctypes_layouts_equal_the_committed_interface():
    assert check_layouts(json.loads(interface_text())) > 50


def test_ctypes_layouts_equal_the_rust_binary_s_own_description(bins):
    # Straight from the Rust types (offset_of!, size_of), not from the committed file.
    out = subprocess.run([str(bins["edm"]), "interface", "--format", "json"], capture_output=True, text=True)
    assert out.returncode == 0, f"`edm interface --format json` failed (rebuild with `cargo build --bins`): {out.stderr}"
    assert check_layouts(json.loads(out.stdout)) > 50


def test_the_bundled_iceoryx2_config_is_the_repository_s():
    bundled = Path(edm_client._ipc.bundled_config_path()).read_text(encoding="utf-8")
    assert bundled == (REPO / "configs" / "iceoryx2.toml").read_text(encoding="utf-8"), (
        "copy configs/iceoryx2.toml to clients/python/src/edm_client/iceoryx2.toml"
    )


def test_streams_and_queries_name_generated_types():
    assert set(gen.STREAMS) >= {"joint_command", "disturbance_report", "wheel_command", "event", "health"}
    for topic, (payload, qos) in gen.STREAMS.items():
        assert issubclass(payload, ctypes.Structure), topic
        assert 0 <= qos["history"] <= qos["buffer"], topic
    assert gen.RPCS["model_info"][0] is gen.ModelInfoRequest
