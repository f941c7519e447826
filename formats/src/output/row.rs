//! A serde serializer that turns one row struct into named cells, keeping `f64` numbers as
//! numbers so they are printed with `Display` (shortest round trip) and checked for finiteness.

use super::{CsvValue, OutputError};
use serde::ser::{self, Impossible, Serialize};

/// The cells of one row: `(field name, cell)` in declaration order.
pub(super) fn flatten<R: Serialize + ?Sized>(
    row: &R,
) -> Result<Vec<(&'static str, CsvValue)>, OutputError> {
    row.serialize(RowSerializer)
        .map_err(|e| OutputError::RowType(e.0))
}

/// Why a value is not a CSV row or cell.
#[derive(Debug)]
pub(super) struct Unsupported(String);

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Unsupported {}

impl ser::Error for Unsupported {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Unsupported(msg.to_string())
    }
}

fn unsupported<T>(what: &str) -> Result<T, Unsupported> {
    Err(Unsupported(format!(
        "{what} is not a CSV row (a struct) or cell (a number, text or option)"
    )))
}

/// Serializes the row itself: only a struct.
struct RowSerializer;

/// Collects the fields of the row struct.
struct RowFields(Vec<(&'static str, CsvValue)>);

impl ser::SerializeStruct for RowFields {
    type Ok = Vec<(&'static str, CsvValue)>;
    type Error = Unsupported;

    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Unsupported> {
        let cell = value
            .serialize(CellSerializer)
            .map_err(|e| Unsupported(format!("field `{key}`: {e}")))?;
        self.0.push((key, cell));
        Ok(())
    }

    fn end(self) -> Result<Self::Ok, Unsupported> {
        Ok(self.0)
    }
}

macro_rules! reject {
    ($($method:ident($($arg:ty),*)),* $(,)?) => {
        $(fn $method(self, $(_: $arg),*) -> Result<Self::Ok, Unsupported> {
            unsupported(stringify!($method))
        })*
    };
}

impl ser::Serializer for RowSerializer {
    type Ok = Vec<(&'static str, CsvValue)>;
    type Error = Unsupported;
    type SerializeSeq = Impossible<Self::Ok, Unsupported>;
    type SerializeTuple = Impossible<Self::Ok, Unsupported>;
    type SerializeTupleStruct = Impossible<Self::Ok, Unsupported>;
    type SerializeTupleVariant = Impossible<Self::Ok, Unsupported>;
    type SerializeMap = Impossible<Self::Ok, Unsupported>;
    type SerializeStruct = RowFields;
    type SerializeStructVariant = Impossible<Self::Ok, Unsupported>;

    fn serialize_struct(self, _: &'static str, len: usize) -> Result<RowFields, Unsupported> {
        Ok(RowFields(Vec::with_capacity(len)))
    }

    reject!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_f32(f32),
        serialize_f64(f64),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str),
    );

    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<Self::Ok, Unsupported> {
        unsupported("an option")
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<Self::Ok, Unsupported> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Self::Ok, Unsupported> {
        unsupported("an enum variant")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Unsupported> {
        unsupported("a sequence")
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Unsupported> {
        unsupported("a tuple")
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Unsupported> {
        unsupported("a tuple struct")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Unsupported> {
        unsupported("an enum variant")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Unsupported> {
        unsupported("a map")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Unsupported> {
        unsupported("an enum variant")
    }
}

/// Serializes one cell.
struct CellSerializer;

fn text(s: impl ToString) -> Result<CsvValue, Unsupported> {
    Ok(CsvValue::Text(s.to_string()))
}

impl ser::Serializer for CellSerializer {
    type Ok = CsvValue;
    type Error = Unsupported;
    type SerializeSeq = Impossible<CsvValue, Unsupported>;
    type SerializeTuple = Impossible<CsvValue, Unsupported>;
    type SerializeTupleStruct = Impossible<CsvValue, Unsupported>;
    type SerializeTupleVariant = Impossible<CsvValue, Unsupported>;
    type SerializeMap = Impossible<CsvValue, Unsupported>;
    type SerializeStruct = Impossible<CsvValue, Unsupported>;
    type SerializeStructVariant = Impossible<CsvValue, Unsupported>;

    fn serialize_bool(self, v: bool) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_i8(self, v: i8) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_i16(self, v: i16) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_i32(self, v: i32) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_i64(self, v: i64) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_u8(self, v: u8) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_u16(self, v: u16) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_u32(self, v: u32) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_u64(self, v: u64) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_f32(self, v: f32) -> Result<CsvValue, Unsupported> {
        Ok(CsvValue::Number(f64::from(v)))
    }
    fn serialize_f64(self, v: f64) -> Result<CsvValue, Unsupported> {
        Ok(CsvValue::Number(v))
    }
    fn serialize_char(self, v: char) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_str(self, v: &str) -> Result<CsvValue, Unsupported> {
        text(v)
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<CsvValue, Unsupported> {
        unsupported("bytes")
    }
    fn serialize_none(self) -> Result<CsvValue, Unsupported> {
        Ok(CsvValue::Empty)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<CsvValue, Unsupported> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<CsvValue, Unsupported> {
        Ok(CsvValue::Empty)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<CsvValue, Unsupported> {
        Ok(CsvValue::Empty)
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<CsvValue, Unsupported> {
        text(variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<CsvValue, Unsupported> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<CsvValue, Unsupported> {
        unsupported("an enum variant with data")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Unsupported> {
        unsupported("a sequence")
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Unsupported> {
        unsupported("a tuple")
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Unsupported> {
        unsupported("a tuple struct")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Unsupported> {
        unsupported("an enum variant")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Unsupported> {
        unsupported("a map")
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, Unsupported> {
        unsupported("a nested struct")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Unsupported> {
        unsupported("an enum variant")
    }
}
