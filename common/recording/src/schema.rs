//! The JSON Schema of a recorded message: the interface document's schema of the payload
//! (`edm_interface::json_schema`, generated from the same descriptions) with the keys the
//! recording writes ([`crate::codec::json_key`]) and each field's unit and frame.

use edm_msgs::describe::MessageDesc;
use serde_json::{Map, Value};

use crate::codec::json_key;

/// The schema name of a payload in a recording (the iceoryx2 type name, e.g.
/// `edm::JointCommand::v1`).
pub fn schema_name(desc: &MessageDesc) -> &'static str {
    desc.type_name
}

/// The JSON Schema (draft 2020-12) of `desc` as the recording writes it.
pub fn recording_schema(desc: &MessageDesc) -> Value {
    let mut schema = edm_interface::json_schema(desc);
    if let Some(props) = schema.get_mut("properties").and_then(Value::as_object_mut) {
        let mut renamed = Map::new();
        for f in &desc.fields {
            if let Some(mut p) = props.remove(f.name) {
                if let Some(obj) = p.as_object_mut() {
                    if !f.unit.is_empty() {
                        obj.insert("x-unit".into(), Value::from(f.unit));
                    }
                    if !f.frame.is_empty() {
                        obj.insert("x-frame".into(), Value::from(f.frame));
                    }
                }
                renamed.insert(json_key(f), p);
            }
        }
        *props = renamed;
    }
    if let Some(required) = schema.get_mut("required") {
        *required = Value::from(desc.fields.iter().map(json_key).collect::<Vec<_>>());
    }
    // The f64 definition written out where it is used: validators resolve a `$ref` per
    // number, several times slower on the 1 100 numbers of a report.
    if let Some(f64_def) = schema.pointer("/$defs/f64").cloned() {
        inline_ref(&mut schema, "#/$defs/f64", &f64_def);
        if let Some(obj) = schema.as_object_mut() {
            obj.remove("$defs");
        }
    }
    if let Some(id) = schema.get_mut("$id") {
        *id = Value::from(format!("urn:edm:recording:{}", desc.type_name));
    }
    schema
}

/// Replaces every `{"$ref": reference, …}` in `value` by `definition` (keeping the other
/// keys, e.g. a description).
fn inline_ref(value: &mut Value, reference: &str, definition: &Value) {
    match value {
        Value::Object(map) => {
            if map.get("$ref").and_then(Value::as_str) == Some(reference) {
                map.remove("$ref");
                if let Some(def) = definition.as_object() {
                    for (k, v) in def {
                        map.insert(k.clone(), v.clone());
                    }
                }
            }
            for v in map.values_mut() {
                inline_ref(v, reference, definition);
            }
        }
        Value::Array(items) => items
            .iter_mut()
            .for_each(|v| inline_ref(v, reference, definition)),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::codec::Codec;

    #[test]
    fn the_schema_has_exactly_the_keys_the_codec_writes() {
        for desc in edm_msgs::describe::stream_messages() {
            let schema = recording_schema(&desc);
            let codec = Codec::new(desc.clone());
            let mut keys: Vec<&str> = codec.keys().collect();
            let mut props: Vec<&str> = schema["properties"]
                .as_object()
                .unwrap()
                .keys()
                .map(String::as_str)
                .collect();
            keys.sort();
            props.sort();
            assert_eq!(keys, props, "{}", desc.name);
            assert_eq!(
                schema["required"].as_array().unwrap().len(),
                desc.fields.len()
            );
            assert_eq!(schema["additionalProperties"], false);
        }
        let s = recording_schema(&edm_msgs::describe::stream_messages()[0]);
        assert_eq!(s["properties"]["q_rad_or_m"]["x-unit"], "rad | m");
        assert_eq!(
            s["properties"]["q_rad_or_m"]["maxItems"],
            edm_msgs::MAX_JOINTS
        );
    }
}
