//! The named obstacles of a session created from an `obstacles` map: the
//! shapes with their ids, `add`/`remove` edits, and rasterisation with the
//! same code as the initial map.
//!
//! The shapes of the create request get the ids `circles/0`,
//! `rectangles/1`, `spheres/0`, `boxes/2`, … (their list and index in the
//! request); an added shape brings its own id, which must be new.

use serde::{Deserialize, Serialize};

use crate::api::map_spec::{MapSpec, ObstaclesSpec};
use crate::map::{AnyGrid, MapError, MapLimits, MapOptions};

/// A shape with an id, as sent in an `obstacles` update's `add`. Exactly
/// one of the shape fields is given, matching the map's dimension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NamedObstacle {
    /// Unique within the session.
    #[schema(example = "box-7")]
    pub id: String,
    /// 2D `[x, y, r]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circle: Option<Vec<f64>>,
    /// 2D `[x, y, w, h]`: lower-left corner, width, height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rectangle: Option<Vec<f64>>,
    /// 3D `[x, y, z, r]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<Vec<f64>>,
    /// 3D `[x, y, z, w, h, d]`: lower corner and extents.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub cuboid: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Circle,
    Rectangle,
    Sphere,
    Cuboid,
}

impl Kind {
    fn list(self) -> &'static str {
        match self {
            Kind::Circle => "circles",
            Kind::Rectangle => "rectangles",
            Kind::Sphere => "spheres",
            Kind::Cuboid => "boxes",
        }
    }

    fn name(self) -> &'static str {
        match self {
            Kind::Circle => "circle",
            Kind::Rectangle => "rectangle",
            Kind::Sphere => "sphere",
            Kind::Cuboid => "box",
        }
    }

    fn arity(self) -> usize {
        match self {
            Kind::Circle => 3,
            Kind::Rectangle | Kind::Sphere => 4,
            Kind::Cuboid => 6,
        }
    }

    fn dimension(self) -> usize {
        match self {
            Kind::Circle | Kind::Rectangle => 2,
            Kind::Sphere | Kind::Cuboid => 3,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Shape {
    id: String,
    kind: Kind,
    numbers: Vec<f64>,
}

impl Shape {
    /// World-space bounding box.
    fn aabb(&self) -> (Vec<f64>, Vec<f64>) {
        let n = &self.numbers;
        match self.kind {
            Kind::Circle | Kind::Sphere => {
                let d = self.kind.dimension();
                let r = n[d];
                (
                    n[..d].iter().map(|c| c - r).collect(),
                    n[..d].iter().map(|c| c + r).collect(),
                )
            }
            Kind::Rectangle | Kind::Cuboid => {
                let d = self.kind.dimension();
                (
                    n[..d].to_vec(),
                    n[..d].iter().zip(&n[d..]).map(|(c, e)| c + e).collect(),
                )
            }
        }
    }
}

/// The current obstacle set of a geometric session.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSet {
    bounds: Vec<Vec<f64>>,
    resolution: f64,
    shapes: Vec<Shape>,
}

impl ObstacleSet {
    /// The set of an `obstacles` map, ids by list and index.
    pub fn from_spec(spec: &ObstaclesSpec) -> Self {
        let mut shapes = Vec::new();
        for (kind, list) in [
            (Kind::Circle, &spec.circles),
            (Kind::Rectangle, &spec.rectangles),
            (Kind::Sphere, &spec.spheres),
            (Kind::Cuboid, &spec.boxes),
        ] {
            for (i, numbers) in list.iter().enumerate() {
                shapes.push(Shape {
                    id: format!("{}/{i}", kind.list()),
                    kind,
                    numbers: numbers.clone(),
                });
            }
        }
        Self {
            bounds: spec.bounds.clone(),
            resolution: spec.resolution,
            shapes,
        }
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there is no shape.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Removes the shape `id` and returns its bounding box.
    ///
    /// # Errors
    /// A message when no shape has that id.
    pub fn remove(&mut self, id: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
        let at = self
            .shapes
            .iter()
            .position(|s| s.id == id)
            .ok_or_else(|| format!("no obstacle with id {id:?}"))?;
        Ok(self.shapes.remove(at).aabb())
    }

    /// Adds `o` and returns its bounding box.
    ///
    /// # Errors
    /// A message for a duplicate id, not exactly one shape, a shape of the
    /// other dimension, the wrong count of numbers, a non-finite number or
    /// a size that is not positive.
    pub fn add(&mut self, o: &NamedObstacle, dim: usize) -> Result<(Vec<f64>, Vec<f64>), String> {
        if o.id.is_empty() {
            return Err("obstacle id must not be empty".into());
        }
        if self.shapes.iter().any(|s| s.id == o.id) {
            return Err(format!("an obstacle with id {:?} already exists", o.id));
        }
        let given: Vec<(Kind, &Vec<f64>)> = [
            (Kind::Circle, &o.circle),
            (Kind::Rectangle, &o.rectangle),
            (Kind::Sphere, &o.sphere),
            (Kind::Cuboid, &o.cuboid),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.as_ref().map(|v| (k, v)))
        .collect();
        let [(kind, numbers)] = given.as_slice() else {
            return Err(format!(
                "obstacle {:?} must have exactly one of circle, rectangle, sphere, box",
                o.id
            ));
        };
        if kind.dimension() != dim {
            return Err(format!(
                "obstacle {:?}: a {} is for {}D maps, this map is {dim}D",
                o.id,
                kind.name(),
                kind.dimension()
            ));
        }
        if numbers.len() != kind.arity() {
            return Err(format!(
                "obstacle {:?} has {} numbers, expected {}",
                o.id,
                numbers.len(),
                kind.arity()
            ));
        }
        if numbers.iter().any(|v| !v.is_finite()) {
            return Err(format!("obstacle {:?} numbers must be finite", o.id));
        }
        if numbers[dim..].iter().any(|v| *v <= 0.0) {
            return Err(format!(
                "obstacle {:?} sizes (radius or extents) must be > 0",
                o.id
            ));
        }
        let shape = Shape {
            id: o.id.clone(),
            kind: *kind,
            numbers: numbers.to_vec(),
        };
        let aabb = shape.aabb();
        self.shapes.push(shape);
        Ok(aabb)
    }

    /// The obstacle map of the current set (no inflation: `opts` should
    /// have `robot_radius` 0), built like the initial `obstacles` map.
    ///
    /// # Errors
    /// As [`MapSpec::to_grid`] (not expected: every shape was checked).
    pub fn rasterize(&self, opts: &MapOptions, limits: &MapLimits) -> Result<AnyGrid, MapError> {
        let mut spec = ObstaclesSpec {
            bounds: self.bounds.clone(),
            resolution: self.resolution,
            circles: Vec::new(),
            rectangles: Vec::new(),
            spheres: Vec::new(),
            boxes: Vec::new(),
        };
        for s in &self.shapes {
            let list = match s.kind {
                Kind::Circle => &mut spec.circles,
                Kind::Rectangle => &mut spec.rectangles,
                Kind::Sphere => &mut spec.spheres,
                Kind::Cuboid => &mut spec.boxes,
            };
            list.push(s.numbers.clone());
        }
        MapSpec::Obstacles(spec).to_grid(opts, limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> ObstacleSet {
        ObstacleSet::from_spec(&ObstaclesSpec {
            bounds: vec![vec![0.0, 0.0], vec![10.0, 10.0]],
            resolution: 1.0,
            circles: vec![vec![2.0, 2.0, 1.0]],
            rectangles: vec![vec![5.0, 5.0, 2.0, 3.0]],
            spheres: Vec::new(),
            boxes: Vec::new(),
        })
    }

    fn named(id: &str) -> NamedObstacle {
        NamedObstacle {
            id: id.into(),
            circle: None,
            rectangle: None,
            sphere: None,
            cuboid: None,
        }
    }

    #[test]
    fn initial_ids_and_bounding_boxes() {
        let mut s = set();
        assert_eq!(
            s.remove("rectangles/0").unwrap(),
            (vec![5.0, 5.0], vec![7.0, 8.0])
        );
        assert_eq!(
            s.remove("circles/0").unwrap(),
            (vec![1.0, 1.0], vec![3.0, 3.0])
        );
        assert!(s.is_empty());
        assert!(s.remove("circles/0").is_err());
    }

    #[test]
    fn add_checks_every_field() {
        let mut s = set();
        let ok = NamedObstacle {
            circle: Some(vec![8.0, 2.0, 0.5]),
            ..named("mover")
        };
        assert_eq!(s.add(&ok, 2).unwrap(), (vec![7.5, 1.5], vec![8.5, 2.5]));
        assert!(s.add(&ok, 2).unwrap_err().contains("already exists"));
        for (bad, why) in [
            (named("a"), "exactly one"),
            (
                NamedObstacle {
                    circle: Some(vec![1.0, 1.0, 1.0]),
                    rectangle: Some(vec![1.0, 1.0, 1.0, 1.0]),
                    ..named("b")
                },
                "exactly one",
            ),
            (
                NamedObstacle {
                    sphere: Some(vec![1.0, 1.0, 1.0, 1.0]),
                    ..named("c")
                },
                "3D maps",
            ),
            (
                NamedObstacle {
                    circle: Some(vec![1.0, 1.0]),
                    ..named("d")
                },
                "expected 3",
            ),
            (
                NamedObstacle {
                    circle: Some(vec![1.0, f64::NAN, 1.0]),
                    ..named("e")
                },
                "finite",
            ),
            (
                NamedObstacle {
                    rectangle: Some(vec![1.0, 1.0, 0.0, 1.0]),
                    ..named("f")
                },
                "> 0",
            ),
            (
                NamedObstacle {
                    circle: Some(vec![1.0, 1.0, 1.0]),
                    ..named("")
                },
                "empty",
            ),
        ] {
            let e = s.add(&bad, 2).unwrap_err();
            assert!(e.contains(why), "{e}");
        }
        assert_eq!(s.len(), 3, "rejected shapes were not added");
    }

    #[test]
    fn rasterize_reflects_the_edits() {
        let mut s = set();
        let opts = MapOptions {
            robot_radius: 0.0,
            ..MapOptions::default()
        };
        let AnyGrid::D2(before) = s.rasterize(&opts, &MapLimits::default()).unwrap() else {
            panic!("2D")
        };
        assert!(before.is_blocked([5, 6]) && before.is_blocked([2, 2]));
        s.remove("rectangles/0").unwrap();
        s.add(
            &NamedObstacle {
                rectangle: Some(vec![0.0, 8.0, 3.0, 1.0]),
                ..named("shelf")
            },
            2,
        )
        .unwrap();
        let AnyGrid::D2(after) = s.rasterize(&opts, &MapLimits::default()).unwrap() else {
            panic!("2D")
        };
        assert!(!after.is_blocked([5, 6]));
        assert!(after.is_blocked([2, 2]) && after.is_blocked([1, 8]));
    }
}
