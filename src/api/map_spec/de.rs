//! `Deserialize` for [`MapSpec`] and [`OccupancyData`] that reads the body
//! in one pass, straight into the typed fields.
//!
//! Serde's derived forms for an internally tagged enum (`"format"`) and an
//! untagged one first copy the whole value into an untyped buffer (about
//! 32 bytes per number), so a 64 MiB `cells` array cost about 1 GB before
//! a single cell was read. Here every key goes straight to its field's
//! type, whatever the order of the keys; the rules are the derived ones:
//! `format` is required, each format takes only its own fields
//! (`occupancy_grid` ignores unknown ones, as a ROS message may carry
//! more), a field may appear once, and the defaults are those of the
//! structs in the parent module.

use std::fmt;

use serde::de::{self, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::api::de::{only, read, required, FlatFields, FlatVisitor};
use crate::api::integral::{self, Ints};
use serde::{Deserialize, Deserializer};

use super::{
    CostmapData, CostmapMetaData, CostmapSpec, GridSpec, ImageSpec, MapMetaData, MapSpec,
    ObstaclesSpec, OccupancyData, OccupancyGridSpec,
};
use crate::api::maps::MapRef;
use crate::map::image::{MapMode, NegateFlag};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Format {
    Grid,
    OccupancyGrid,
    Costmap,
    Image,
    Obstacles,
}

const GRID: &[&str] = &[
    "format",
    "size",
    "resolution",
    "origin",
    "cells",
    "cells_base64",
];
const IMAGE: &[&str] = &[
    "format",
    "image_base64",
    "yaml",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
    "mode",
];
const STORED: &[&str] = &["id", "digest"];
const OBSTACLES: &[&str] = &[
    "format",
    "bounds",
    "resolution",
    "circles",
    "rectangles",
    "spheres",
    "boxes",
];

/// Every field of every format, as read (`None`: absent).
#[derive(Default)]
struct Fields {
    format: Option<Format>,
    size: Option<Ints<u64>>,
    /// `Some(None)`: an explicit `null`.
    resolution: Option<Option<f64>>,
    origin: Option<Option<Vec<f64>>>,
    cells: Option<Option<Ints<i8>>>,
    cells_base64: Option<Option<String>>,
    header: Option<Option<serde_json::Value>>,
    info: Option<MapMetaData>,
    metadata: Option<CostmapMetaData>,
    /// `data` of `occupancy_grid` (int8) or `costmap` (uint8): the format
    /// may come after it, so it is read wide and narrowed in `build`.
    data: Option<WideData>,
    image_base64: Option<String>,
    yaml: Option<Option<String>>,
    negate: Option<Option<NegateFlag>>,
    occupied_thresh: Option<Option<f64>>,
    free_thresh: Option<Option<f64>>,
    mode: Option<Option<MapMode>>,
    bounds: Option<Vec<Vec<f64>>>,
    circles: Option<Vec<Vec<f64>>>,
    rectangles: Option<Vec<Vec<f64>>>,
    spheres: Option<Vec<Vec<f64>>>,
    boxes: Option<Vec<Vec<f64>>>,
    /// A stored map's reference: `id` (and `digest`) without `format`.
    id: Option<String>,
    digest: Option<Option<String>>,
    /// Names of the fields present, for the per-format check.
    present: Vec<&'static str>,
    /// Keys no format knows.
    unknown: Vec<String>,
}

/// A number field with a default: absent → `default`, `null` refused.
fn number_or<E: de::Error>(v: Option<Option<f64>>, default: f64) -> Result<f64, E> {
    match v {
        None => Ok(default),
        Some(Some(x)) => Ok(x),
        Some(None) => Err(de::Error::invalid_type(de::Unexpected::Unit, &"f64")),
    }
}

impl FlatFields for Fields {
    type Value = MapSpec;
    const EXPECTING: &'static str = "a map object with a \"format\" field";

    fn read_entry<'de, A: MapAccess<'de>>(
        &mut self,
        key: &str,
        map: &mut A,
    ) -> Result<(), A::Error> {
        let p = &mut self.present;
        match key {
            "format" => read(map, &mut self.format, "format", p),
            "size" => read(map, &mut self.size, "size", p),
            "resolution" => read(map, &mut self.resolution, "resolution", p),
            "origin" => read(map, &mut self.origin, "origin", p),
            "cells" => read(map, &mut self.cells, "cells", p),
            "cells_base64" => read(map, &mut self.cells_base64, "cells_base64", p),
            "header" => read(map, &mut self.header, "header", p),
            "info" => read(map, &mut self.info, "info", p),
            "metadata" => read(map, &mut self.metadata, "metadata", p),
            "data" => read(map, &mut self.data, "data", p),
            "image_base64" => read(map, &mut self.image_base64, "image_base64", p),
            "yaml" => read(map, &mut self.yaml, "yaml", p),
            "negate" => read(map, &mut self.negate, "negate", p),
            "occupied_thresh" => read(map, &mut self.occupied_thresh, "occupied_thresh", p),
            "free_thresh" => read(map, &mut self.free_thresh, "free_thresh", p),
            "mode" => read(map, &mut self.mode, "mode", p),
            "bounds" => read(map, &mut self.bounds, "bounds", p),
            "circles" => read(map, &mut self.circles, "circles", p),
            "rectangles" => read(map, &mut self.rectangles, "rectangles", p),
            "spheres" => read(map, &mut self.spheres, "spheres", p),
            "boxes" => read(map, &mut self.boxes, "boxes", p),
            "id" => read(map, &mut self.id, "id", p),
            "digest" => read(map, &mut self.digest, "digest", p),
            other => {
                map.next_value::<IgnoredAny>()?;
                self.unknown.push(other.to_string());
                Ok(())
            }
        }
    }

    fn build<E: de::Error>(self) -> Result<MapSpec, E> {
        if self.format.is_none() && self.id.is_some() {
            self.only(STORED)?;
            return Ok(MapSpec::Stored(MapRef {
                id: required(self.id, "id")?,
                digest: self.digest.flatten(),
            }));
        }
        let format = required(self.format, "format")?;
        match format {
            Format::Grid => {
                self.only(GRID)?;
                Ok(MapSpec::Grid(GridSpec {
                    size: required(self.size, "size")?.0,
                    resolution: number_or(self.resolution, 1.0)?,
                    origin: self.origin.flatten(),
                    cells: self.cells.flatten().map(|Ints(c)| c),
                    cells_base64: self.cells_base64.flatten(),
                }))
            }
            Format::OccupancyGrid => {
                // A ROS message may carry more: ignored.
                Ok(MapSpec::OccupancyGrid(OccupancyGridSpec {
                    header: self.header.flatten(),
                    info: required(self.info, "info")?,
                    data: match required(self.data, "data")? {
                        WideData::Values(v) => OccupancyData::Values(narrow(v, "int8")?),
                        WideData::Base64(b) => OccupancyData::Base64(b),
                    },
                }))
            }
            Format::Costmap => {
                // A ROS message may carry more: ignored.
                Ok(MapSpec::Costmap(CostmapSpec {
                    header: self.header.flatten(),
                    metadata: required(self.metadata, "metadata")?,
                    data: match required(self.data, "data")? {
                        WideData::Values(v) => CostmapData::Values(narrow(v, "uint8")?),
                        WideData::Base64(b) => CostmapData::Base64(b),
                    },
                }))
            }
            Format::Image => {
                self.only(IMAGE)?;
                Ok(MapSpec::Image(ImageSpec {
                    image_base64: required(self.image_base64, "image_base64")?,
                    yaml: self.yaml.flatten(),
                    resolution: self.resolution.flatten(),
                    origin: self.origin.flatten(),
                    negate: self.negate.flatten(),
                    occupied_thresh: self.occupied_thresh.flatten(),
                    free_thresh: self.free_thresh.flatten(),
                    mode: self.mode.flatten(),
                }))
            }
            Format::Obstacles => {
                self.only(OBSTACLES)?;
                Ok(MapSpec::Obstacles(ObstaclesSpec {
                    bounds: required(self.bounds, "bounds")?,
                    resolution: number_or(self.resolution, 1.0)?,
                    circles: self.circles.unwrap_or_default(),
                    rectangles: self.rectangles.unwrap_or_default(),
                    spheres: self.spheres.unwrap_or_default(),
                    boxes: self.boxes.unwrap_or_default(),
                }))
            }
        }
    }
}

impl Fields {
    /// Refuses fields outside `allowed`, and unknown keys.
    fn only<E: de::Error>(&self, allowed: &'static [&'static str]) -> Result<(), E> {
        only(&self.present, allowed)?;
        match self.unknown.first() {
            Some(name) => Err(de::Error::unknown_field(name, allowed)),
            None => Ok(()),
        }
    }
}

