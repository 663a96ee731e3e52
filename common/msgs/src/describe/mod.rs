//! Machine-readable descriptions of every payload and code table, for clients in other
//! languages (`edm interface`, `docs/INTERFACE.md`, `clients/c/edm_msgs.h`).
//!
//! The layout of each field comes from the type itself: the name and offset from
//! [`core::mem::offset_of!`], the element type, array shape and size from the field's Rust
//! type (inferred by a projection closure through [`Shape`]). Only what the types cannot
//! say — unit, frame, meaning, which code table a number carries — is written here, once.
//! [`MessageDesc::layout_problems`] finds fields missing from a description (a byte of the
//! payload no field covers) and overlaps.

mod code_tables;
mod rpc_messages;
mod stream_messages;

use core::mem::{align_of, size_of};

use iceoryx2::prelude::ZeroCopySend;

pub use code_tables::code_tables;
pub use rpc_messages::{model_info_request, model_info_response, plan_request, plan_response};
pub use stream_messages::stream_messages;

/// The element type of a field (scalars and the elements of arrays). Little-endian on every
/// platform the pipeline runs on (x86_64, aarch64): the payloads are the host's bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scalar {
    U8,
    U16,
    U32,
    U64,
    I64,
    F64,
}

impl Scalar {
    /// The Rust spelling (`u8`, …, `f64`), also used in the JSON.
    pub fn name(self) -> &'static str {
        match self {
            Scalar::U8 => "u8",
            Scalar::U16 => "u16",
            Scalar::U32 => "u32",
            Scalar::U64 => "u64",
            Scalar::I64 => "i64",
            Scalar::F64 => "f64",
        }
    }

    /// Bytes of one element.
    pub fn size(self) -> usize {
        match self {
            Scalar::U8 => size_of::<u8>(),
            Scalar::U16 => size_of::<u16>(),
            Scalar::U32 => size_of::<u32>(),
            Scalar::U64 => size_of::<u64>(),
            Scalar::I64 => size_of::<i64>(),
            Scalar::F64 => size_of::<f64>(),
        }
    }
}

/// A field type the descriptions understand: a scalar or a (nested) fixed array of them.
pub trait Shape {
    /// The innermost element type.
    const ELEMENT: Scalar;
    /// Appends the array dimensions, outermost first (nothing for a scalar).
    fn dims(out: &mut Vec<usize>);
}

macro_rules! scalar_shape {
    ($($t:ty => $s:ident),+) => {
        $(impl Shape for $t {
            const ELEMENT: Scalar = Scalar::$s;
            fn dims(_: &mut Vec<usize>) {}
        })+
    };
}
scalar_shape!(u8 => U8, u16 => U16, u32 => U32, u64 => U64, i64 => I64, f64 => F64);

impl<T: Shape, const N: usize> Shape for [T; N] {
    const ELEMENT: Scalar = T::ELEMENT;
    fn dims(out: &mut Vec<usize>) {
        out.push(N);
        T::dims(out);
    }
}

/// How the bytes of a field are to be read beyond their element type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// Numbers.
    Plain,
    /// UTF-8 text, zero padded (the last dimension holds the bytes).
    Utf8,
    /// Reserved: writers put zeros, readers ignore it.
    Reserved,
}

impl Encoding {
    /// The JSON spelling.
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Plain => "plain",
            Encoding::Utf8 => "utf8_zero_padded",
            Encoding::Reserved => "reserved",
        }
    }
}

/// One field of a payload.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldDesc {
    /// The Rust field name (also the C name).
    pub name: &'static str,
    /// Byte offset from the start of the payload.
    pub offset: usize,
    /// Bytes.
    pub size: usize,
    /// Element type.
    pub element: Scalar,
    /// Array dimensions, outermost first; empty for a scalar.
    pub shape: Vec<usize>,
    /// Unit of the numbers (`""`: none, e.g. counts and codes).
    pub unit: &'static str,
    /// Axes of a vector (`body`: spacecraft body axes, `inertial`; `""`: not a vector).
    pub frame: &'static str,
    /// What it means.
    pub meaning: &'static str,
    /// The code table ([`CodeTable::name`]) whose codes it carries, if any.
    pub codes: Option<&'static str>,
    /// The field whose value is the number of valid entries of the first dimension
    /// (the rest are zero), if any.
    pub count: Option<&'static str>,
    pub encoding: Encoding,
}

impl FieldDesc {
    /// A field of type `F` at `offset`; `_project` only tells the compiler `F` (use the
    /// [`field!`](crate::field) macro, which takes name and offset from the struct).
    pub fn of<M, F: Shape>(name: &'static str, offset: usize, _project: fn(&M) -> &F) -> Self {
        let mut shape = Vec::new();
        F::dims(&mut shape);
        FieldDesc {
            name,
            offset,
            size: size_of::<F>(),
            element: F::ELEMENT,
            shape,
            unit: "",
            frame: "",
            meaning: "",
            codes: None,
            count: None,
            encoding: Encoding::Plain,
        }
    }
    pub fn unit(self, unit: &'static str) -> Self {
        FieldDesc { unit, ..self }
    }
    pub fn frame(self, frame: &'static str) -> Self {
        FieldDesc { frame, ..self }
    }
    pub fn means(self, meaning: &'static str) -> Self {
        FieldDesc { meaning, ..self }
    }
    pub fn codes(self, table: &'static str) -> Self {
        FieldDesc {
            codes: Some(table),
            ..self
        }
    }
    pub fn count(self, field: &'static str) -> Self {
        FieldDesc {
            count: Some(field),
            ..self
        }
    }
    pub fn utf8(self) -> Self {
        FieldDesc {
            encoding: Encoding::Utf8,
            ..self
        }
    }
    pub fn reserved(self) -> Self {
        FieldDesc {
            encoding: Encoding::Reserved,
            meaning: "reserved: write zeros, ignore when reading",
            ..self
        }
    }
    /// Elements in the field (1 for a scalar).
    pub fn elements(&self) -> usize {
        self.shape.iter().product()
    }
}

