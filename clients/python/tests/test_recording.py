"""Acceptance of `edm demo --record`, read with independent tools: the `mcap` package opens
the file, `jsonschema` validates every message against its channel's schema, and the counts
are checked; reports are recorded without gaps (the recorder queues deep on the
latest-value topics); `edm replay --check` finds no difference in an unedited recording
(each wheel command names the telemetry its cycle used) and the first difference after one
link mass of the recorded model was edited (the file rewritten by `mcap`'s writer)."""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import jsonschema
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

# Short (validating a report's 1 100 numbers with jsonschema takes tens of milliseconds): a
# quarter of the default move in a quarter of the 2 s, so within the joint limits.
DEMO_SECONDS = 0.5
DEMO_MOVE = ("--from", "0.3,0.8,-0.6", "--to", "0.625,0.45,-0.15")
STEP_S = 0.001


@pytest.fixture(scope="module")
def recording(bins, tmp_path_factory) -> Path:
    edm = bins["edm"]
    record = edm.parent / "edm-record"
    if not record.is_file():
        pytest.fail(f"{record} not found: build it with `cargo build --bins`", pytrace=False)
    path = tmp_path_factory.mktemp("rec") / "demo.mcap"
    run = subprocess.run(
        [str(edm), "demo", "--duration", str(DEMO_SECONDS), *DEMO_MOVE, "--record", str(path)],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    return path


def read_all(path: Path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        messages = [
            (channel.topic, schema, message)
            for schema, channel, message in reader.iter_messages(log_time_order=False)
        ]
    return summary, metadata, messages


def test_every_message_matches_its_schema_and_counts_are_complete(recording):
    summary, metadata, messages = read_all(recording)
    assert summary is not None and summary.statistics is not None, "no summary / index"
    assert summary.chunk_indexes, "no chunks"
    assert all(c.compression == "zstd" for c in summary.chunk_indexes)
    meta = metadata["edm"]
    assert meta["model.spec"] == "table2_three_link"
    assert len(meta["model.sha256"]) == 64
    assert "rate_hz" in meta["config.text"]
    assert "edm-record" in meta["command_line"]

    validators = {}
    by_topic: dict[str, list] = {}
    last_log = 0
    for topic, schema, message in messages:
        assert schema is not None and schema.encoding == "jsonschema"
        if schema.id not in validators:
            s = json.loads(schema.data)
            jsonschema.Draft202012Validator.check_schema(s)
            validators[schema.id] = jsonschema.Draft202012Validator(s)
        value = json.loads(message.data)
        validators[schema.id].validate(value)
        by_topic.setdefault(topic, []).append((message, value))
        # Log times never go back (file order); publish times (the message's own stamp) are
        # wall-clock times within a second of receipt.
        assert message.log_time >= last_log
        last_log = message.log_time
        assert abs(message.log_time - message.publish_time) < 1_000_000_000, (topic, value)
        assert message.log_time > 1_600_000_000 * 10**9  # wall clock, not 1970

    steps = round(DEMO_SECONDS / STEP_S) + 1
    commands = [v["sequence"] for _m, v in by_topic["joint_command"]]
    assert commands == list(range(1, steps + 1)), "every joint command of the demo, in order"
    assert len(by_topic["disturbance_report"]) > 0.9 * steps, "reports recorded"
    assert by_topic["wheel_command"], "wheel commands recorded"
    assert {"event", "health", "sim_state", "wheel_telemetry"} <= by_topic.keys()
    first = by_topic["joint_command"][0][1]
    assert len(first["q_rad_or_m"]) == 32 and first["dof"] == 3


def test_reports_are_recorded_without_gaps(recording):
    _summary, _metadata, messages = read_all(recording)
    steps = round(DEMO_SECONDS / STEP_S) + 1
    reports = [
        json.loads(m.data)["command_sequence"] for topic, _s, m in messages if topic == "disturbance_report"
    ]
    assert reports == list(range(1, steps + 1)), "report sequence numbers without gaps"


def test_replay_check_finds_no_difference(bins, recording):
    run = subprocess.run(
        [str(bins["edm"]), "replay", str(recording), "--check"],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "no difference" in run.stdout


def rewrite_with_model(src: Path, dst: Path, edit) -> None:
    """Copies a recording with `edit` applied to the metadata's model text."""
    with open(src, "rb") as f_in, open(dst, "wb") as f_out:
        reader = make_reader(f_in)
        writer = Writer(f_out, compression=CompressionType.NONE)
        writer.start(profile="edm", library="test_recording.py")
        schema_ids, channel_ids = {}, {}
        for m in reader.iter_metadata():
            data = dict(m.metadata)
            if m.name == "edm":
                data["model.text"] = edit(data["model.text"])
            writer.add_metadata(m.name, data)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if schema.id not in schema_ids:
                schema_ids[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channel_ids:
                channel_ids[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schema_ids[schema.id], dict(channel.metadata)
                )
            writer.add_message(
                channel_ids[channel.id], message.log_time, message.data, message.publish_time, message.sequence
            )
        writer.finish()


def test_replay_check_reports_the_first_difference_after_a_mass_edit(bins, recording, tmp_path):
    edited = tmp_path / "edited.mcap"

    def heavier_link2(text: str) -> str:
        out, n = re.subn(r'(name = "link2"\nmass_kg = )1\.0', r"\g<1>1.25", text)
        assert n == 1, "the model text has link2 with mass 1.0"
        return out

    rewrite_with_model(recording, edited, heavier_link2)
    run = subprocess.run(
        [str(bins["edm"]), "replay", str(edited), "--check"],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode != 0, run.stdout + run.stderr
    line = next(l for l in run.stdout.splitlines() if l.startswith("first difference"))
    # topic, sequence, field, both values
    assert "disturbance_report of command sequence 1" in line, line
    assert "recorded" in line and "replayed" in line and "[" in line, line
