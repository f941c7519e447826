//! The field names of serde types, read from the types themselves, so a TOML reader can report
//! every unknown key at once (serde stops at the first), each at its line and column, without a
//! second list of names to keep in sync. Used by packing files; written for scenes too (the
//! simulator's `schema` module is the same probe and can be replaced by this one).
//!
//! [`fields_of`] drives a type's `Deserialize` with a probing deserializer that records the
//! `fields` list serde passes to `deserialize_struct` at each path, and answers every leaf with
//! a dummy value so the walk reaches every nested struct, and the length serde asks of every
//! fixed-size array (`[f64; 2]`): the toml reader fills one from a longer array and drops the
//! rest without a word, so [`wrong_lengths`] finds them. Elements of arrays are at `path[]`.

use serde::de::{
    self, DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, SeqAccess, Visitor,
};
use std::cell::RefCell;
use std::collections::BTreeMap;

/// What [`fields_of`] reads from a type, by dotted path (`""` is the root).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Schema {
    /// Field names of every struct reachable from the type.
    pub fields: BTreeMap<String, Vec<&'static str>>,
    /// Length of every fixed-size array (or tuple) reachable from the type.
    pub lengths: BTreeMap<String, usize>,
}

impl Schema {
    /// The field names of the struct at `path`.
    pub fn get(&self, path: &str) -> Option<&Vec<&'static str>> {
        self.fields.get(path)
    }
}

type Err = de::value::Error;

struct Probe<'a> {
    path: String,
    out: &'a RefCell<Schema>,
}

impl<'a> Probe<'a> {
    fn at(&self, path: String) -> Probe<'a> {
        Probe {
            path,
            out: self.out,
        }
    }
}

struct Fields<'a> {
    probe: Probe<'a>,
    fields: &'static [&'static str],
    next: usize,
}

impl<'de> MapAccess<'de> for Fields<'_> {
    type Error = Err;
    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, Err> {
        if self.next >= self.fields.len() {
            return Ok(None);
        }
        let key: de::value::StrDeserializer<'_, Err> = self.fields[self.next].into_deserializer();
        seed.deserialize(key).map(Some)
    }
    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, Err> {
        let name = self.fields[self.next];
        self.next += 1;
        let path = if self.probe.path.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.probe.path)
        };
        seed.deserialize(self.probe.at(path))
    }
}

struct Elements<'a> {
    probe: Probe<'a>,
    left: usize,
}

impl<'de> SeqAccess<'de> for Elements<'_> {
    type Error = Err;
    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Err> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(self.probe.at(format!("{}[]", self.probe.path)))
            .map(Some)
    }
}

struct Variant(&'static str);

impl<'de> de::EnumAccess<'de> for Variant {
    type Error = Err;
    type Variant = Self;
    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Result<(V::Value, Self), Err> {
        let key: de::value::StrDeserializer<'_, Err> = self.0.into_deserializer();
        Ok((seed.deserialize(key)?, self))
    }
}

impl<'de> de::VariantAccess<'de> for Variant {
    type Error = Err;
    fn unit_variant(self) -> Result<(), Err> {
        Ok(())
    }
    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, _: T) -> Result<T::Value, Err> {
        Err(de::Error::custom(
            "schema probe: newtype variants are not probed",
        ))
    }
    fn tuple_variant<V: Visitor<'de>>(self, _: usize, _: V) -> Result<V::Value, Err> {
        Err(de::Error::custom(
            "schema probe: tuple variants are not probed",
        ))
    }
    fn struct_variant<V: Visitor<'de>>(
        self,
        _: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Err> {
        Err(de::Error::custom(
            "schema probe: struct variants are not probed",
        ))
    }
}

impl<'de> Deserializer<'de> for Probe<'_> {
    type Error = Err;

    fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        // Untagged values (a number or a list): a number satisfies them.
        v.visit_f64(1.0)
    }
    fn deserialize_bool<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_bool(false)
    }
    fn deserialize_i8<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_i64(1)
    }
    fn deserialize_i16<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_i64(1)
    }
    fn deserialize_i32<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_i64(1)
    }
    fn deserialize_i64<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_i64(1)
    }
    fn deserialize_u8<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_u64(1)
    }
    fn deserialize_u16<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_u64(1)
    }
    fn deserialize_u32<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_u64(1)
    }
    fn deserialize_u64<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_u64(1)
    }
    fn deserialize_f32<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_f64(1.0)
    }
    fn deserialize_f64<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_f64(1.0)
    }
    fn deserialize_char<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_char('x')
    }
    fn deserialize_str<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_str("x")
    }
    fn deserialize_string<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_str("x")
    }
    fn deserialize_bytes<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_bytes(b"x")
    }
    fn deserialize_byte_buf<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_bytes(b"x")
    }
    fn deserialize_option<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_some(self)
    }
    fn deserialize_unit<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_unit()
    }
    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        v: V,
    ) -> Result<V::Value, Err> {
        v.visit_unit()
    }
    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        v: V,
    ) -> Result<V::Value, Err> {
        v.visit_newtype_struct(self)
    }
    fn deserialize_seq<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_seq(Elements {
            probe: self,
            left: 1,
        })
    }
    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, Err> {
        self.out.borrow_mut().lengths.insert(self.path.clone(), len);
        v.visit_seq(Elements {
            probe: self,
            left: len,
        })
    }
    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        v: V,
    ) -> Result<V::Value, Err> {
        v.visit_seq(Elements {
            probe: self,
            left: len,
        })
    }
    fn deserialize_map<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        // Free-form maps (packing parameters) have no fixed field names.
        v.visit_map(de::value::MapDeserializer::<
            std::iter::Empty<(&str, f64)>,
            Err,
        >::new(std::iter::empty()))
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Err> {
        self.out
            .borrow_mut()
            .fields
            .insert(self.path.clone(), fields.to_vec());
        v.visit_map(Fields {
            probe: self,
            fields,
            next: 0,
        })
    }
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        variants: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Err> {
        v.visit_enum(Variant(variants[0]))
    }
    fn deserialize_identifier<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_str("x")
    }
    fn deserialize_ignored_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, Err> {
        v.visit_unit()
    }
}

