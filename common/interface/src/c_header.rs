//! `clients/c/edm_msgs.h`: C11 (and C++11) declarations of every payload, rendered from the
//! [`Interface`], with `static_assert`s of every offset, size and alignment.

use core::fmt::Write;

use crate::model::{CodeTableDoc, Interface, MessageDoc};

/// `JointCommand` → `joint_command`.
fn snake(camel: &str) -> String {
    let mut out = String::new();
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// An upper-case C identifier part: anything but letters and digits becomes `_`.
fn upper(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect()
}

/// Text safe inside a C block comment.
fn comment(text: &str) -> String {
    text.replace("*/", "* /")
}

fn c_type(element: &str) -> &'static str {
    match element {
        "u8" => "uint8_t",
        "u16" => "uint16_t",
        "u32" => "uint32_t",
        "u64" => "uint64_t",
        "i64" => "int64_t",
        "f64" => "double",
        // The document only has the six element types above; anything else would not
        // compile, which the header test reports.
        _ => "edm_unknown_element_t",
    }
}

fn code_table(out: &mut String, t: &CodeTableDoc, bits: bool) {
    let prefix = format!("EDM_{}", upper(&snake(t.name.as_str())));
    let _ = writeln!(
        out,
        "/* {} ({}): {}. */",
        t.name,
        t.repr,
        comment(&t.meaning)
    );
    let _ = writeln!(out, "enum edm_{} {{", snake(&t.name));
    for v in &t.values {
        let _ = writeln!(out, "    {prefix}_{} = {},", upper(&v.name), v.code);
    }
    out.push_str("};\n");
    if !bits {
        let _ = writeln!(out, "#define {prefix}_COUNT {}", t.values.len());
    }
    out.push('\n');
}

fn message(out: &mut String, m: &MessageDoc) {
    let c_name = format!("edm_{}_t", snake(&m.name));
    let macro_name = format!("EDM_{}", upper(&snake(&m.name)));
    let _ = writeln!(out, "/* {}: {} */", m.name, comment(&m.meaning));
    let _ = writeln!(out, "#define {macro_name}_TYPE_NAME \"{}\"", m.type_name);
    let _ = writeln!(out, "#define {macro_name}_SIZE {}", m.size);
    let _ = writeln!(out, "#define {macro_name}_ALIGN {}", m.align);
    let _ = writeln!(out, "typedef struct edm_{} {{", snake(&m.name));
    for f in &m.fields {
        let dims: String = f.shape.iter().map(|d| format!("[{d}]")).collect();
        let mut note = f.meaning.clone();
        if !f.unit.is_empty() {
            let _ = write!(note, " [{}]", f.unit);
        }
        if !f.frame.is_empty() {
            let _ = write!(note, " ({} axes)", f.frame);
        }
        if let Some(c) = &f.codes {
            let _ = write!(note, " {{{c}}}");
        }
        let _ = writeln!(
            out,
            "    {} {}{dims}; /* {} */",
            c_type(&f.element),
            f.name,
            comment(&note)
        );
    }
    let _ = writeln!(out, "}} {c_name};");
    let _ = writeln!(
        out,
        "EDM_STATIC_ASSERT(sizeof({c_name}) == {}, \"{} size\");",
        m.size, m.name
    );
    let _ = writeln!(
        out,
        "EDM_STATIC_ASSERT(EDM_ALIGNOF({c_name}) == {}, \"{} alignment\");",
        m.align, m.name
    );
    for f in &m.fields {
        let _ = writeln!(
            out,
            "EDM_STATIC_ASSERT(offsetof({c_name}, {f}) == {o} && sizeof((({c_name} *)0)->{f}) == {s}, \"{m}.{f}\");",
            f = f.name,
            o = f.offset,
            s = f.size,
            m = m.name
        );
    }
    out.push('\n');
}