impl<'de> Deserialize<'de> for MapSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(FlatVisitor::<Fields>::new())
    }
}

/// `data` before the format is known: values as `i16` (both int8 and
/// uint8 fit; 2 bytes a value, less than the JSON text of it).
enum WideData {
    Values(Vec<i16>),
    Base64(String),
}

/// The values as `T`, or an error naming the first one that does not fit.
fn narrow<T: TryFrom<i16>, E: de::Error>(values: Vec<i16>, kind: &str) -> Result<Vec<T>, E> {
    let mut out = Vec::with_capacity(values.len());
    for (i, v) in values.into_iter().enumerate() {
        out.push(
            T::try_from(v).map_err(|_| {
                de::Error::custom(format!("data[{i}] = {v} does not fit in {kind}"))
            })?,
        );
    }
    Ok(out)
}

/// Cells as read: an array of `T` or a base64 string.
enum ReadCells<T> {
    Values(Vec<T>),
    Base64(String),
}

/// Reads an array of `T` or a base64 string; `what` is the message.
struct CellsVisitor<T> {
    what: &'static str,
    _t: std::marker::PhantomData<T>,
}

impl<T> CellsVisitor<T> {
    fn new(what: &'static str) -> Self {
        Self {
            what,
            _t: std::marker::PhantomData,
        }
    }
}

