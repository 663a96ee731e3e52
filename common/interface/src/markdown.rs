//! `docs/INTERFACE.md`: the interface document for humans, rendered from the [`Interface`].

use core::fmt::Write;

use crate::model::{CodeTableDoc, EventServiceDoc, FieldDoc, HeaderDoc, Interface, MessageDoc};

/// A table cell: pipes escaped, empty cells shown as a dash.
fn cell(text: &str) -> String {
    if text.is_empty() {
        "–".to_owned()
    } else {
        text.replace('|', "\\|")
    }
}

fn opt(v: Option<u64>) -> String {
    v.map_or_else(|| "none".to_owned(), |v| v.to_string())
}

/// `f64[3][32]`.
pub(crate) fn type_text(f: &FieldDoc) -> String {
    let mut t = f.element.clone();
    for d in &f.shape {
        let _ = write!(t, "[{d}]");
    }
    t
}

fn header_text(h: &HeaderDoc) -> String {
    format!(
        "`{}` (type name `{}`, {} bytes, alignment {}): {}",
        h.rust_type, h.type_name, h.size, h.align, h.meaning
    )
}

fn event_service(out: &mut String, e: &EventServiceDoc) {
    let _ = writeln!(
        out,
        "Event service `{}`: max notifiers {}, max listeners {}, max nodes {}, event id max \
         value {}, deadline {}, notifier created/dropped/dead event {}/{}/{}.\n",
        e.service_name,
        e.max_notifiers,
        e.max_listeners,
        e.max_nodes,
        e.event_id_max_value,
        e.deadline_ns
            .map_or_else(|| "none".to_owned(), |d| format!("{d} ns")),
        opt(e.notifier_created_event),
        opt(e.notifier_dropped_event),
        opt(e.notifier_dead_event),
    );
    out.push_str("| event id | name | meaning |\n|---:|---|---|\n");
    for id in &e.event_ids {
        let _ = writeln!(out, "| {} | `{}` | {} |", id.id, id.name, cell(&id.meaning));
    }
    out.push('\n');
}

