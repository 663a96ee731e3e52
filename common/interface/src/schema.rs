//! JSON Schema (draft 2020-12) of a message written as JSON: an object with every field;
//! arrays full (capacity length), integers as JSON integers, non-finite `f64` as strings.

use edm_msgs::describe::{Encoding, FieldDesc, MessageDesc, Scalar};
use serde_json::{Map, Value, json};

fn element(s: Scalar) -> Value {
    match s {
        Scalar::U8 => json!({"type": "integer", "minimum": 0, "maximum": u8::MAX}),
        Scalar::U16 => json!({"type": "integer", "minimum": 0, "maximum": u16::MAX}),
        Scalar::U32 => json!({"type": "integer", "minimum": 0, "maximum": u32::MAX}),
        Scalar::U64 => json!({"type": "integer", "minimum": 0, "maximum": u64::MAX}),
        Scalar::I64 => json!({"type": "integer", "minimum": i64::MIN, "maximum": i64::MAX}),
        Scalar::F64 => json!({"$ref": "#/$defs/f64"}),
    }
}

fn array(items: Value, n: usize) -> Value {
    json!({"type": "array", "minItems": n, "maxItems": n, "items": items})
}

fn field(f: &FieldDesc) -> Value {
    // Text: the last dimension is the bytes of one string.
    let (mut value, dims) = match f.encoding {
        Encoding::Utf8 => (
            json!({"type": "string"}),
            &f.shape[..f.shape.len().saturating_sub(1)],
        ),
        _ => (element(f.element), &f.shape[..]),
    };
    for &n in dims.iter().rev() {
        value = array(value, n);
    }
    let mut description = f.meaning.to_owned();
    if !f.unit.is_empty() {
        description.push_str(&format!(" [{}]", f.unit));
    }
    if let Value::Object(map) = &mut value {
        map.insert("description".into(), Value::String(description));
    }
    value
}

/// Rebuilds every object with its keys in sorted order, so the output is the same whether
/// or not serde_json keeps insertion order.
pub(crate) fn canonical(value: Value) -> Value {
    match value {
        Value::Object(map) => {
            let mut entries: Vec<(String, Value)> = map.into_iter().collect();
            entries.sort_by(|a, b| a.0.cmp(&b.0));
            Value::Object(
                entries
                    .into_iter()
                    .map(|(k, v)| (k, canonical(v)))
                    .collect::<Map<_, _>>(),
            )
        }
        Value::Array(items) => Value::Array(items.into_iter().map(canonical).collect()),
        other => other,
    }
}

/// The JSON Schema of one message.
pub fn json_schema(message: &MessageDesc) -> Value {
    let properties: Map<String, Value> = message
        .fields
        .iter()
        .map(|f| (f.name.to_owned(), field(f)))
        .collect();
    let required: Vec<&str> = message.fields.iter().map(|f| f.name).collect();
    canonical(json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": format!("urn:edm:{}", message.type_name),
        "title": message.name,
        "description": message.meaning,
        "type": "object",
        "additionalProperties": false,
        "required": required,
        "properties": properties,
        "$defs": {
            "f64": {
                "anyOf": [
                    {"type": "number"},
                    {"enum": ["NaN", "Infinity", "-Infinity"]}
                ]
            }
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_has_every_field_with_full_arrays() {
        let m = edm_msgs::describe::model_info_response();
        let s = json_schema(&m);
        let props = s["properties"].as_object().unwrap();
        assert_eq!(props.len(), m.fields.len());
        assert_eq!(s["required"].as_array().unwrap().len(), m.fields.len());
        let names = &props["joint_names"];
        assert_eq!(names["maxItems"], edm_msgs::MAX_JOINTS);
        assert_eq!(names["items"]["type"], "string");
        assert_eq!(props["model_name"]["type"], "string");
        assert_eq!(props["position_min"]["items"]["$ref"], "#/$defs/f64");
        assert_eq!(props["pid"]["maximum"], u32::MAX);
        let r = json_schema(&edm_msgs::describe::stream_messages()[1]);
        let z2 = &r["properties"]["z2"];
        assert_eq!(
            (z2["minItems"].as_u64(), z2["items"]["minItems"].as_u64()),
            (Some(3), Some(32))
        );
    }
}
