"""Writes `_generated.py` (ctypes payloads, code tables, stream QoS, RPC settings) from the
interface JSON that `edm interface --format json` prints (`docs/interface.json`).

    python -m edm_client.generate docs/interface.json [--out PATH] [--check]

`--out` defaults to the committed `clients/python/src/edm_client/_generated.py` of the
repository holding the JSON. `--check` exits 1 (naming this command) when the file differs
from what would be written.
The JSON readers sit together below (`_messages`, `_tables`, `_topics`, `_rpcs`,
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

MODULE_OUT = Path(__file__).with_name("_generated.py")
SOURCE_OUT = Path("clients/python/src/edm_client/_generated.py")
"""The committed file, relative to the repository that holds `docs/interface.json`."""


def default_out(json_path: Path) -> Path:
    """The committed `_generated.py` of the repository of `json_path` (`<repo>/docs/…`) when
    it has one, else this module's neighbour. With a non-editable install the module's
    neighbour is in site-packages, which is why the repository's file comes first."""
    repo_file = json_path.resolve().parent.parent / SOURCE_OUT
    return repo_file if repo_file.parent.is_dir() else MODULE_OUT
COMMAND = "python -m edm_client.generate docs/interface.json"


class InterfaceError(ValueError):
    """The interface JSON lacks something the generator needs (the message names it)."""


def _need(obj: dict, key: str, where: str):
    if key not in obj:
        raise InterfaceError(f"{where}: missing key {key!r}")
    return obj[key]


# -- readers of the JSON -------------------------------------------------------------------
# Key names are those of `edm interface --format json` (format "edm-interface", version 1).

FORMAT = ("edm-interface", 1)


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
                    "shape": list(_need(f, "shape", where)),
                    "unit": f.get("unit") or "",
                    "frame": f.get("frame") or "",
                    "meaning": f.get("meaning") or "",
                    "codes": f.get("codes"),
                    "count": f.get("count"),
                }
            )
        out.append(
            {
                "name": _need(m, "name", where),
                "type_name": _need(m, "type_name", where),
                "size": _need(m, "size", where),
                "align": _need(m, "align", where),
                "meaning": m.get("meaning") or "",
                "fields": fields,
            }
        )
    return out


def _tables(doc: dict, key: str) -> list[dict]:
    return [
        {
            "name": _need(t, "name", key),
            "repr": _need(t, "repr", f"{key} {t['name']}"),
            "meaning": t.get("meaning") or "",
            "values": [
                (_need(v, "name", t["name"]), int(_need(v, "code", t["name"])))
                for v in _need(t, "values", f"{key} {t['name']}")
            ],
        }
        for t in _need(doc, key, "interface")
    ]


PUBSUB_QOS = (
    "subscriber_max_buffer_size",
    "subscriber_buffer_size",
    "history_size",
    "max_publishers",
    "max_subscribers",
    "max_nodes",
    "subscriber_max_borrowed_samples",
    "publisher_max_loaned_samples",
    "enable_safe_overflow",
)
EVENT_QOS = (
    "max_notifiers",
    "max_listeners",
    "max_nodes",
    "event_id_max_value",
    "deadline_ns",
    "notifier_created_event",
    "notifier_dropped_event",
    "notifier_dead_event",
)
RPC_QOS = (
    "max_clients",
    "max_servers",
    "max_nodes",
    "max_active_requests_per_client",
    "max_response_buffer_size",
    "max_loaned_requests",
    "max_borrowed_responses_per_pending_response",
    "enable_safe_overflow_for_requests",
    "enable_safe_overflow_for_responses",
    "enable_fire_and_forget_requests",
)


def _pick(obj: dict, keys: tuple, where: str) -> dict:
    return {k: _need(obj, k, where) for k in keys}


def _event_ids(events: dict, where: str) -> dict:
    return {_need(i, "name", where): int(_need(i, "id", where)) for i in _need(events, "event_ids", where)}


def _topics(doc: dict) -> list[dict]:
    out = []
    for t in _need(doc, "topics", "interface"):
        where = f"topic {t.get('topic', '?')}"
        events = _need(t, "event_service", where)
        out.append(
            {
                "topic": _need(t, "topic", where),
                "service_name": _need(t, "service_name", where),
                "payload": _need(t, "payload", where),
                "user_header": _need(_need(t, "user_header", where), "type_name", where),
                "qos": _pick(_need(t, "qos", where), PUBSUB_QOS, where),
                "events": _pick(events, EVENT_QOS, f"{where} event_service"),
                "event_ids": _event_ids(events, f"{where} event_service"),
            }
        )
    return out


