//! Integer parameters that also take an integral JSON number written with
//! a fraction (`1000.0`): JSON Schema's `integer` includes them, so a
//! client generated from the OpenAPI document (or a JavaScript one) may
//! send them, and serde's integer types alone would refuse them. A real
//! fraction (`0.5`) or a value out of range is still an error that says so.
//!
//! Used by every integer field of the wire types: planner parameters, map
//! sizes and metadata, cell values, session patches and stream sequence
//! numbers.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserialize, Deserializer, SeqAccess, Visitor};

/// Integral floats are exact below 2^53.
const EXACT: f64 = 9_007_199_254_740_992.0;

struct Integer<T>(PhantomData<T>);

impl<T: TryFrom<i128>> Integer<T> {
    fn convert<E: de::Error>(v: i128, unexpected: de::Unexpected<'_>) -> Result<T, E> {
        T::try_from(v).map_err(|_| {
            let expected = format!("an integer that fits in {}", std::any::type_name::<T>());
            E::invalid_value(unexpected, &expected.as_str())
        })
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

struct Optional<T>(PhantomData<T>);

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
        d.deserialize_any(Integer(PhantomData)).map(Some)
    }
}

/// An integer of type `T` that also takes an integral float (see the
/// module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Int<T>(pub(crate) T);

impl<'de, T: TryFrom<i128>> Deserialize<'de> for Int<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(Integer(PhantomData)).map(Int)
    }
}

/// A JSON array of [`Int`]s, read straight into a `Vec<T>` (cell arrays
/// may hold millions of values: no second copy).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Ints<T>(pub(crate) Vec<T>);

struct IntsVisitor<T>(PhantomData<T>);

impl<'de, T: TryFrom<i128>> Visitor<'de> for IntsVisitor<T> {
    type Value = Ints<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of integers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Ints<T>, A::Error> {
        Ok(Ints(read_seq(&mut seq)?))
    }
}

impl<'de, T: TryFrom<i128>> Deserialize<'de> for Ints<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(IntsVisitor(PhantomData))
    }
}

/// Reads the rest of a sequence of integers (for visitors that take an
/// array among other forms).
pub(crate) fn read_seq<'de, A: SeqAccess<'de>, T: TryFrom<i128>>(
    seq: &mut A,
) -> Result<Vec<T>, A::Error> {
    // The hint is the client's word: capped, so a short body cannot
    // reserve much.
    let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
    while let Some(Int(v)) = seq.next_element::<Int<T>>()? {
        values.push(v);
    }
    Ok(values)
}

/// `deserialize_with` for an integer type (see the module docs).
pub(crate) fn value<'de, D: Deserializer<'de>, T: TryFrom<i128>>(d: D) -> Result<T, D::Error> {
    Int::deserialize(d).map(|Int(v)| v)
}

/// `deserialize_with` for an array of an integer type.
pub(crate) fn vec<'de, D: Deserializer<'de>, T: TryFrom<i128>>(d: D) -> Result<Vec<T>, D::Error> {
    Ints::deserialize(d).map(|Ints(v)| v)
}

/// `deserialize_with` for an optional array of an integer type (`null`
/// is `None`).
pub(crate) fn option_vec<'de, D: Deserializer<'de>, T: TryFrom<i128>>(
    d: D,
) -> Result<Option<Vec<T>>, D::Error> {
    Option::<Ints<T>>::deserialize(d).map(|v| v.map(|Ints(v)| v))
}

/// `deserialize_with` for an `Option` of an integer type (see the module
/// docs).
pub(crate) fn option<'de, D: Deserializer<'de>, T: TryFrom<i128>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    d.deserialize_option(Optional(PhantomData))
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
        let e = parse(json!({"n": -1.0})).unwrap_err().to_string();
        assert!(e.contains("fits in u64"), "{e}");
    }

    #[derive(Debug, Deserialize)]
    struct Q {
        #[serde(deserialize_with = "value")]
        w: u32,
        #[serde(deserialize_with = "vec")]
        cells: Vec<i8>,
    }

    #[test]
    fn values_and_arrays_take_integral_floats_and_keep_their_range() {
        let q: Q = serde_json::from_value(json!({"w": 86.0, "cells": [0, 100.0, -1]})).unwrap();
        assert_eq!((q.w, q.cells), (86, vec![0, 100, -1]));
        for bad in [
            json!({"w": 1.5, "cells": []}),
            json!({"w": 1, "cells": [128]}),
            json!({"w": 1, "cells": [0.25]}),
            json!({"w": 1, "cells": "AA=="}),
            json!({"w": 4294967296u64, "cells": []}),
        ] {
            assert!(serde_json::from_value::<Q>(bad.clone()).is_err(), "{bad}");
        }
        let e = serde_json::from_value::<Q>(json!({"w": 1, "cells": [0, 200]}))
            .unwrap_err()
            .to_string();
        assert!(e.contains("200") && e.contains("i8"), "{e}");
    }
}