impl<'de, T: TryFrom<i128>> Visitor<'de> for CellsVisitor<T> {
    type Value = ReadCells<T>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.what)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        integral::read_seq(&mut seq).map(ReadCells::Values)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(ReadCells::Base64(v.to_string()))
    }

    fn visit_string<E: de::Error>(self, v: String) -> Result<Self::Value, E> {
        Ok(ReadCells::Base64(v))
    }
}

impl<'de> Deserialize<'de> for WideData {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let what = "an array of cell values (int8 for occupancy_grid, uint8 for costmap) or a \
                    base64 string of the bytes";
        Ok(
            match deserializer.deserialize_any(CellsVisitor::<i16>::new(what))? {
                ReadCells::Values(v) => WideData::Values(v),
                ReadCells::Base64(b) => WideData::Base64(b),
            },
        )
    }
}

impl<'de> Deserialize<'de> for CostmapData {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let what = "an array of Nav2 costs (uint8) or a base64 string of the bytes";
        Ok(
            match deserializer.deserialize_any(CellsVisitor::<u8>::new(what))? {
                ReadCells::Values(v) => CostmapData::Values(v),
                ReadCells::Base64(b) => CostmapData::Base64(b),
            },
        )
    }
}

impl<'de> Deserialize<'de> for OccupancyData {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let what = "an array of ROS values (int8) or a base64 string of the int8 bytes";
        Ok(
            match deserializer.deserialize_any(CellsVisitor::<i8>::new(what))? {
                ReadCells::Values(v) => OccupancyData::Values(v),
                ReadCells::Base64(b) => OccupancyData::Base64(b),
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn parse(v: serde_json::Value) -> Result<MapSpec, String> {
        serde_json::from_str(&v.to_string()).map_err(|e| e.to_string())
    }

    #[test]
    fn key_order_does_not_matter() {
        let first = parse(json!({"format": "grid", "size": [2, 1], "cells": [0, 100]})).unwrap();
        let last = parse(json!({"cells": [0, 100], "size": [2, 1], "format": "grid"})).unwrap();
        assert_eq!(first, last);
        let MapSpec::Grid(g) = last else { panic!() };
        assert_eq!((g.resolution, g.cells), (1.0, Some(vec![0, 100])));
    }

    /// JSON Schema's `integer` includes `86.0`: every integer field takes
    /// it (schemathesis sent such sizes), and still refuses a fraction.
    #[test]
    fn integer_fields_take_integral_floats() {
        let g = parse(json!({"format": "grid", "size": [2.0, 1], "cells": [0.0, 100.0]})).unwrap();
        let MapSpec::Grid(g) = g else { panic!() };
        assert_eq!((g.size, g.cells), (vec![2, 1], Some(vec![0, 100])));
        let info = json!({"resolution": 0.5, "width": 2.0, "height": 1e0,
                          "origin": {"position": {"x": 0, "y": 0}}});
        let o = parse(json!({"format": "occupancy_grid", "info": info, "data": [-1.0, 100]}));
        let MapSpec::OccupancyGrid(o) = o.unwrap() else {
            panic!()
        };
        assert_eq!((o.info.width, o.info.height), (2, 1));
        assert_eq!(o.data, OccupancyData::Values(vec![-1, 100]));
        let metadata = json!({"resolution": 0.05, "size_x": 2.0, "size_y": 1.0,
                              "origin": {"position": {"x": 0, "y": 0}}});
        let c = parse(json!({"format": "costmap", "metadata": metadata, "data": [254.0, 0]}));
        let MapSpec::Costmap(c) = c.unwrap() else {
            panic!()
        };
        assert_eq!(
            (c.metadata.size_x, c.data),
            (2, CostmapData::Values(vec![254, 0]))
        );
        for bad in [
            json!({"format": "grid", "size": [2.5, 1], "cells": [0, 0]}),
            json!({"format": "grid", "size": [2, 1], "cells": [0, 0.5]}),
            json!({"format": "grid", "size": [-2.0, 1], "cells": [0, 0]}),
            json!({"format": "occupancy_grid", "info": info, "data": [0.5, 0]}),
        ] {
            assert!(parse(bad.clone()).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_derived_rules_hold() {
        let err = |v| parse(v).unwrap_err();
        assert!(err(json!({"size": [1, 1], "cells": [0]})).contains("missing field `format`"));
        assert!(err(json!({"format": "hex"})).contains("unknown variant `hex`"));
        let e = err(json!({"format": "grid", "size": [1, 1], "cells": [0], "colour": 1}));
        assert!(
            e.contains("unknown field `colour`, expected one of `format`, `size`"),
            "{e}"
        );
        let e = err(json!({"format": "grid", "size": [1, 1], "image_base64": "AA=="}));
        assert!(e.contains("unknown field `image_base64`"), "{e}");
        let dup = serde_json::from_str::<MapSpec>(r#"{"format":"grid","size":[1,1],"size":[2,2]}"#);
        let e = dup.unwrap_err().to_string();
        assert!(e.contains("duplicate field `size`"), "{e}");
        assert!(err(json!({"format": "grid", "cells": [0]})).contains("missing field `size`"));
        let e = err(json!({"format": "grid", "size": [1, 1], "cells": [0], "resolution": null}));
        assert!(e.contains("invalid type: null"), "{e}");
        assert!(err(json!({"format": "grid", "size": [1, 1], "cells": [200]})).contains("200"));
        assert!(err(json!({"format": "obstacles"})).contains("missing field `bounds`"));
        assert!(err(json!({"format": "image"})).contains("missing field `image_base64`"));
        assert!(err(json!([1, 2])).contains("a map object"));
    }

    #[test]
    fn each_format_reads_its_defaults() {
        let MapSpec::Image(i) =
            parse(json!({"format": "image", "image_base64": "AA==", "resolution": null})).unwrap()
        else {
            panic!()
        };
        assert_eq!((i.resolution, i.mode, i.negate), (None, None, None));
        let MapSpec::Obstacles(o) =
            parse(json!({"bounds": [[0, 0], [1, 1]], "format": "obstacles",
            "circles": [[0.5, 0.5, 0.1]]}))
            .unwrap()
        else {
            panic!()
        };
        assert_eq!((o.resolution, o.circles.len(), o.boxes.len()), (1.0, 1, 0));
    }

    /// A ROS message may carry fields of its own: `occupancy_grid` ignores
    /// unknown keys, and `data` is an array or a base64 string.
    #[test]
    fn occupancy_grid_ignores_extra_fields_and_takes_both_data_forms() {
        let info = json!({"resolution": 0.5, "width": 2, "height": 1,
                          "origin": {"position": {"x": 0, "y": 0}}});
        let a = parse(
            json!({"format": "occupancy_grid", "info": info, "data": [0, 100],
                             "header": {"frame_id": "map"}, "extra": [1, 2, 3]}),
        )
        .unwrap();
        let MapSpec::OccupancyGrid(a) = a else {
            panic!()
        };
        assert_eq!(a.data, OccupancyData::Values(vec![0, 100]));
        let b = parse(json!({"data": "AGQ=", "format": "occupancy_grid", "info": info})).unwrap();
        let MapSpec::OccupancyGrid(b) = b else {
            panic!()
        };
        assert_eq!(b.data, OccupancyData::Base64("AGQ=".into()));
        let e =
            parse(json!({"format": "occupancy_grid", "info": info, "data": {"x": 1}})).unwrap_err();
        assert!(e.contains("an array of cell values (int8"), "{e}");
        let e =
            parse(json!({"format": "occupancy_grid", "info": info, "data": [0, 200]})).unwrap_err();
        assert!(e.contains("data[1] = 200 does not fit in int8"), "{e}");
    }

    #[test]
    fn a_stored_map_is_named_by_id_without_a_format() {
        let r = parse(json!({"id": "warehouse"})).unwrap();
        assert_eq!(
            r,
            MapSpec::Stored(MapRef {
                id: "warehouse".into(),
                digest: None
            })
        );
        let r = parse(json!({"digest": "ab12", "id": "w"})).unwrap();
        assert_eq!(
            r,
            MapSpec::Stored(MapRef {
                id: "w".into(),
                digest: Some("ab12".into())
            })
        );
        assert!(parse(json!({"id": "w", "size": [1, 1]})).is_err());
        // It serialises back to the same object.
        assert_eq!(
            serde_json::to_value(&r).unwrap(),
            json!({"id": "w", "digest": "ab12"})
        );
        // An inline map keeps its `format` tag first.
        let g = parse(json!({"format": "grid", "size": [1, 1], "cells": [0]})).unwrap();
        let text = serde_json::to_string(&g).unwrap();
        assert!(text.starts_with("{\"format\":\"grid\""), "{text}");
    }

    #[test]
    fn costmap_reads_uint8_data_in_any_key_order() {
        let metadata = json!({"resolution": 0.05, "size_x": 3, "size_y": 1, "layer": "master",
                              "origin": {"position": {"x": 1.0, "y": 2.0}}});
        let c = parse(json!({"data": [0, 200, 255], "metadata": metadata,
                             "format": "costmap", "header": {"frame_id": "map"}}))
        .unwrap();
        let MapSpec::Costmap(c) = c else { panic!() };
        assert_eq!(c.data, CostmapData::Values(vec![0, 200, 255]));
        assert_eq!((c.metadata.size_x, c.metadata.size_y), (3, 1));
        let e = parse(json!({"format": "costmap", "metadata": metadata, "data": [0, -1, 0]}))
            .unwrap_err();
        assert!(e.contains("data[1] = -1 does not fit in uint8"), "{e}");
        let e = parse(json!({"format": "costmap", "data": [0]})).unwrap_err();
        assert!(e.contains("metadata"), "{e}");
    }

    /// What it is for: the JSON of a large map is read once, into the typed
    /// cells, with no untyped copy (the derived form kept ~32 bytes per
    /// cell; a Vec<i8> is 1).
    #[test]
    fn a_large_cells_array_round_trips() {
        let cells: Vec<i8> = (0..100_000)
            .map(|i| if i % 7 == 0 { 100 } else { 0 })
            .collect();
        let text = json!({"cells": cells, "format": "grid", "size": [1000, 100]}).to_string();
        let MapSpec::Grid(g) = serde_json::from_str::<MapSpec>(&text).unwrap() else {
            panic!()
        };
        assert_eq!(g.cells.as_deref(), Some(cells.as_slice()));
    }
}
