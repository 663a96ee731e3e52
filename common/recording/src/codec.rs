//! Messages as JSON, driven by the message descriptions (`edm_msgs::describe`): the same
//! source as the interface document, so nothing here repeats a field list.
//!
//! The encoding is the interface document's (arrays full, at capacity length; `u64`/`i64`
//! as JSON integers; non-finite `f64` as `"NaN"`, `"Infinity"`, `"-Infinity"`; zero-padded
//! UTF-8 fields as strings) with one change: every key carries its unit
//! ([`json_key`]: `q` in rad or m is `q_rad_or_m`; `stamp_ns` already does and stays).
//! Encoding then decoding gives back the same bytes (`f64` via the shortest representation
//! that reads back to the same bits; NaN payload bits excepted).

use edm_bus::Message;
use edm_msgs::describe::{Encoding, FieldDesc, MessageDesc, Scalar, stream_messages};
use edm_msgs::{Topic, describe};
use serde_json::Value;

/// Why a JSON message could not be turned back into a payload.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("{message}: field `{key}` is missing")]
    Missing { message: &'static str, key: String },
    #[error("{message}.{key}: expected {expected}")]
    Type {
        message: &'static str,
        key: String,
        expected: &'static str,
    },
    #[error("{message}.{key}: {value} does not fit in {element}")]
    Range {
        message: &'static str,
        key: String,
        value: String,
        element: &'static str,
    },
}

/// The unit of a field as a key suffix: `N*m*s` → `nms`, `rad/s | m/s` → `rad_s_or_m_s`,
/// `rad/s^2` → `rad_s2` (the spelling the Rust field names use).
pub fn unit_suffix(unit: &str) -> String {
    unit.split('|')
        .map(|u| {
            u.trim()
                .replace('*', "")
                .replace('/', "_")
                .replace('^', "")
                .to_lowercase()
        })
        .collect::<Vec<_>>()
        .join("_or_")
}

/// The JSON key of a field: its name, with the unit appended unless the name already ends
/// in it (`stamp_ns`, `wheel_torque_b_nm` stay; `q` becomes `q_rad_or_m`).
pub fn json_key(f: &FieldDesc) -> String {
    if f.unit.is_empty() {
        return f.name.to_owned();
    }
    let suffix = unit_suffix(f.unit);
    if f.name.ends_with(&format!("_{suffix}")) {
        f.name.to_owned()
    } else {
        format!("{}_{suffix}", f.name)
    }
}

/// The description of a stream's payload type `T`.
pub fn describe<T: Message>() -> MessageDesc {
    describe_topic(T::TOPIC).unwrap_or_else(|| unreachable_desc::<T>())
}

/// The description of the payload on stream `topic` (`None` for the RPC services).
pub fn describe_topic(topic: Topic) -> Option<MessageDesc> {
    // The stream descriptions are in topic-table order (`edm_msgs::describe`).
    let index = Topic::ALL.iter().position(|t| *t == topic)?;
    stream_messages().into_iter().nth(index)
}

/// Every stream type is described (`tests::every_stream_type_is_described`); this keeps
/// [`describe`] total without a panic path: an empty description encodes nothing.
fn unreachable_desc<T: Message>() -> MessageDesc {
    MessageDesc::of::<T>("unknown", "", Vec::new())
}

/// The bytes of a payload.
pub fn bytes_of<T: Message>(value: &T) -> &[u8] {
    // SAFETY: every payload is `#[repr(C)]` plain data (integers, floats and arrays of
    // them) whose fields tile it without padding (`MessageDesc::layout_problems` is empty
    // for every message: tested in edm-msgs and here), so all its bytes are initialised.
    unsafe { core::slice::from_raw_parts((value as *const T).cast::<u8>(), size_of::<T>()) }
}

/// A payload from its bytes (`None` if the length is wrong).
pub fn from_bytes<T: Message>(bytes: &[u8]) -> Option<T> {
    if bytes.len() != size_of::<T>() {
        return None;
    }
    // SAFETY: the length matches and every bit pattern is a valid payload (plain integers
    // and floats); `read_unaligned` has no alignment requirement.
    Some(unsafe { core::ptr::read_unaligned(bytes.as_ptr().cast::<T>()) })
}

