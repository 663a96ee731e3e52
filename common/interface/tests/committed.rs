//! The committed docs/interface.json, docs/INTERFACE.md and clients/c/edm_msgs.h are what
//! the code generates now, and the JSON holds everything the other two are rendered from.

use std::path::PathBuf;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn committed_files_are_up_to_date() {
    let doc = edm_interface::interface().unwrap();
    let mut stale = Vec::new();
    for (relative, generated) in edm_interface::committed_files(&doc).unwrap() {
        let committed = std::fs::read_to_string(repo_root().join(relative)).unwrap_or_default();
        if committed != generated {
            stale.push(relative);
        }
    }
    assert!(
        stale.is_empty(),
        "{stale:?} differ from what the code generates: regenerate with `{}` (from the \
         repository root) and commit them",
        edm_interface::REGENERATE
    );
}

#[test]
fn the_json_round_trips_and_renders_the_same_markdown_and_header() {
    let doc = edm_interface::interface().unwrap();
    let text = edm_interface::to_json(&doc).unwrap();
    let parsed = edm_interface::from_json(&text).unwrap();
    assert_eq!(parsed, doc);
    assert_eq!(
        edm_interface::to_markdown(&parsed),
        edm_interface::to_markdown(&doc)
    );
    assert_eq!(
        edm_interface::to_c_header(&parsed),
        edm_interface::to_c_header(&doc)
    );
}

#[test]
fn every_topic_rpc_and_code_table_is_described() {
    let doc = edm_interface::interface().unwrap();
    let names: Vec<&str> = doc
        .topics
        .iter()
        .map(|t| t.topic.as_str())
        .chain(doc.rpcs.iter().map(|r| r.rpc.as_str()))
        .collect();
    for t in edm_msgs::Topic::ALL {
        assert!(
            names.contains(&t.suffix()),
            "{} is not described",
            t.suffix()
        );
    }
    assert_eq!(names.len(), edm_msgs::Topic::ALL.len());
    // Every payload a topic or RPC names is described, and every field's code table exists.
    let messages: Vec<&str> = doc.messages.iter().map(|m| m.name.as_str()).collect();
    for t in &doc.topics {
        assert!(messages.contains(&t.payload.as_str()), "{}", t.topic);
    }
    for r in &doc.rpcs {
        assert!(messages.contains(&r.request.as_str()), "{}", r.rpc);
        assert!(messages.contains(&r.response.as_str()), "{}", r.rpc);
    }
    let tables: Vec<&str> = doc
        .code_tables
        .iter()
        .chain(&doc.bit_flags)
        .map(|t| t.name.as_str())
        .collect();
    for m in &doc.messages {
        for f in &m.fields {
            if let Some(c) = &f.codes {
                assert!(tables.contains(&c.as_str()), "{}.{}: {c}", m.name, f.name);
            }
        }
    }
    // The rules carry the service's numbers, not placeholders.
    let stale = edm_disturbance::ServiceConfig::builtin()
        .unwrap()
        .loop_settings
        .stale_timeout_ns;
    let text = format!("{} ms", stale / 1_000_000);
    let wake = doc.rules.iter().find(|r| r.id == "wake_up").unwrap();
    assert!(wake.text.contains(&text), "{}", wake.text);
}

#[test]
fn a_schema_accepts_the_shape_of_a_message_written_as_json() {
    // An independent reading of the schema: write a JointCommand as JSON the documented way
    // (full arrays, integers, non-finite as strings) and check it against the schema's
    // structural keywords.
    let c = edm_msgs::JointCommand::new(7, 9, &[0.5, f64::NAN], &[0.0; 2], &[0.0; 2]).unwrap();
    let f = |x: f64| {
        if x.is_finite() {
            serde_json::json!(x)
        } else {
            serde_json::json!("NaN")
        }
    };
    let value = serde_json::json!({
        "sequence": c.sequence, "stamp_ns": c.stamp_ns, "dof": c.dof, "reserved": c.reserved,
        "q": c.q.iter().map(|&x| f(x)).collect::<Vec<_>>(),
        "qd": c.qd.iter().map(|&x| f(x)).collect::<Vec<_>>(),
        "qdd": c.qdd.iter().map(|&x| f(x)).collect::<Vec<_>>(),
    });
    let doc = edm_interface::interface().unwrap();
    let schema = &doc.messages[0].json_schema;
    assert_eq!(schema["title"], "JointCommand");
    let props = schema["properties"].as_object().unwrap();
    let object = value.as_object().unwrap();
    assert_eq!(props.len(), object.len());
    for (name, v) in object {
        let p = &props[name];
        match p["type"].as_str() {
            Some("integer") => assert!(v.as_u64().unwrap() <= p["maximum"].as_u64().unwrap()),
            Some("array") => {
                let n = v.as_array().unwrap().len() as u64;
                assert_eq!(Some(n), p["minItems"].as_u64(), "{name}");
                assert_eq!(Some(n), p["maxItems"].as_u64(), "{name}");
            }
            other => panic!("{name}: unexpected schema type {other:?}"),
        }
    }
    let allowed = &schema["$defs"]["f64"]["anyOf"][1]["enum"];
    assert!(allowed.as_array().unwrap().contains(&value["q"][1]));
}
