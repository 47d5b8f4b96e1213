//! `Deserialize` for [`Update`] and [`UpdateBatch`] in one pass, straight
//! into the typed fields.
//!
//! The derived forms of an internally tagged enum (`"type"`) and an
//! untagged one first copy the whole value into an untyped buffer (about
//! 32 bytes per number: a large `map_patch` cost about 1 GB), and the
//! untagged one loses the reason of a failure ("did not match any variant
//! of untagged enum UpdateBatch"). Here the keys may come in any order,
//! each variant takes only its own fields, a field may appear once, and an
//! error says what was wrong.

use std::fmt;

use serde::de::{self, MapAccess, SeqAccess, Visitor};

use crate::api::de::{only, read, required, FlatFields, FlatVisitor};
use crate::api::integral::{Int, Ints};
use serde::{Deserialize, Deserializer};

use super::{NamedObstacle, Update, UpdateBatch};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Kind {
    MapPatch,
    Obstacles,
    Robot,
    Goal,
}

const MAP_PATCH: &[&str] = &["type", "x", "y", "z", "width", "height", "depth", "data"];
const OBSTACLES: &[&str] = &["type", "remove", "add"];
const POSITION: &[&str] = &["type", "position"];
const ANY: &[&str] = &[
    "type", "x", "y", "z", "width", "height", "depth", "data", "remove", "add", "position",
];

/// Every field of every update kind, as read (`None`: absent; `Some(None)`:
/// an explicit `null`).
#[derive(Default)]
struct Fields {
    kind: Option<Kind>,
    x: Option<Int<usize>>,
    y: Option<Int<usize>>,
    z: Option<Option<Int<usize>>>,
    width: Option<Int<usize>>,
    height: Option<Int<usize>>,
    depth: Option<Option<Int<usize>>>,
    data: Option<Ints<i8>>,
    remove: Option<Vec<String>>,
    add: Option<Vec<NamedObstacle>>,
    position: Option<Vec<f64>>,
    present: Vec<&'static str>,
}

impl FlatFields for Fields {
    type Value = Update;
    const EXPECTING: &'static str = "an update object with a \"type\" field";

    fn read_entry<'de, A: MapAccess<'de>>(
        &mut self,
        key: &str,
        map: &mut A,
    ) -> Result<(), A::Error> {
        let p = &mut self.present;
        match key {
            "type" => read(map, &mut self.kind, "type", p),
            "x" => read(map, &mut self.x, "x", p),
            "y" => read(map, &mut self.y, "y", p),
            "z" => read(map, &mut self.z, "z", p),
            "width" => read(map, &mut self.width, "width", p),
            "height" => read(map, &mut self.height, "height", p),
            "depth" => read(map, &mut self.depth, "depth", p),
            "data" => read(map, &mut self.data, "data", p),
            "remove" => read(map, &mut self.remove, "remove", p),
            "add" => read(map, &mut self.add, "add", p),
            "position" => read(map, &mut self.position, "position", p),
            other => Err(de::Error::unknown_field(other, ANY)),
        }
    }

    fn build<E: de::Error>(self) -> Result<Update, E> {
        let kind = required(self.kind, "type")?;
        let allowed = match kind {
            Kind::MapPatch => MAP_PATCH,
            Kind::Obstacles => OBSTACLES,
            Kind::Robot | Kind::Goal => POSITION,
        };
        only(&self.present, allowed)?;
        Ok(match kind {
            Kind::MapPatch => Update::MapPatch {
                x: required(self.x, "x")?.0,
                y: required(self.y, "y")?.0,
                z: self.z.flatten().map(|Int(z)| z),
                width: required(self.width, "width")?.0,
                height: required(self.height, "height")?.0,
                depth: self.depth.flatten().map(|Int(d)| d),
                data: required(self.data, "data")?.0,
            },
            Kind::Obstacles => Update::Obstacles {
                remove: self.remove.unwrap_or_default(),
                add: self.add.unwrap_or_default(),
            },
            Kind::Robot => Update::Robot {
                position: required(self.position, "position")?,
            },
            Kind::Goal => Update::Goal {
                position: required(self.position, "position")?,
            },
        })
    }
}

impl<'de> Deserialize<'de> for Update {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(FlatVisitor::<Fields>::new())
    }
}

struct BatchVisitor;