/// The schema of `T` (see the module documentation).
pub fn fields_of<'de, T: serde::Deserialize<'de>>() -> Schema {
    let out = RefCell::new(Schema::default());
    // The dummy values may fail a type's own validation; the fields seen so far are what counts.
    let _ = T::deserialize(Probe {
        path: String::new(),
        out: &out,
    });
    out.into_inner()
}

/// A key the schema does not know.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownKey {
    /// Dotted path of the key, with array indices (`contact[0].colour`).
    pub path: String,
    /// The key itself.
    pub key: String,
    /// The field names expected in its table.
    pub expected: Vec<&'static str>,
    /// Byte range of the key in the text.
    pub span: std::ops::Range<usize>,
}

impl UnknownKey {
    /// The message serde gives for the key (`unknown field `x`, expected one of `a`, `b``).
    pub fn message(&self) -> String {
        let quoted: Vec<String> = self.expected.iter().map(|f| format!("`{f}`")).collect();
        // The wording of serde's `de::Error::unknown_field`, which stops at the first key.
        let expected = match quoted.as_slice() {
            [] => return format!("unknown field `{}`, there are no fields", self.key),
            [one] => one.clone(),
            [a, b] => format!("{a} or {b}"),
            all => format!("one of {}", all.join(", ")),
        };
        format!("unknown field `{}`, expected {expected}", self.key)
    }
}

/// Every key of the parsed document that the schema does not know, in document order.
pub fn unknown_keys(schema: &Schema, root: &toml::de::DeTable<'_>) -> Vec<UnknownKey> {
    let mut out = Vec::new();
    walk(schema, "", "", root, &mut out);
    out.sort_by_key(|u| u.span.start);
    out
}

/// The schema key (arrays as `[]`) and the shown path (with indices) of field `name` of the
/// table at `key`, `shown`.
fn child(key: &str, shown: &str, name: &str) -> (String, String) {
    if key.is_empty() {
        (name.to_string(), name.to_string())
    } else {
        (format!("{key}.{name}"), format!("{shown}.{name}"))
    }
}

fn walk(
    schema: &Schema,
    key: &str,
    shown: &str,
    table: &toml::de::DeTable<'_>,
    out: &mut Vec<UnknownKey>,
) {
    let Some(fields) = schema.fields.get(key) else {
        return;
    };
    for (k, v) in table {
        let name: &str = k.get_ref();
        let (sk, sh) = child(key, shown, name);
        if !fields.contains(&name) {
            out.push(UnknownKey {
                path: sh,
                key: name.to_string(),
                expected: fields.clone(),
                span: k.span(),
            });
            continue;
        }
        match v.get_ref() {
            toml::de::DeValue::Table(t) => walk(schema, &sk, &sh, t, out),
            toml::de::DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let toml::de::DeValue::Table(t) = item.get_ref() {
                        walk(schema, &format!("{sk}[]"), &format!("{sh}[{i}]"), t, out);
                    }
                }
            }
            _ => {}
        }
    }
}

/// An array whose length is not the fixed one its field takes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WrongLength {
    /// Dotted path of the array, with array indices (`source[0].at`).
    pub path: String,
    /// The length the field takes.
    pub expected: usize,
    /// The length given.
    pub found: usize,
    /// Byte range of the array in the text.
    pub span: std::ops::Range<usize>,
}

impl WrongLength {
    /// What is wrong, in words.
    pub fn message(&self) -> String {
        let s = |n: usize| if n == 1 { "" } else { "s" };
        format!(
            "must have {} element{}, has {}",
            self.expected,
            s(self.expected),
            self.found
        )
    }
}

