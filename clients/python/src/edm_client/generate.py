"""Writes `_generated.py` (ctypes payloads, code tables, stream QoS, RPC settings) from the
interface JSON that `edm interface --format json` prints (`docs/interface.json`).

    python -m edm_client.generate docs/interface.json [--out PATH] [--check]

`--check` exits 1 (naming this command) when the file differs from what would be written.
The JSON readers sit together below (`_messages`, `_code_tables`, `_streams`, `_rpcs`,
`_constants`): a change of the JSON's shape is handled there only.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import keyword
import sys
from pathlib import Path

CTYPES = {
    "u8": "ctypes.c_uint8",
    "u16": "ctypes.c_uint16",
    "u32": "ctypes.c_uint32",
    "u64": "ctypes.c_uint64",
    "i64": "ctypes.c_int64",
    "f64": "ctypes.c_double",
}

DEFAULT_OUT = Path(__file__).with_name("_generated.py")
COMMAND = "python -m edm_client.generate docs/interface.json"


class InterfaceError(ValueError):
    """The interface JSON lacks something the generator needs (the message names it)."""


def _need(obj: dict, key: str, where: str):
    if key not in obj:
        raise InterfaceError(f"{where}: missing key {key!r}")
    return obj[key]


def _first(obj: dict, keys: tuple, where: str):
    for k in keys:
        if k in obj:
            return obj[k]
    raise InterfaceError(f"{where}: none of the keys {keys} is present")


# -- readers of the JSON -------------------------------------------------------------------


def _messages(doc: dict) -> list[dict]:
    out = []
    for m in _need(doc, "messages", "interface"):
        where = f"message {m.get('name', '?')}"
        fields = []
        for f in _need(m, "fields", where):
            element = _need(f, "element", f"{where}.{f.get('name')}")
            if element not in CTYPES:
                raise InterfaceError(f"{where}.{f['name']}: unknown element type {element!r}")
            fields.append(
                {
                    "name": _need(f, "name", where),
                    "offset": _need(f, "offset", where),
                    "size": _need(f, "size", where),
                    "element": element,
                    "shape": list(f.get("shape", [])),
                    "unit": f.get("unit", ""),
                    "frame": f.get("frame", ""),
                    "meaning": f.get("meaning", ""),
                }
            )
        out.append(
            {
                "name": _need(m, "name", where),
                "type_name": _need(m, "type_name", where),
                "size": _need(m, "size", where),
                "align": _first(m, ("align", "alignment"), where),
                "meaning": m.get("meaning", ""),
                "fields": fields,
            }
        )
    return out


def _code_tables(doc: dict) -> list[dict]:
    return [
        {
            "name": _need(t, "name", "code table"),
            "meaning": t.get("meaning", ""),
            "values": [(v["name"], int(v["code"])) for v in _need(t, "values", f"code table {t['name']}")],
        }
        for t in _need(doc, "code_tables", "interface")
    ]


def _streams(doc: dict) -> list[dict]:
    out = []
    for s in _first(doc, ("streams", "topics"), "interface"):
        where = f"stream {s.get('topic', s.get('name', '?'))}"
        if s.get("pattern", "publish_subscribe") != "publish_subscribe":
            continue
        qos = _first(s, ("qos", "settings"), where)
        out.append(
            {
                "topic": _first(s, ("topic", "suffix", "name"), where),
                "payload": _first(s, ("payload", "type", "message"), where),
                "qos": {
                    "buffer": _first(qos, ("buffer", "subscriber_max_buffer_size"), where),
                    "history": _first(qos, ("history", "history_size"), where),
                    "max_publishers": _need(qos, "max_publishers", where),
                    "max_subscribers": _need(qos, "max_subscribers", where),
                    "max_nodes": _need(qos, "max_nodes", where),
                    "subscriber_max_borrowed_samples": _first(
                        qos, ("subscriber_max_borrowed_samples", "max_borrowed_samples", "borrowed_samples"), where
                    ),
                    "safe_overflow": bool(_first(qos, ("safe_overflow", "enable_safe_overflow"), where)),
                },
            }
        )
    return out


def _event_ids(doc: dict) -> dict:
    ids = _first(doc, ("stream_event_ids", "event_ids"), "interface")
    if isinstance(ids, list):
        ids = {i["name"]: i["id"] for i in ids}
    return {k: int(ids[k]) for k in ("sample", "publisher_created", "publisher_dropped", "publisher_dead")}


def _rpcs(doc: dict) -> tuple[list[dict], dict]:
    rpc_doc = _first(doc, ("rpc", "rpcs", "queries"), "interface")
    services = rpc_doc["services"] if isinstance(rpc_doc, dict) else rpc_doc
    common = rpc_doc if isinstance(rpc_doc, dict) else {}
    out = []
    for r in services:
        where = f"rpc {r.get('topic', r.get('name', '?'))}"
        limits = _first(r, ("settings", "limits", "qos"), where)
        out.append(
            {
                "topic": _first(r, ("topic", "suffix", "name"), where),
                "request": _need(r, "request", where),
                "response": _need(r, "response", where),
                "limits": {
                    k: int(_need(limits, k, where))
                    for k in (
                        "max_clients",
                        "max_servers",
                        "max_nodes",
                        "max_active_requests_per_client",
                        "max_response_buffer_size",
                    )
                },
                "header": r.get("request_header", common.get("request_header")),
                "server_listener": r.get("server_listener_name", common.get("server_listener_name")),
                "client_listener": r.get("client_listener_name", common.get("client_listener_name")),
            }
        )
    return out, common


def _constants(doc: dict) -> dict:
    caps = _first(doc, ("capacities", "constants"), "interface")
    ipc = _first(doc, ("iceoryx2", "ipc", "settings"), "interface")
    return {
        "MAX_JOINTS": int(_need(caps, "max_joints", "capacities")),
        "MAX_WHEELS": int(_need(caps, "max_wheels", "capacities")),
        "IPC_PREFIX": _first(ipc, ("prefix", "default_prefix"), "iceoryx2 settings"),
        "IPC_ROOT": _first(ipc, ("root_path", "root", "default_root_path"), "iceoryx2 settings"),
        "MAX_ROOT_AND_PREFIX_LEN": int(
            _first(ipc, ("max_root_and_prefix_len", "max_root_and_prefix_bytes"), "iceoryx2 settings")
        ),
    }


# -- writer --------------------------------------------------------------------------------


def _ctype(element: str, shape: list[int]) -> str:
    t = CTYPES[element]
    for n in reversed(shape):
        t = f"({t} * {n})"
    return t


def _ident(name: str) -> str:
    up = "".join(c if c.isalnum() else "_" for c in name).upper()
    if not up or up[0].isdigit() or keyword.iskeyword(up):
        up = "_" + up
    return up


def render(text: str) -> str:
    """The module text for the interface JSON `text`."""
    doc = json.loads(text)
    messages = _messages(doc)
    tables = _code_tables(doc)
    streams = _streams(doc)
    event_ids = _event_ids(doc)
    rpcs, _common = _rpcs(doc)
    consts = _constants(doc)
    names = {m["name"] for m in messages}
    for s in streams:
        if s["payload"] not in names:
            raise InterfaceError(f"stream {s['topic']}: payload {s['payload']} is not among the messages")
    lines = [
        f"# Generated by `{COMMAND}`: do not edit.",
        f"# Source sha256: {hashlib.sha256(text.encode()).hexdigest()}",
        '"""The pipeline\'s payloads (ctypes, byte-identical to the Rust `#[repr(C)]` types), code',
        'tables, stream QoS and RPC settings, generated from the interface JSON."""',
        "",
        "import ctypes",
        "import enum",
        "",
    ]
    for k, v in consts.items():
        lines.append(f"{k} = {v!r}")
    lines.append("")
    for m in messages:
        lines += ["", f"class {m['name']}(ctypes.Structure):"]
        doc_lines = [m["meaning"] or m["name"], ""]
        for f in m["fields"]:
            what = ", ".join(x for x in (f["unit"], f["frame"]) if x)
            doc_lines.append(f"{f['name']}: {f['meaning']}" + (f" [{what}]" if what else ""))
        lines.append(f"    __doc__ = {chr(10).join(doc_lines)!r}")
        lines.append("    _fields_ = [")
        for f in m["fields"]:
            lines.append(f"        ({f['name']!r}, {_ctype(f['element'], f['shape'])}),")
        lines.append("    ]")
        lines.append(f"    TYPE_NAME = {m['type_name']!r}")
        lines.append("")
        lines.append("    @staticmethod")
        lines.append("    def type_name() -> str:")
        lines.append(f"        return {m['type_name']!r}")
        lines.append("")
    lines += ["", "LAYOUTS = {"]
    for m in messages:
        fields = [(f["name"], f["offset"], f["size"], f["element"], tuple(f["shape"])) for f in m["fields"]]
        lines.append(
            f"    {m['name']!r}: {{'type_name': {m['type_name']!r}, 'size': {m['size']}, 'align': {m['align']}, "
            f"'fields': {fields!r}}},"
        )
    lines += ["}", '"""Per message: iceoryx2 type name, size, alignment and (name, offset, size, element, shape)."""', ""]
    for t in tables:
        lines += ["", f"class {t['name']}(enum.IntEnum):", f"    {t['meaning'] or t['name']!r}", ""]
        for name, code in t["values"]:
            lines.append(f"    {_ident(name)} = {code}")
        lines += ["", "    @property", "    def wire_name(self) -> str:", f"        return {dict((c, n) for n, c in t['values'])!r}[int(self)]", ""]
    lines += ["", "STREAMS = {"]
    for s in streams:
        lines.append(f"    {s['topic']!r}: ({s['payload']}, {s['qos']!r}),")
    lines += ["}", '"""Topic suffix -> (payload type, QoS every end of the stream must use)."""', ""]
    lines.append(f"STREAM_EVENT_IDS = {event_ids!r}")
    lines += ["", "RPCS = {"]
    for r in rpcs:
        lines.append(f"    {r['topic']!r}: ({r['request']}, {r['response']}, {r['limits']!r}),")
    lines += ["}", ""]
    first = rpcs[0] if rpcs else {}
    lines.append(f"RPC_REQUEST_HEADER_TYPE_NAME = {first.get('header') or 'u128'!r}")
    lines.append(f"RPC_SERVER_LISTENER_NAME = {first.get('server_listener')!r}")
    lines.append(f"RPC_CLIENT_LISTENER_NAME = {first.get('client_listener')!r}")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("json", type=Path, help="docs/interface.json")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 if stale")
    args = ap.parse_args(argv)
    try:
        text = render(args.json.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError, InterfaceError) as e:
        print(f"error: {args.json}: {e}", file=sys.stderr)
        return 2
    if args.check:
        current = args.out.read_text(encoding="utf-8") if args.out.exists() else ""
        if current != text:
            print(f"{args.out} is stale: regenerate it with `{COMMAND}`", file=sys.stderr)
            return 1
        return 0
    args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