impl<'de> Visitor<'de> for BatchVisitor {
    type Value = UpdateBatch;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an update object or an array of update objects")
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<UpdateBatch, A::Error> {
        FlatVisitor::<Fields>::new()
            .visit_map(map)
            .map(UpdateBatch::One)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<UpdateBatch, A::Error> {
        let mut updates = Vec::new();
        while let Some(u) = seq.next_element::<Update>()? {
            updates.push(u);
        }
        Ok(UpdateBatch::Many(updates))
    }
}

impl<'de> Deserialize<'de> for UpdateBatch {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(BatchVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn batch(v: serde_json::Value) -> Result<UpdateBatch, String> {
        serde_json::from_str(&v.to_string()).map_err(|e| e.to_string())
    }

    #[test]
    fn one_update_or_many_in_any_key_order() {
        let one = batch(json!({"position": [1, 2], "type": "robot"})).unwrap();
        assert!(
            matches!(one, UpdateBatch::One(Update::Robot { ref position }) if position == &[1.0, 2.0])
        );
        let many = batch(json!([
            {"type": "map_patch", "x": 1, "y": 2, "width": 1, "height": 1, "data": [100]},
            {"remove": ["circles/0"], "type": "obstacles"},
            {"type": "goal", "position": [3, 4]}
        ]))
        .unwrap();
        let UpdateBatch::Many(v) = many else { panic!() };
        assert_eq!(v.len(), 3);
        assert_eq!(
            v[0],
            Update::MapPatch {
                x: 1,
                y: 2,
                z: None,
                width: 1,
                height: 1,
                depth: None,
                data: vec![100]
            }
        );
        assert_eq!(
            v[1],
            Update::Obstacles {
                remove: vec!["circles/0".into()],
                add: vec![]
            }
        );
    }

    /// Patch fields are integers that may be written `3.0` (JSON Schema's
    /// `integer`); a fraction is still refused.
    #[test]
    fn patch_fields_take_integral_floats() {
        let one = batch(
            json!({"type": "map_patch", "x": 1.0, "y": 2, "z": 0.0, "width": 1e0,
                               "height": 1, "depth": 1.0, "data": [100.0]}),
        );
        let UpdateBatch::One(u) = one.unwrap() else {
            panic!()
        };
        assert_eq!(
            u,
            Update::MapPatch {
                x: 1,
                y: 2,
                z: Some(0),
                width: 1,
                height: 1,
                depth: Some(1),
                data: vec![100]
            }
        );
        let e = batch(
            json!({"type": "map_patch", "x": 0.5, "y": 0, "width": 1, "height": 1,
                             "data": [0]}),
        )
        .unwrap_err();
        assert!(e.contains("an integer"), "{e}");
        let e = batch(
            json!({"type": "map_patch", "x": 0, "y": 0, "width": 1, "height": 1,
                             "data": [101, -200]}),
        )
        .unwrap_err();
        assert!(e.contains("-200"), "{e}");
    }

    /// The reason of a failure survives (the derived untagged form said only
    /// "did not match any variant of untagged enum UpdateBatch").
    #[test]
    fn errors_keep_their_reason() {
        let err = |v| batch(v).unwrap_err();
        let e = err(json!({"type": "robot", "position": [1, 2], "speed": 3}));
        assert!(e.contains("unknown field `speed`"), "{e}");
        let e = err(json!({"type": "robot", "data": [1]}));
        assert!(
            e.contains("unknown field `data`, expected `type` or `position`"),
            "{e}"
        );
        assert!(err(json!({"type": "teleport"})).contains("unknown variant `teleport`"));
        assert!(err(json!({"position": [1, 2]})).contains("missing field `type`"));
        let e = err(json!({"type": "map_patch", "x": 0, "y": 0, "width": 1, "data": [0]}));
        assert!(e.contains("missing field `height`"), "{e}");
        let e =
            err(json!([{"type": "goal", "position": [1, 2]}, {"type": "goal", "position": "far"}]));
        assert!(e.contains("invalid type: string \"far\""), "{e}");
        assert!(err(json!("robot")).contains("an update object or an array"));
        let dup =
            serde_json::from_str::<UpdateBatch>(r#"{"type":"goal","position":[1],"position":[2]}"#);
        let e = dup.unwrap_err().to_string();
        assert!(e.contains("duplicate field `position`"), "{e}");
    }
}
