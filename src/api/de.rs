//! The shared part of the wire types' one-pass `Deserialize` impls (see
//! `map_spec::de` and `session::de`): a tagged enum is read as a flat set
//! of optional fields, key by key, straight into their types, and then
//! built into its variant — no untyped buffer, any key order, and errors
//! that say what was wrong.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, MapAccess, Visitor};
use serde::Deserialize;

/// The fields of a tagged enum being read, and how to build it.
pub(crate) trait FlatFields: Default {
    /// The enum.
    type Value;
    /// What a wrong JSON type is told it should have been.
    const EXPECTING: &'static str;
    /// Reads the value of `key` (or refuses it).
    fn read_entry<'de, A: MapAccess<'de>>(
        &mut self,
        key: &str,
        map: &mut A,
    ) -> Result<(), A::Error>;
    /// Builds the value once every key is read.
    fn build<E: de::Error>(self) -> Result<Self::Value, E>;
}

/// Reads a [`FlatFields`] from a JSON object.
pub(crate) struct FlatVisitor<F>(PhantomData<F>);

impl<F> FlatVisitor<F> {
    pub(crate) fn new() -> Self {
        Self(PhantomData)
    }
}

impl<'de, F: FlatFields> Visitor<'de> for FlatVisitor<F> {
    type Value = F::Value;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(F::EXPECTING)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<F::Value, A::Error> {
        let mut fields = F::default();
        while let Some(key) = map.next_key::<String>()? {
            fields.read_entry(&key, &mut map)?;
        }
        fields.build()
    }
}

/// Reads the value of `name` into `slot`, refusing a second occurrence, and
/// notes it in `present`.
pub(crate) fn read<'de, A: MapAccess<'de>, T: Deserialize<'de>>(
    map: &mut A,
    slot: &mut Option<T>,
    name: &'static str,
    present: &mut Vec<&'static str>,
) -> Result<(), A::Error> {
    if slot.is_some() {
        return Err(de::Error::duplicate_field(name));
    }
    *slot = Some(map.next_value()?);
    present.push(name);
    Ok(())
}

/// A required field.
pub(crate) fn required<T, E: de::Error>(v: Option<T>, name: &'static str) -> Result<T, E> {
    v.ok_or_else(|| de::Error::missing_field(name))
}

/// Refuses the first field in `present` that is not in `allowed`.
pub(crate) fn only<E: de::Error>(
    present: &[&'static str],
    allowed: &'static [&'static str],
) -> Result<(), E> {
    match present.iter().find(|n| !allowed.contains(n)) {
        Some(name) => Err(de::Error::unknown_field(name, allowed)),
        None => Ok(()),
    }
}