/// A field's key and layout, prepared once per message type.
#[derive(Debug, Clone)]
struct FieldCodec {
    key: String,
    /// `"key":` as JSON, written as is before each value (escaped once, not per message).
    key_json: Vec<u8>,
    desc: FieldDesc,
}

/// Encodes and decodes one message type.
#[derive(Debug, Clone)]
pub struct Codec {
    desc: MessageDesc,
    fields: Vec<FieldCodec>,
}

impl Codec {
    /// The codec of a described message.
    pub fn new(desc: MessageDesc) -> Codec {
        let fields = desc
            .fields
            .iter()
            .map(|f| {
                let key = json_key(f);
                let mut key_json = Vec::with_capacity(key.len() + 3);
                write_json_string(&key, &mut key_json);
                key_json.push(b':');
                FieldCodec {
                    key,
                    key_json,
                    desc: f.clone(),
                }
            })
            .collect();
        Codec { desc, fields }
    }

    /// The codec of stream type `T`.
    pub fn of<T: Message>() -> Codec {
        Codec::new(describe::<T>())
    }

    /// The description it follows.
    pub fn desc(&self) -> &MessageDesc {
        &self.desc
    }

    /// The JSON keys, in field order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.fields.iter().map(|f| f.key.as_str())
    }

    /// Appends the payload `bytes` as one JSON object to `out` (keys in field order).
    /// `bytes` shorter than the description encodes the missing part as zeros.
    pub fn encode_into(&self, bytes: &[u8], out: &mut Vec<u8>) {
        out.push(b'{');
        for (i, f) in self.fields.iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            out.extend_from_slice(&f.key_json);
            let d = &f.desc;
            let region = bytes.get(d.offset..d.offset + d.size).unwrap_or(&[]);
            encode_field(d, region, out);
        }
        out.push(b'}');
    }

    /// The payload `value` as JSON text.
    pub fn encode<T: Message>(&self, value: &T) -> Vec<u8> {
        let mut out = Vec::with_capacity(256);
        self.encode_into(bytes_of(value), &mut out);
        out
    }

    /// The payload bytes of a JSON object written by [`Codec::encode_into`].
    pub fn decode_bytes(&self, json: &Value) -> Result<Vec<u8>, DecodeError> {
        let mut bytes = vec![0u8; self.desc.size];
        for f in &self.fields {
            let v = json.get(&f.key).ok_or_else(|| DecodeError::Missing {
                message: self.desc.name,
                key: f.key.clone(),
            })?;
            let d = &f.desc;
            let region = &mut bytes[d.offset..d.offset + d.size];
            decode_field(self.desc.name, &f.key, d, v, region)?;
        }
        Ok(bytes)
    }

    /// The payload of a JSON object written by [`Codec::encode`].
    pub fn decode<T: Message>(&self, json: &Value) -> Result<T, DecodeError> {
        let bytes = self.decode_bytes(json)?;
        from_bytes(&bytes).ok_or_else(|| DecodeError::Type {
            message: self.desc.name,
            key: String::new(),
            expected: "the payload size of this type",
        })
    }
}

fn write_json_string(s: &str, out: &mut Vec<u8>) {
    // serde_json escapes; writing into a Vec cannot fail.
    let _ = serde_json::to_writer(&mut *out, s);
}

fn encode_f64(x: f64, out: &mut Vec<u8>) {
    if x.to_bits() == 0 {
        // +0.0 as serde_json writes it: most of a report's numbers are the zeros of its
        // arrays at capacity length, and the writer thread encodes thousands per second.
        out.extend_from_slice(b"0.0");
    } else if x.is_nan() {
        out.extend_from_slice(b"\"NaN\"");
    } else if x == f64::INFINITY {
        out.extend_from_slice(b"\"Infinity\"");
    } else if x == f64::NEG_INFINITY {
        out.extend_from_slice(b"\"-Infinity\"");
    } else {
        // Shortest representation that reads back to the same bits.
        let _ = serde_json::to_writer(&mut *out, &x);
    }
}

fn le<const N: usize>(b: &[u8]) -> [u8; N] {
    let mut a = [0u8; N];
    let n = b.len().min(N);
    a[..n].copy_from_slice(&b[..n]);
    a
}