def _rpcs(doc: dict) -> list[dict]:
    out = []
    for r in _need(doc, "rpcs", "interface"):
        where = f"rpc {r.get('rpc', '?')}"
        events = _need(r, "event_service", where)
        request_header = _need(r, "request_user_header", where)
        out.append(
            {
                "rpc": _need(r, "rpc", where),
                "service_name": _need(r, "service_name", where),
                "request": _need(r, "request", where),
                "response": _need(r, "response", where),
                "request_header": {k: _need(request_header, k, where) for k in ("type_name", "size", "align")},
                "response_header": _need(_need(r, "response_user_header", where), "type_name", where),
                "qos": _pick(_need(r, "qos", where), RPC_QOS, where),
                "events": _pick(events, EVENT_QOS, f"{where} event_service"),
                "server_listener": _need(r, "server_listener_name", where),
                "client_listener": _need(r, "client_listener_name", where),
                "server_poll_period_ns": _need(r, "server_poll_period_ns", where),
            }
        )
    return out


def _constants(doc: dict) -> dict:
    consts = {}
    for c in _need(doc, "capacities", "interface"):
        consts[_ident(_need(c, "name", "capacities"))] = int(_need(c, "value", f"capacity {c['name']}"))
    for k in ("MAX_JOINTS", "MAX_WHEELS", "NAME_BYTES"):
        if k not in consts:
            raise InterfaceError(f"capacities: {k} is missing")
    ipc = _need(doc, "iceoryx2", "interface")
    for key, name in (
        ("prefix", "IPC_PREFIX"),
        ("root_path", "IPC_ROOT"),
        ("max_root_and_prefix_len", "MAX_ROOT_AND_PREFIX_LEN"),
        ("config_file_env", "IPC_CONFIG_ENV"),
        ("prefix_env", "IPC_PREFIX_ENV"),
        ("root_path_env", "IPC_ROOT_ENV"),
        ("namespace_default", "NAMESPACE_DEFAULT"),
        ("shm_dir", "SHM_DIR"),
        ("global_mgmt_suffix", "GLOBAL_MGMT_SUFFIX"),
    ):
        consts[name] = _need(ipc, key, "iceoryx2 settings")
    if _need(ipc, "service_variant", "iceoryx2 settings") != "ipc":
        raise InterfaceError(f"iceoryx2 settings: service variant {ipc['service_variant']!r}, only 'ipc' is supported")
    return consts


def _same(items: list[dict], key: str, what: str):
    values = {repr(i[key]) for i in items}
    if len(values) != 1:
        raise InterfaceError(f"{what} differ between services ({sorted(values)}); the client expects one set")
    return items[0][key]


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


def _docstring(m: dict) -> str:
    lines = [m["meaning"] or m["name"], ""]
    for f in m["fields"]:
        notes = [x for x in (f["unit"], f["frame"]) if x]
        if f["codes"]:
            notes.append(f"codes: {f['codes']}")
        if f["count"]:
            notes.append(f"first `{f['count']}` used")
        lines.append(f"{f['name']}: {f['meaning']}" + (f" [{'; '.join(notes)}]" if notes else ""))
    return "\n".join(lines)


