"""The generated payload module: up to date with docs/interface.json, and byte-identical
to the Rust layouts the JSON describes (sizes, alignments, offsets, element types, names)."""

from __future__ import annotations

import ctypes
import enum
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


def test_the_command_line_checks_the_committed_file(tmp_path, capsys):
    assert generate.default_out(INTERFACE) == COMMITTED.resolve()
    assert generate.main([str(INTERFACE), "--check"]) == 0
    stale = tmp_path / "_generated.py"
    stale.write_text(COMMITTED.read_text(encoding="utf-8").replace("MAX_JOINTS = 32", "MAX_JOINTS = 31"))
    assert generate.main([str(INTERFACE), "--check", "--out", str(stale)]) == 1
    assert generate.COMMAND in capsys.readouterr().err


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
        assert ctypes.alignment(cls) == m["align"], m["name"]
        names = [f for f, _t in cls._fields_]
        assert names == [f["name"] for f in m["fields"]], m["name"]
        for (fname, ftype), f in zip(cls._fields_, m["fields"]):
            descriptor = getattr(cls, fname)
            assert (descriptor.offset, descriptor.size) == (f["offset"], f["size"]), f"{m['name']}.{fname}"
            element, shape = _element_and_shape(ftype)
            assert (element, shape) == (f["element"], f["shape"]), f"{m['name']}.{fname}"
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


def test_streams_and_queries_carry_the_interface_s_qos():
    doc = json.loads(interface_text())
    assert list(gen.STREAMS) == [t["topic"] for t in doc["topics"]]
    for t in doc["topics"]:
        payload, qos, events = gen.STREAMS[t["topic"]]
        assert payload is getattr(gen, t["payload"]) and payload.type_name() == t["payload_type_name"], t["topic"]
        assert qos == t["qos"], t["topic"]
        assert events == {k: v for k, v in t["event_service"].items() if k not in ("service_name", "event_ids")}
        assert gen.STREAM_EVENT_IDS == {i["name"]: i["id"] for i in t["event_service"]["event_ids"]}
        name = gen.SERVICE_NAME_PATTERN.replace("<topic>", t["topic"])
        assert name == t["service_name"] == t["event_service"]["service_name"], t["topic"]
    assert list(gen.RPCS) == [r["rpc"] for r in doc["rpcs"]]
    for r in doc["rpcs"]:
        request, response, qos, events = gen.RPCS[r["rpc"]]
        assert (request.type_name(), response.type_name()) == (r["request_type_name"], r["response_type_name"])
        assert qos == r["qos"], r["rpc"]
        assert events == {k: v for k, v in r["event_service"].items() if k not in ("service_name", "event_ids")}
        header = r["request_user_header"]
        u128 = edm_client._ipc._U128
        assert (u128.type_name(), ctypes.sizeof(u128), ctypes.alignment(u128)) == (
            header["type_name"],
            header["size"],
            header["align"],
        )
        assert (gen.RPC_SERVER_LISTENER_NAME, gen.RPC_CLIENT_LISTENER_NAME) == (
            r["server_listener_name"],
            r["client_listener_name"],
        )


def test_code_tables_and_capacities_equal_the_interface():
    doc = json.loads(interface_text())
    for t in doc["code_tables"] + doc["bit_flags"]:
        cls = getattr(gen, t["name"])
        assert [(m.wire_name, int(m)) for m in cls] == [(v["name"], v["code"]) for v in t["values"]], t["name"]
    for c in doc["capacities"]:
        assert getattr(gen, c["name"]) == c["value"], c["name"]
    assert (gen.IPC_PREFIX, gen.IPC_ROOT, gen.MAX_ROOT_AND_PREFIX_LEN) == (
        doc["iceoryx2"]["prefix"],
        doc["iceoryx2"]["root_path"],
        doc["iceoryx2"]["max_root_and_prefix_len"],
    )
    # Fields that carry codes name tables the module has.
    for m in doc["messages"]:
        for f in m["fields"]:
            if f["codes"]:
                assert issubclass(getattr(gen, f["codes"]), enum.Enum), f"{m['name']}.{f['name']}"


def test_the_generator_names_what_the_interface_lacks():
    doc = json.loads(interface_text())
    del doc["topics"][2]["qos"]["history_size"]
    with pytest.raises(generate.InterfaceError, match="topic wheel_command: missing key 'history_size'"):
        generate.render(json.dumps(doc))
    doc = json.loads(interface_text())
    doc["format_version"] = 2
    with pytest.raises(generate.InterfaceError, match="version 2"):
        generate.render(json.dumps(doc))