fn encode_scalar(s: Scalar, b: &[u8], out: &mut Vec<u8>) {
    if s != Scalar::F64 && b.iter().all(|&x| x == 0) {
        // Zero, the common case of the arrays at capacity length (as `{v}` writes it).
        out.push(b'0');
        return;
    }
    let mut write_int = |v: &dyn std::fmt::Display| {
        use std::io::Write;
        let _ = write!(out, "{v}");
    };
    match s {
        Scalar::U8 => write_int(&le::<1>(b)[0]),
        Scalar::U16 => write_int(&u16::from_le_bytes(le(b))),
        Scalar::U32 => write_int(&u32::from_le_bytes(le(b))),
        Scalar::U64 => write_int(&u64::from_le_bytes(le(b))),
        Scalar::I64 => write_int(&i64::from_le_bytes(le(b))),
        Scalar::F64 => encode_f64(f64::from_le_bytes(le(b)), out),
    }
}

/// Encodes `dims` (outermost first) of elements from `b`.
fn encode_array(d: &FieldDesc, dims: &[usize], b: &[u8], out: &mut Vec<u8>) {
    match dims.split_first() {
        None => match d.encoding {
            Encoding::Utf8 => {
                let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
                write_json_string(&String::from_utf8_lossy(&b[..end]), out);
            }
            _ => encode_scalar(d.element, b, out),
        },
        Some((&n, rest)) => {
            let stride = b.len() / n.max(1);
            out.push(b'[');
            for i in 0..n {
                if i > 0 {
                    out.push(b',');
                }
                encode_array(d, rest, &b[i * stride..(i + 1) * stride], out);
            }
            out.push(b']');
        }
    }
}

fn text_dims(d: &FieldDesc) -> &[usize] {
    match d.encoding {
        // The last dimension is the bytes of one string.
        Encoding::Utf8 => &d.shape[..d.shape.len().saturating_sub(1)],
        _ => &d.shape,
    }
}

fn encode_field(d: &FieldDesc, region: &[u8], out: &mut Vec<u8>) {
    if region.len() != d.size {
        let zeros = vec![0u8; d.size];
        encode_array(d, text_dims(d), &zeros, out);
    } else {
        encode_array(d, text_dims(d), region, out);
    }
}

fn decode_scalar(
    message: &'static str,
    key: &str,
    s: Scalar,
    v: &Value,
    b: &mut [u8],
) -> Result<(), DecodeError> {
    let type_error = |expected| DecodeError::Type {
        message,
        key: key.to_owned(),
        expected,
    };
    let range = || DecodeError::Range {
        message,
        key: key.to_owned(),
        value: v.to_string(),
        element: s.name(),
    };
    match s {
        Scalar::F64 => {
            let x = match v {
                Value::Number(n) => n.as_f64().ok_or_else(|| type_error("a number"))?,
                Value::String(t) => match t.as_str() {
                    "NaN" => f64::NAN,
                    "Infinity" => f64::INFINITY,
                    "-Infinity" => f64::NEG_INFINITY,
                    _ => {
                        return Err(type_error(
                            "a number, \"NaN\", \"Infinity\" or \"-Infinity\"",
                        ));
                    }
                },
                _ => return Err(type_error("a number")),
            };
            b.copy_from_slice(&x.to_le_bytes());
        }
        Scalar::I64 => {
            let x = v.as_i64().ok_or_else(|| type_error("an integer"))?;
            b.copy_from_slice(&x.to_le_bytes());
        }
        _ => {
            let x = v
                .as_u64()
                .ok_or_else(|| type_error("a non-negative integer"))?;
            match s {
                Scalar::U8 => b[0] = u8::try_from(x).map_err(|_| range())?,
                Scalar::U16 => {
                    b.copy_from_slice(&u16::try_from(x).map_err(|_| range())?.to_le_bytes())
                }
                Scalar::U32 => {
                    b.copy_from_slice(&u32::try_from(x).map_err(|_| range())?.to_le_bytes())
                }
                _ => b.copy_from_slice(&x.to_le_bytes()),
            }
        }
    }
    Ok(())
}