/// Every array of the parsed document, at a path the schema knows, whose length is not the
/// schema's, in document order.
pub fn wrong_lengths(schema: &Schema, root: &toml::de::DeTable<'_>) -> Vec<WrongLength> {
    let mut out = Vec::new();
    lengths_in_table(schema, "", "", root, &mut out);
    out.sort_by_key(|w| w.span.start);
    out
}

fn lengths_in_table(
    schema: &Schema,
    key: &str,
    shown: &str,
    table: &toml::de::DeTable<'_>,
    out: &mut Vec<WrongLength>,
) {
    for (k, v) in table {
        let name: &str = k.get_ref();
        let (sk, sh) = child(key, shown, name);
        lengths_in_value(schema, &sk, &sh, v, out);
    }
}

fn lengths_in_value(
    schema: &Schema,
    key: &str,
    shown: &str,
    value: &toml::Spanned<toml::de::DeValue<'_>>,
    out: &mut Vec<WrongLength>,
) {
    match value.get_ref() {
        toml::de::DeValue::Table(t) => lengths_in_table(schema, key, shown, t, out),
        toml::de::DeValue::Array(items) => {
            if let Some(&expected) = schema.lengths.get(key)
                && items.len() != expected
            {
                out.push(WrongLength {
                    path: shown.to_string(),
                    expected,
                    found: items.len(),
                    span: value.span(),
                });
            }
            for (i, item) in items.iter().enumerate() {
                lengths_in_value(
                    schema,
                    &format!("{key}[]"),
                    &format!("{shown}[{i}]"),
                    item,
                    out,
                );
            }
        }
        _ => {}
    }
}

/// Line and column (1-based, columns in characters) of byte offset `at` in `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct Inner {
        x: f64,
    }

    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct Outer {
        name: String,
        inner: Inner,
        item: Vec<Inner>,
        free: toml::Table,
    }

    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct Point {
        at: [f64; 2],
        near: Option<[f64; 3]>,
        any: Vec<f64>,
    }

    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct Points {
        origin: [f64; 2],
        point: Vec<Point>,
    }

    #[test]
    fn every_unknown_key_with_its_place() {
        let text = "name = 'a'\nbad = 1\nfree = { anything = 2 }\n[inner]\nx = 1\ny = 2\n\
                    [[item]]\nx = 1\n[[item]]\nx = 2\nz = 3\n";
        let root = toml::de::DeTable::parse(text).unwrap();
        let schema = fields_of::<Outer>();
        let found = unknown_keys(&schema, root.get_ref());
        let shown: Vec<(String, (usize, usize))> = found
            .iter()
            .map(|u| (u.path.clone(), line_col(text, u.span.start)))
            .collect();
        assert_eq!(
            shown,
            [
                ("bad".to_string(), (2, 1)),
                ("inner.y".to_string(), (6, 1)),
                ("item[1].z".to_string(), (11, 1)),
            ]
        );
        assert_eq!(
            found[0].message(),
            "unknown field `bad`, expected one of `name`, `inner`, `item`, `free`"
        );
        assert_eq!(found[1].message(), "unknown field `y`, expected `x`");
        // The same words as serde's own error.
        for u in &found {
            let serde_says =
                <de::value::Error as de::Error>::unknown_field(&u.key, u.expected.clone().leak());
            assert_eq!(u.message(), serde_says.to_string());
        }
    }

    #[test]
    fn every_fixed_array_of_the_wrong_length_with_its_place() {
        let text = "origin = [0, 0]\n[[point]]\nat = [1, 2]\nany = [1, 2, 3, 4]\n\
                    [[point]]\nat = [1, 2, 3]\nnear = [1, 2]\nany = []\n";
        let schema = fields_of::<Points>();
        assert_eq!(schema.lengths.get("origin"), Some(&2));
        assert_eq!(schema.lengths.get("point[].near"), Some(&3));
        assert_eq!(schema.lengths.get("point[].any"), None);
        let root = toml::de::DeTable::parse(text).unwrap();
        let found = wrong_lengths(&schema, root.get_ref());
        let shown: Vec<(String, (usize, usize), String)> = found
            .iter()
            .map(|w| (w.path.clone(), line_col(text, w.span.start), w.message()))
            .collect();
        assert_eq!(
            shown,
            [
                (
                    "point[1].at".to_string(),
                    (6, 6),
                    "must have 2 elements, has 3".to_string()
                ),
                (
                    "point[1].near".to_string(),
                    (7, 8),
                    "must have 3 elements, has 2".to_string()
                ),
            ]
        );
        // What the check guards against: serde refuses too few, but takes the first two of
        // too many and says nothing.
        let read: Points = toml::from_str("origin = [0, 0, 9]\npoint = []\n").unwrap();
        assert_eq!(read.origin, [0.0, 0.0]);
    }

    #[test]
    fn line_col_counts_characters() {
        assert_eq!(line_col("ab\nξc", 5), (2, 2));
        assert_eq!(line_col("", 9), (1, 1));
    }
}