/// The whole header.
pub fn to_c_header(doc: &Interface) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "/* edm_msgs.h: the pipeline's payloads for C and C++ processes (iceoryx2 {} C/C++ \
         bindings).\n * Generated from docs/interface.json by the code; do not edit. \
         Regenerate: {}\n * Rules, QoS and service names: docs/INTERFACE.md. */",
        doc.iceoryx2.version, doc.generated_by
    );
    out.push_str(
        "#ifndef EDM_MSGS_H\n#define EDM_MSGS_H\n\n#include <stddef.h>\n#include <stdint.h>\n\n\
         #ifdef __cplusplus\n#define EDM_STATIC_ASSERT(c, m) static_assert(c, m)\n\
         #define EDM_ALIGNOF(t) alignof(t)\nextern \"C\" {\n#else\n\
         #define EDM_STATIC_ASSERT(c, m) _Static_assert(c, m)\n#define EDM_ALIGNOF(t) _Alignof(t)\n\
         #endif\n\n",
    );
    let _ = writeln!(
        out,
        "#define EDM_INTERFACE_FORMAT_VERSION {}\n",
        doc.format_version
    );
    for c in &doc.capacities {
        let _ = writeln!(
            out,
            "#define EDM_{} {} /* {} */",
            c.name,
            c.value,
            comment(&c.meaning)
        );
    }
    let i = &doc.iceoryx2;
    let _ = writeln!(
        out,
        "\n/* iceoryx2 settings (docs/INTERFACE.md section 1). */\n\
         #define EDM_IOX2_PREFIX \"{}\"\n#define EDM_IOX2_ROOT_PATH \"{}\"\n\
         #define EDM_DEFAULT_NAMESPACE \"{}\"\n",
        i.prefix, i.root_path, i.namespace_default
    );
    out.push_str("/* Topics: service name \"edm/<namespace>/<topic>\"; QoS every end uses. */\n");
    for t in &doc.topics {
        let p = format!("EDM_TOPIC_{}", upper(&t.topic));
        let q = &t.qos;
        let _ = writeln!(out, "#define {p} \"{}\"", t.topic);
        for (k, v) in [
            ("SUBSCRIBER_MAX_BUFFER_SIZE", q.subscriber_max_buffer_size),
            ("SUBSCRIBER_BUFFER_SIZE", q.subscriber_buffer_size),
            ("HISTORY_SIZE", q.history_size),
            ("MAX_PUBLISHERS", q.max_publishers),
            ("MAX_SUBSCRIBERS", q.max_subscribers),
            ("MAX_NODES", q.max_nodes),
            (
                "SUBSCRIBER_MAX_BORROWED_SAMPLES",
                q.subscriber_max_borrowed_samples,
            ),
        ] {
            let _ = writeln!(out, "#define {p}_{k} {v}");
        }
    }
    if let Some(t) = doc.topics.first() {
        for e in &t.event_service.event_ids {
            let _ = writeln!(
                out,
                "#define EDM_STREAM_EVENT_{} {} /* {} */",
                upper(&e.name),
                e.id,
                comment(&e.meaning)
            );
        }
    }
    out.push_str("\n/* Request-response services. */\n");
    for r in &doc.rpcs {
        let _ = writeln!(out, "#define EDM_RPC_{} \"{}\"", upper(&r.rpc), r.rpc);
    }
    if let Some(r) = doc.rpcs.first() {
        let h = &r.request_user_header;
        let _ = writeln!(
            out,
            "/* Request user header: {} */\n#define EDM_RPC_REQUEST_HEADER_TYPE_NAME \"{}\"\n\
             #define EDM_RPC_REQUEST_HEADER_SIZE {}\n#define EDM_RPC_REQUEST_HEADER_ALIGN {}\n\
             #define EDM_RPC_SERVER_LISTENER_NAME \"{}\"\n#define EDM_RPC_CLIENT_LISTENER_NAME \"{}\"\n",
            comment(&h.meaning),
            h.type_name,
            h.size,
            h.align,
            r.server_listener_name,
            r.client_listener_name
        );
    }
    for t in &doc.code_tables {
        code_table(&mut out, t, false);
    }
    for t in &doc.bit_flags {
        code_table(&mut out, t, true);
    }
    for m in &doc.messages {
        message(&mut out, m);
    }
    out.push_str("#ifdef __cplusplus\n}\n#endif\n\n#endif /* EDM_MSGS_H */\n");
    out
}