fn decode_array(
    message: &'static str,
    key: &str,
    d: &FieldDesc,
    dims: &[usize],
    v: &Value,
    b: &mut [u8],
) -> Result<(), DecodeError> {
    match dims.split_first() {
        None => match d.encoding {
            Encoding::Utf8 => {
                let text = v.as_str().ok_or_else(|| DecodeError::Type {
                    message,
                    key: key.to_owned(),
                    expected: "a string",
                })?;
                let t = text.as_bytes();
                if t.len() > b.len() {
                    return Err(DecodeError::Range {
                        message,
                        key: key.to_owned(),
                        value: text.to_owned(),
                        element: "the text capacity",
                    });
                }
                b[..t.len()].copy_from_slice(t);
                Ok(())
            }
            _ => decode_scalar(message, key, d.element, v, b),
        },
        Some((&n, rest)) => {
            let items = v
                .as_array()
                .filter(|a| a.len() == n)
                .ok_or_else(|| DecodeError::Type {
                    message,
                    key: key.to_owned(),
                    expected: "an array of the field's capacity length",
                })?;
            let stride = b.len() / n.max(1);
            for (i, item) in items.iter().enumerate() {
                decode_array(
                    message,
                    key,
                    d,
                    rest,
                    item,
                    &mut b[i * stride..(i + 1) * stride],
                )?;
            }
            Ok(())
        }
    }
}

fn decode_field(
    message: &'static str,
    key: &str,
    d: &FieldDesc,
    v: &Value,
    region: &mut [u8],
) -> Result<(), DecodeError> {
    decode_array(message, key, d, text_dims(d), v, region)
}