def render(text: str) -> str:
    """The module text for the interface JSON `text`."""
    doc = json.loads(text)
    if (doc.get("format"), doc.get("format_version")) != FORMAT:
        raise InterfaceError(
            f"format {doc.get('format')!r} version {doc.get('format_version')!r}: this generator reads {FORMAT}"
        )
    consts = _constants(doc)
    messages = _messages(doc)
    tables = _tables(doc, "code_tables")
    flags = _tables(doc, "bit_flags")
    topics = _topics(doc)
    rpcs = _rpcs(doc)
    names = {m["name"] for m in messages}
    for what, items, keys in (("topic", topics, ("payload",)), ("rpc", rpcs, ("request", "response"))):
        for i in items:
            for k in keys:
                if i[k] not in names:
                    raise InterfaceError(f"{what} {i.get('topic', i.get('rpc'))}: {k} {i[k]} is not among the messages")
    enum_names = {t["name"] for t in tables + flags}
    for m in messages:
        for f in m["fields"]:
            if f["codes"] and f["codes"] not in enum_names:
                raise InterfaceError(f"{m['name']}.{f['name']}: code table {f['codes']} is not in the interface")
    event_ids = _same(topics, "event_ids", "stream event ids")
    for k in ("sample", "publisher_created", "publisher_dropped", "publisher_dead"):
        if k not in event_ids:
            raise InterfaceError(f"stream event ids: {k!r} is missing")
    if any(t["user_header"] != "()" for t in topics):
        raise InterfaceError("a topic has a user header; this client sends none")
    if any(r["response_header"] != "()" for r in rpcs):
        raise InterfaceError("an RPC has a response user header; this client reads none")
    lines = [
        f"# Generated by `{COMMAND}`: do not edit.",
        f"# Source sha256: {hashlib.sha256(text.encode()).hexdigest()}",
        '"""The pipeline\'s payloads (ctypes, byte-identical to the Rust `#[repr(C)]` types), code',
        'tables, stream and RPC QoS, generated from the interface JSON."""',
        "",
        "import ctypes",
        "import enum",
        "",
    ]
    for k, v in consts.items():
        lines.append(f"{k} = {v!r}")
    lines.append(f"SERVICE_NAME_PATTERN = {_need(doc['iceoryx2'], 'service_name_pattern', 'iceoryx2 settings')!r}")
    lines.append("")
    for m in messages:
        lines += ["", f"class {m['name']}(ctypes.Structure):"]
        lines.append(f"    __doc__ = {_docstring(m)!r}")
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
    for base, group in (("enum.IntEnum", tables), ("enum.IntFlag", flags)):
        for t in group:
            lines += ["", f"class {t['name']}({base}):", f"    {(t['meaning'] or t['name']) + ' (' + t['repr'] + ')'!r}", ""]
            for name, code in t["values"]:
                lines.append(f"    {_ident(name)} = {code}")
            lines += [
                "",
                "    @property",
                "    def wire_name(self) -> str:",
                "        \"\"\"The name the interface JSON and the Rust side use.\"\"\"",
                f"        return {dict((c, n) for n, c in t['values'])!r}[int(self)]",
                "",
            ]
    lines += ["", "STREAMS = {"]
    for t in topics:
        lines.append(f"    {t['topic']!r}: ({t['payload']}, {t['qos']!r}, {t['events']!r}),")
    lines += [
        "}",
        '"""Topic -> (payload type, publish-subscribe QoS, QoS of its event service): every end of',
        'the stream must open both services with exactly these values."""',
        "",
    ]
    lines.append(f"STREAM_EVENT_IDS = {event_ids!r}")
    lines += ["", "RPCS = {"]
    for r in rpcs:
        lines.append(f"    {r['rpc']!r}: ({r['request']}, {r['response']}, {r['qos']!r}, {r['events']!r}),")
    lines += ["}", '"""RPC -> (request type, response type, request-response QoS, QoS of its event service)."""', ""]
    header = _same(rpcs, "request_header", "RPC request headers")
    lines.append(f"RPC_REQUEST_HEADER = {header!r}")
    lines.append(f"RPC_SERVER_LISTENER_NAME = {_same(rpcs, 'server_listener', 'RPC server listener names')!r}")
    lines.append(f"RPC_CLIENT_LISTENER_NAME = {_same(rpcs, 'client_listener', 'RPC client listener names')!r}")
    lines.append(f"RPC_SERVER_POLL_PERIOD_NS = {dict((r['rpc'], r['server_poll_period_ns']) for r in rpcs)!r}")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("json", type=Path, help="docs/interface.json")
    ap.add_argument("--out", type=Path, help=f"default: <repo>/{SOURCE_OUT} of the JSON's repository")
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 if stale")
    args = ap.parse_args(argv)
    try:
        text = render(args.json.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError, InterfaceError) as e:
        print(f"error: {args.json}: {e}", file=sys.stderr)
        return 2
    if args.out is None:
        args.out = default_out(args.json)
    if args.check:
        current = args.out.read_text(encoding="utf-8") if args.out.exists() else ""
        if current != text:
            print(f"{args.out} is stale: regenerate it with `{COMMAND}`", file=sys.stderr)
            return 1
        return 0
    args.out.write_text(text, encoding="utf-8")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