/// A [`FieldDesc`] of `Type::field`: name, offset and type taken from the struct.
#[macro_export]
macro_rules! field {
    ($t:ty, $f:ident) => {
        $crate::describe::FieldDesc::of::<$t, _>(
            stringify!($f),
            core::mem::offset_of!($t, $f),
            |m: &$t| &m.$f,
        )
    };
}

/// One payload type.
#[derive(Debug, Clone, PartialEq)]
pub struct MessageDesc {
    /// The Rust (and C) type name, e.g. `JointCommand`.
    pub name: &'static str,
    /// iceoryx2's type name (`#[type_name]`), which every peer must declare identically.
    pub type_name: &'static str,
    /// `size_of` (bytes).
    pub size: usize,
    /// `align_of` (bytes).
    pub align: usize,
    pub meaning: &'static str,
    /// In offset order.
    pub fields: Vec<FieldDesc>,
}

impl MessageDesc {
    /// The description of `T`, size, alignment and type name from the type.
    pub fn of<T: ZeroCopySend>(
        name: &'static str,
        meaning: &'static str,
        fields: Vec<FieldDesc>,
    ) -> Self {
        MessageDesc {
            name,
            // SAFETY: type_name only returns the literal of the `#[type_name]` attribute.
            type_name: unsafe { <T as ZeroCopySend>::type_name() },
            size: size_of::<T>(),
            align: align_of::<T>(),
            meaning,
            fields,
        }
    }

    /// What is wrong with the field list: gaps (bytes no field describes, e.g. a field
    /// added to the struct but not here, or implicit padding), overlaps, fields out of
    /// order, sizes that do not match the shape. Empty when the fields tile the payload.
    pub fn layout_problems(&self) -> Vec<String> {
        let mut problems = Vec::new();
        let mut end = 0;
        for f in &self.fields {
            if f.offset > end {
                problems.push(format!(
                    "{}: bytes {end}..{} are described by no field (before `{}`)",
                    self.name, f.offset, f.name
                ));
            } else if f.offset < end {
                problems.push(format!(
                    "{}: `{}` at {} overlaps the previous field (ends at {end})",
                    self.name, f.name, f.offset
                ));
            }
            if f.size != f.elements() * f.element.size() {
                problems.push(format!(
                    "{}: `{}` is {} bytes, its shape says {}",
                    self.name,
                    f.name,
                    f.size,
                    f.elements() * f.element.size()
                ));
            }
            if f.offset % f.element.size() != 0 {
                problems.push(format!("{}: `{}` is misaligned", self.name, f.name));
            }
            end = end.max(f.offset + f.size);
        }
        if end != self.size {
            problems.push(format!(
                "{}: the fields end at byte {end}, the payload has {} bytes",
                self.name, self.size
            ));
        }
        problems
    }
}

/// One value of a code table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodeValue {
    /// Stable snake_case name.
    pub name: String,
    pub code: u64,
}

/// The integer codes of one enumeration as they travel in messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodeTable {
    /// The Rust enum name, e.g. `Severity`.
    pub name: &'static str,
    /// The integer type the code travels as.
    pub repr: Scalar,
    pub meaning: &'static str,
    /// In code order.
    pub values: Vec<CodeValue>,
}

/// Every payload: the streams' (in topic-table order), then the RPC requests and responses.
pub fn all_messages() -> Vec<MessageDesc> {
    let mut all = stream_messages();
    all.extend([
        model_info_request(),
        model_info_response(),
        plan_request(),
        plan_response(),
    ]);
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_description_tiles_its_payload() {
        let all = all_messages();
        assert_eq!(all.len(), 12);
        for m in &all {
            assert_eq!(m.layout_problems(), Vec::<String>::new(), "{}", m.name);
            for f in &m.fields {
                assert!(
                    !f.meaning.is_empty(),
                    "{}.{} has no meaning",
                    m.name,
                    f.name
                );
                if let Some(c) = f.count {
                    assert!(m.fields.iter().any(|g| g.name == c), "{}.{c}", m.name);
                }
            }
        }
    }

    #[test]
    fn a_missing_field_is_a_gap() {
        let mut m = stream_messages().remove(0);
        let removed = m.fields.remove(2);
        let problems = m.layout_problems();
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].contains(&format!("before `{}`", m.fields[2].name)));
        let _ = removed;
        let mut m = stream_messages().remove(0);
        m.fields.pop();
        assert!(m.layout_problems()[0].contains("the fields end at byte"));
    }

    #[test]
    fn shapes_come_from_the_types() {
        let f = crate::field!(crate::DisturbanceReport, z2);
        assert_eq!(f.shape, vec![3, crate::MAX_JOINTS]);
        assert_eq!(f.element, Scalar::F64);
        assert_eq!(f.size, 3 * crate::MAX_JOINTS * 8);
        let f = crate::field!(crate::Event, code);
        assert!(f.shape.is_empty());
        assert_eq!((f.element, f.size), (Scalar::U16, 2));
    }

    #[test]
    fn code_tables_have_unique_names_and_codes() {
        for t in code_tables() {
            let mut names: Vec<_> = t.values.iter().map(|v| v.name.clone()).collect();
            let mut codes: Vec<_> = t.values.iter().map(|v| v.code).collect();
            names.sort();
            names.dedup();
            codes.sort();
            codes.dedup();
            assert_eq!(names.len(), t.values.len(), "{}", t.name);
            assert_eq!(codes.len(), t.values.len(), "{}", t.name);
        }
    }
}