/// The descriptions of the request-response payloads, for the metadata.
pub fn model_info_codec() -> Codec {
    Codec::new(describe::model_info_response())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use edm_msgs::{
        DisturbanceReport, Event, Health, JointCommand, SaturationWarning, SimState, WheelCommand,
        WheelTelemetry,
    };

    #[test]
    fn the_zero_shortcuts_write_what_serde_json_writes() {
        for x in [0.0f64, -0.0, 1.5, f64::MIN_POSITIVE] {
            let mut out = Vec::new();
            encode_f64(x, &mut out);
            assert_eq!(out, serde_json::to_vec(&x).unwrap(), "{x:?}");
        }
        for (s, b) in [
            (Scalar::U8, &[0u8][..]),
            (Scalar::U32, &[0, 0, 0, 0]),
            (Scalar::U64, &[0; 8]),
            (Scalar::I64, &[0; 8]),
            (Scalar::U64, &[7, 0, 0, 0, 0, 0, 0, 0]),
        ] {
            let mut out = Vec::new();
            encode_scalar(s, b, &mut out);
            let expected = if b[0] == 0 { "0" } else { "7" };
            assert_eq!(out, expected.as_bytes());
        }
    }

    fn round_trip<T: Message + PartialEq>(value: T) {
        let codec = Codec::of::<T>();
        let text = codec.encode(&value);
        let json: Value = serde_json::from_slice(&text).unwrap();
        let back: T = codec.decode(&json).unwrap();
        assert_eq!(bytes_of(&back), bytes_of(&value), "{}", codec.desc().name);
    }

    #[test]
    fn every_stream_type_is_described_and_tiles_its_payload() {
        fn check<T: Message>() {
            let d = describe::<T>();
            // SAFETY: type_name returns the `#[type_name]` literal.
            let name = unsafe { <T as edm_ipc::ZeroCopySend>::type_name() };
            assert_eq!(d.type_name, name);
            assert_eq!(d.size, size_of::<T>());
            assert!(d.layout_problems().is_empty(), "{:?}", d.layout_problems());
        }
        check::<JointCommand>();
        check::<DisturbanceReport>();
        check::<WheelCommand>();
        check::<SaturationWarning>();
        check::<Event>();
        check::<Health>();
        check::<SimState>();
        check::<WheelTelemetry>();
    }

    #[test]
    fn keys_carry_units() {
        let keys: Vec<String> = Codec::of::<JointCommand>()
            .keys()
            .map(String::from)
            .collect();
        assert_eq!(
            keys,
            [
                "sequence",
                "stamp_ns",
                "dof",
                "reserved",
                "q_rad_or_m",
                "qd_rad_s_or_m_s",
                "qdd_rad_s2_or_m_s2"
            ]
        );
        let keys: Vec<String> = Codec::of::<DisturbanceReport>()
            .keys()
            .map(String::from)
            .collect();
        assert!(keys.contains(&"wheel_torque_b_nm".to_owned()));
        assert!(keys.contains(&"sigma_max_rad_rad".to_owned()));
        assert!(keys.contains(&"compute_time_ns".to_owned()));
    }

    #[test]
    fn encoding_round_trips_bit_for_bit_with_awkward_numbers() {
        let mut c = JointCommand::new(
            u64::MAX,
            1,
            &[0.1, -0.0, 1e-300, f64::MAX],
            &[f64::MIN_POSITIVE, 5e-324, -1.5, 2.0 / 3.0],
            &[0.0; 4],
        )
        .unwrap();
        c.reserved = 7;
        round_trip(c);
        let mut w = SaturationWarning::ZERO;
        w.time_to_saturation_s = f64::INFINITY;
        w.margin = f64::NEG_INFINITY;
        w.severity = 255;
        round_trip(w);
        let mut r = DisturbanceReport::ZERO;
        r.null_basis[31][31] = std::f64::consts::PI;
        r.z2[2][0] = -1e17;
        round_trip(r);
        let text = Codec::of::<SaturationWarning>().encode(&w);
        let json: Value = serde_json::from_slice(&text).unwrap();
        assert_eq!(json["time_to_saturation_s"], "Infinity");
    }

    #[test]
    fn many_random_doubles_read_back_to_the_same_bits() {
        // Seeded bit patterns over the whole finite range: the JSON parser must be exact
        // (serde_json's `float_roundtrip`), not merely close.
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let codec = Codec::of::<JointCommand>();
        for _ in 0..2000 {
            let mut c = JointCommand::ZERO;
            for v in c.q.iter_mut().chain(&mut c.qd).chain(&mut c.qdd) {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let f = f64::from_bits(x);
                *v = if f.is_finite() {
                    f
                } else {
                    f64::from_bits(x >> 2)
                };
            }
            let json: Value = serde_json::from_slice(&codec.encode(&c)).unwrap();
            let back: JointCommand = codec.decode(&json).unwrap();
            assert_eq!(bytes_of(&back), bytes_of(&c));
        }
    }

    #[test]
    fn nan_is_written_as_a_string_and_read_back_as_nan() {
        let mut w = SaturationWarning::ZERO;
        w.margin = f64::NAN;
        let codec = Codec::of::<SaturationWarning>();
        let json: Value = serde_json::from_slice(&codec.encode(&w)).unwrap();
        assert_eq!(json["margin"], "NaN");
        let back: SaturationWarning = codec.decode(&json).unwrap();
        assert!(back.margin.is_nan());
    }

    #[test]
    fn bad_json_names_the_field() {
        let codec = Codec::of::<Event>();
        let mut json: Value = serde_json::from_slice(&codec.encode(&Event::ZERO)).unwrap();
        json["code"] = Value::from(70000);
        let e = codec.decode::<Event>(&json).unwrap_err().to_string();
        assert!(e.contains("Event.code") && e.contains("u16"), "{e}");
        json.as_object_mut().unwrap().remove("code");
        let e = codec.decode::<Event>(&json).unwrap_err().to_string();
        assert!(e.contains("`code` is missing"), "{e}");
        let mut json: Value = serde_json::from_slice(&codec.encode(&Event::ZERO)).unwrap();
        json["value"] = Value::from("fast");
        assert!(codec.decode::<Event>(&json).is_err());
    }

    #[test]
    fn text_fields_are_strings() {
        let mut info = edm_msgs::ModelInfoResponse::ZERO;
        info.model_name = edm_msgs::encode_text("arm");
        info.joint_names[1] = edm_msgs::encode_text("elbow");
        let codec = model_info_codec();
        let mut out = Vec::new();
        // SAFETY-free path: the response is not a stream type, so go through its bytes.
        // SAFETY: ModelInfoResponse is repr(C) plain data without padding (described).
        let bytes = unsafe {
            core::slice::from_raw_parts(
                (&info as *const edm_msgs::ModelInfoResponse).cast::<u8>(),
                size_of::<edm_msgs::ModelInfoResponse>(),
            )
        };
        codec.encode_into(bytes, &mut out);
        let json: Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(json["model_name"], "arm");
        assert_eq!(json["joint_names"][1], "elbow");
        assert_eq!(codec.decode_bytes(&json).unwrap(), bytes);
    }
}
