//! Integer parameters that also take an integral JSON number written with
//! a fraction (`1000.0`): JSON Schema's `integer` includes them, so a
//! client generated from the OpenAPI document (or a JavaScript one) may
//! send them, and serde's integer types alone would refuse them. A real
//! fraction (`0.5`) or a value out of range is still an error that says so.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};

/// Integral floats are exact below 2^53.
const EXACT: f64 = 9_007_199_254_740_992.0;

struct Integer<T>(std::marker::PhantomData<T>);

impl<T: TryFrom<i128>> Integer<T> {
    fn convert<E: de::Error>(v: i128, unexpected: de::Unexpected<'_>) -> Result<T, E> {
        T::try_from(v).map_err(|_| E::invalid_value(unexpected, &"an integer in range"))
    }
}

impl<T: TryFrom<i128>> Visitor<'_> for Integer<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an integer")
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        Self::convert(i128::from(v), de::Unexpected::Unsigned(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        Self::convert(i128::from(v), de::Unexpected::Signed(v))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        if v.fract() != 0.0 || v.abs() >= EXACT {
            return Err(E::invalid_value(de::Unexpected::Float(v), &"an integer"));
        }
        Self::convert(v as i128, de::Unexpected::Float(v))
    }
}

struct Optional<T>(std::marker::PhantomData<T>);

impl<'de, T: TryFrom<i128>> Visitor<'de> for Optional<T> {
    type Value = Option<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an integer or null")
    }

    fn visit_none<E: de::Error>(self) -> Result<Option<T>, E> {
        Ok(None)
    }

    fn visit_unit<E: de::Error>(self) -> Result<Option<T>, E> {
        Ok(None)
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Option<T>, D::Error> {
        d.deserialize_any(Integer(std::marker::PhantomData))
            .map(Some)
    }
}

/// `deserialize_with` for an `Option` of an integer type (see the module
/// docs).
pub(crate) fn option<'de, D: Deserializer<'de>, T: TryFrom<i128>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    d.deserialize_option(Optional(std::marker::PhantomData))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use serde_json::json;

    #[derive(Debug, Deserialize)]
    struct P {
        #[serde(default, deserialize_with = "option")]
        n: Option<u64>,
        #[serde(default, deserialize_with = "option")]
        s: Option<i64>,
    }

    fn parse(v: serde_json::Value) -> Result<P, serde_json::Error> {
        serde_json::from_value(v)
    }

    #[test]
    fn integral_numbers_in_either_spelling_and_nothing_else() {
        let p = parse(json!({"n": 1000.0, "s": -3})).unwrap();
        assert_eq!((p.n, p.s), (Some(1000), Some(-3)));
        let p = parse(json!({"n": 7, "s": null})).unwrap();
        assert_eq!((p.n, p.s), (Some(7), None));
        assert_eq!(parse(json!({})).unwrap().n, None);
        for bad in [
            json!({"n": 0.5}),
            json!({"n": -1}),
            json!({"n": "1"}),
            json!({"n": 1e300}),
        ] {
            assert!(parse(bad.clone()).is_err(), "{bad}");
        }
        let e = parse(json!({"n": 2.5})).unwrap_err().to_string();
        assert!(e.contains("an integer"), "{e}");
    }
}
