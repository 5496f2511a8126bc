//! Strict reading of the JSON files a user writes (run configs, sweep files): a document
//! must be an object (an array would be read field by field by position), a key given twice
//! in one object is an error naming it (serde_json keeps the last silently; TOML refuses it),
//! a leading byte-order mark (U+FEFF, as some editors write) is accepted, and an integer
//! beyond 64 bits is an error naming it (serde_json would read it as the nearest float, and
//! the message would then speak of a float the user never wrote).

use serde::de::{DeserializeSeed, Deserializer, Error as _, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Number, Value};
use std::fmt;

/// `text` without a leading byte-order mark.
pub fn without_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Parses `text` (a leading byte-order mark allowed) as a JSON object, refusing a key given
/// twice in one object (naming its dotted path) and a document that is not an object.
pub fn object(text: &str) -> anyhow::Result<Value> {
    if let Some((literal, line, column)) = oversized_integer(without_bom(text)) {
        anyhow::bail!(
            "the integer {literal} at line {line} column {column} does not fit in 64 bits (the largest is 18446744073709551615, the smallest -9223372036854775808)"
        );
    }
    let mut de = serde_json::Deserializer::from_str(without_bom(text));
    let v = Strict(String::new()).deserialize(&mut de)?;
    de.end()?;
    if !v.is_object() {
        anyhow::bail!(
            "the document is {}, not an object of sections (`{{\"flow\": {{\"u\": 10}}}}`)",
            match v {
                Value::Array(_) => "an array",
                Value::Null => "null",
                Value::Bool(_) => "a boolean",
                Value::Number(_) => "a number",
                Value::String(_) => "a string",
                Value::Object(_) => "an object",
            }
        );
    }
    Ok(v)
}

/// The first integer literal of a JSON text (outside strings; no fraction, no exponent)
/// that fits neither `u64` nor `i64`, with its line and column (from 1). Written by hand:
/// serde_json hands such a literal to the visitor as an `f64`, indistinguishable from a
/// float written as one, unless its `arbitrary_precision` feature is on, which would change
/// every `Value` of the workspace.
fn oversized_integer(text: &str) -> Option<(String, usize, usize)> {
    let bytes = text.as_bytes();
    let (mut i, mut in_string) = (0, false);
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            match b {
                b'\\' => i += 1,
                b'"' => in_string = false,
                _ => {}
            }
            i += 1;
            continue;
        }
        if b == b'"' {
            in_string = true;
            i += 1;
            continue;
        }
        if b == b'-' || b.is_ascii_digit() {
            let start = i;
            while i < bytes.len()
                && matches!(bytes[i], b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9')
            {
                i += 1;
            }
            let token = &text[start..i];
            // Only a well-formed JSON integer, `-?(0|[1-9][0-9]*)`; anything else is left to
            // the parser's own message.
            let digits = token.strip_prefix('-').unwrap_or(token);
            let integer = !digits.is_empty()
                && digits.bytes().all(|b| b.is_ascii_digit())
                && (digits == "0" || !digits.starts_with('0'));
            if integer && token.parse::<u64>().is_err() && token.parse::<i64>().is_err() {
                let before = &text[..start];
                let line = before.matches('\n').count() + 1;
                let column = before.rfind('\n').map_or(start, |n| start - n - 1) + 1;
                return Some((token.to_string(), line, column));
            }
            continue;
        }
        i += 1;
    }
    None
}

/// A JSON value whose objects have no repeated key; the field is its dotted path.
struct Strict(String);

impl<'de> DeserializeSeed<'de> for Strict {
    type Value = Value;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Strict {
    type Value = Value;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        Ok(Number::from_f64(v).map_or(Value::Null, Value::Number))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element_seed(Strict(format!("{}[{}]", self.0, out.len())))? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let path = if self.0.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", self.0)
            };
            if out.contains_key(&key) {
                return Err(A::Error::custom(format!(
                    "key `{path}` is given twice: keep one"
                )));
            }
            let v = map.next_value_seed(Strict(path))?;
            out.insert(key, v);
        }
        Ok(Value::Object(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_beyond_64_bits_are_named() {
        let e = object("{\"system\": {\n  \"seed\": 18446744073709551616}}").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("18446744073709551616 at line 2 column 11"),
            "{msg}"
        );
        let e = object("{\"a\": -9223372036854775809}").unwrap_err();
        assert!(e.to_string().contains("-9223372036854775809"), "{e}");
        // Malformed numbers get the parser's message, not this one.
        for bad in [
            "{\"a\": 1-2}",
            "{\"a\": --3}",
            "{\"a\": -}",
            "{\"a\": 0123456789012345678901}",
        ] {
            let e = object(bad).unwrap_err().to_string();
            assert!(!e.contains("does not fit"), "{bad}: {e}");
        }
        // The limits themselves, floats, and digits inside strings read as before.
        for ok in [
            "{\"a\": 18446744073709551615}",
            "{\"a\": -9223372036854775808}",
            "{\"a\": 1e300, \"b\": 18446744073709551616.0}",
            "{\"a\": \"18446744073709551616\", \"b\\\"99999999999999999999\": 1}",
        ] {
            assert!(object(ok).is_ok(), "{ok}");
        }
    }

    #[test]
    fn objects_only_no_repeated_key_bom_accepted() {
        assert!(object("{\"flow\": {\"u\": 10}}").is_ok());
        assert!(object("\u{feff}{\"flow\": {\"u\": 10}}").is_ok());
        let e = object("[]").unwrap_err().to_string();
        assert!(e.contains("an array"), "{e}");
        let e = object("{\"flow\": {\"u\": 10, \"u\": 20}}")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`flow.u` is given twice"), "{e}");
        let e = object("{\"a\": [{\"b\": 1, \"b\": 2}]}")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`a[0].b`"), "{e}");
    }
}