fn settings(out: &mut String, doc: &Interface) {
    let i = &doc.iceoryx2;
    out.push_str("## 1. iceoryx2 settings every client shares\n\n");
    out.push_str("| setting | value |\n|---|---|\n");
    let rows = [
        ("iceoryx2 release", i.version.clone()),
        ("service variant", format!("`{}`", i.service_variant)),
        (
            "config file",
            format!("`{}` (another: `{}`)", i.config_file, i.config_file_env),
        ),
        (
            "`global.prefix` (file prefix)",
            format!(
                "`{}` (override: `{}` / `{}`)",
                i.prefix, i.prefix_option, i.prefix_env
            ),
        ),
        (
            "`global.root-path`",
            format!(
                "`{}` (override: `{}` / `{}`)",
                i.root_path, i.root_path_option, i.root_path_env
            ),
        ),
        (
            "root path + prefix",
            format!("at most {} bytes", i.max_root_and_prefix_len),
        ),
        (
            "service names",
            format!(
                "`{}`, namespace from `{}` (default `{}`)",
                i.service_name_pattern, i.namespace_option, i.namespace_default
            ),
        ),
        (
            "node counter left in shared memory",
            format!("`{}/<prefix>…{}`", i.shm_dir, i.global_mgmt_suffix),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(out, "| {k} | {} |", cell(&v));
    }
    out.push('\n');
}

fn topics(out: &mut String, doc: &Interface) {
    out.push_str("## 3. Publish-subscribe topics\n\n");
    out.push_str(
        "Every end opens the service with these numbers (`max buffer` = \
         subscriber_max_buffer_size; `buffer` = the subscriber's buffer_size, a recorder asks \
         for the max buffer; `history` = history_size, `borrowed` = \
         subscriber_max_borrowed_samples, `loaned` = publisher_max_loaned_samples). \
         User header of every stream: ",
    );
    if let Some(t) = doc.topics.first() {
        out.push_str(&header_text(&t.user_header));
    }
    out.push_str("\n\n| topic | payload | buffer | max buffer | history | publishers | subscribers | nodes | borrowed | loaned | safe overflow |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for t in &doc.topics {
        let q = &t.qos;
        let _ = writeln!(
            out,
            "| `{}` | [`{}`](#{}) | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            t.service_name,
            t.payload,
            t.payload.to_lowercase(),
            q.subscriber_buffer_size,
            q.subscriber_max_buffer_size,
            q.history_size,
            q.max_publishers,
            q.max_subscribers,
            q.max_nodes,
            q.subscriber_max_borrowed_samples,
            q.publisher_max_loaned_samples,
            q.enable_safe_overflow
        );
    }
    out.push('\n');
    for t in &doc.topics {
        let _ = writeln!(out, "### `{}`\n", t.topic);
        let _ = writeln!(
            out,
            "Payload `{}` (type name `{}`), from {} to {}. QoS: {}.\n",
            t.payload, t.payload_type_name, t.producers, t.consumers, t.qos_reason
        );
        event_service(out, &t.event_service);
    }
}

fn rpcs(out: &mut String, doc: &Interface) {
    out.push_str("## 4. Request-response services\n\n");
    for r in &doc.rpcs {
        let q = &r.qos;
        let _ = writeln!(out, "### `{}`\n", r.rpc);
        let _ = writeln!(
            out,
            "Service `{}`: request [`{}`](#{}) (type name `{}`), response [`{}`](#{}) (type \
             name `{}`). Server: {}; poll period {}. Listener port names: server `{}`, client \
             `{}`.\n",
            r.service_name,
            r.request,
            r.request.to_lowercase(),
            r.request_type_name,
            r.response,
            r.response.to_lowercase(),
            r.response_type_name,
            r.server,
            r.server_poll_period_ns
                .map_or_else(|| "none (woken)".to_owned(), |p| format!("{p} ns")),
            r.server_listener_name,
            r.client_listener_name
        );
        let _ = writeln!(
            out,
            "- request user header: {}\n- response user header: {}",
            header_text(&r.request_user_header),
            header_text(&r.response_user_header)
        );
        let _ = writeln!(
            out,
            "- QoS: max clients {}, max servers {}, max nodes {}, max active requests per \
             client {}, max response buffer size {}, max loaned requests {}, max borrowed \
             responses per pending response {}, safe overflow for requests {} and responses \
             {}, fire-and-forget requests {}\n",
            q.max_clients,
            q.max_servers,
            q.max_nodes,
            q.max_active_requests_per_client,
            q.max_response_buffer_size,
            q.max_loaned_requests,
            q.max_borrowed_responses_per_pending_response,
            q.enable_safe_overflow_for_requests,
            q.enable_safe_overflow_for_responses,
            q.enable_fire_and_forget_requests
        );
        event_service(out, &r.event_service);
    }
}

fn message(out: &mut String, m: &MessageDoc) {
    let _ = writeln!(out, "### {}\n", m.name);
    let _ = writeln!(
        out,
        "{} Type name `{}`, {} bytes, alignment {}.\n",
        m.meaning, m.type_name, m.size, m.align
    );
    out.push_str(
        "| offset | size | field | type | unit | frame | codes / count | meaning |\n\
         |---:|---:|---|---|---|---|---|---|\n",
    );
    for f in &m.fields {
        let mut codes = Vec::new();
        if let Some(c) = &f.codes {
            codes.push(format!("[{c}](#{})", c.to_lowercase()));
        }
        if let Some(c) = &f.count {
            codes.push(format!("valid: `{c}`"));
        }
        let mut meaning = f.meaning.clone();
        if f.encoding == "utf8_zero_padded" {
            meaning.push_str(" (UTF-8, zero padded)");
        }
        let _ = writeln!(
            out,
            "| {} | {} | `{}` | `{}` | {} | {} | {} | {} |",
            f.offset,
            f.size,
            f.name,
            type_text(f),
            cell(&f.unit),
            cell(&f.frame),
            cell(&codes.join(", ")),
            cell(&meaning)
        );
    }
    out.push('\n');
}

fn code_table(out: &mut String, t: &CodeTableDoc, bits: bool) {
    let _ = writeln!(out, "### {}\n\n`{}`: {}.\n", t.name, t.repr, t.meaning);
    let _ = writeln!(
        out,
        "| {} | name |\n|---:|---|",
        if bits { "bit value" } else { "code" }
    );
    for v in &t.values {
        let _ = writeln!(out, "| {} | `{}` |", v.code, v.name);
    }
    out.push('\n');
}

/// The whole document.
pub fn to_markdown(doc: &Interface) -> String {
    let mut out = String::new();
    out.push_str("# Pipeline interface for clients in other languages\n\n");
    let _ = writeln!(
        out,
        "Generated from the code (`edm interface --format markdown`; the same content as \
         `docs/interface.json`, from which `clients/c/edm_msgs.h` is also generated). Do not \
         edit: regenerate with `{}`. Interface format version {}.\n",
        doc.generated_by, doc.format_version
    );
    out.push_str(
        "Contents: 1. iceoryx2 settings · 2. rules · 3. topics · 4. request-response · \
         5. messages · 6. code tables · 7. capacities · 8. versioning and encoding\n\n",
    );
    settings(&mut out, doc);
    out.push_str("## 2. Rules a client must follow\n\n");
    for r in &doc.rules {
        let _ = writeln!(out, "**{}** (`{}`). {}\n", r.title, r.id, r.text);
    }
    topics(&mut out, doc);
    rpcs(&mut out, doc);
    out.push_str(
        "## 5. Messages\n\nOffsets and sizes in bytes. Types are little-endian numbers; \
         `[n]` is a fixed array (outermost first). The fields tile each payload: there is no \
         implicit padding. A JSON Schema of each message is in `docs/interface.json` \
         (`messages[].json_schema`).\n\n",
    );
    for m in &doc.messages {
        message(&mut out, m);
    }
    out.push_str("## 6. Code tables\n\n");
    for t in &doc.code_tables {
        code_table(&mut out, t, false);
    }
    for t in &doc.bit_flags {
        code_table(&mut out, t, true);
    }
    out.push_str("## 7. Capacities\n\n| name | value | meaning |\n|---|---:|---|\n");
    for c in &doc.capacities {
        let _ = writeln!(out, "| `{}` | {} | {} |", c.name, c.value, cell(&c.meaning));
    }
    let _ = writeln!(
        out,
        "\n## 8. Versioning and encoding\n\n{}\n\n{}",
        doc.versioning, doc.encoding
    );
    out
}
