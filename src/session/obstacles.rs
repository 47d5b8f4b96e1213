//! The named obstacles of a session created from an `obstacles` map: the
//! shapes with their ids, `add`/`remove` edits, and rasterisation by
//! [`crate::map::rasterize`], the code that built the initial map.
//!
//! The shapes of the create request get the ids `circles/0`,
//! `rectangles/1`, `spheres/0`, `boxes/2`, … (their list and index in the
//! request); an added shape brings its own id, which must be new.

use crate::api::map_spec::ObstaclesSpec;
use crate::api::session::NamedObstacle;
use crate::map::rasterize::rasterize;
use crate::map::{Grid, MapError, MapLimits, WorkBudget};

/// The shape kinds as the wire names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Circle,
    Rectangle,
    Sphere,
    Cuboid,
}

impl Kind {
    /// The request's list of this kind (the prefix of initial ids).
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

    /// Circles and spheres are balls; rectangles and boxes are boxes.
    fn is_ball(self) -> bool {
        matches!(self, Kind::Circle | Kind::Sphere)
    }
}

/// A shape in `D` dimensions: what the rasteriser marks.
#[derive(Debug, Clone, PartialEq)]
enum Geometry<const D: usize> {
    Ball { centre: [f64; D], radius: f64 },
    Aabb { corner: [f64; D], extent: [f64; D] },
}

impl<const D: usize> Geometry<D> {
    /// From a kind's numbers (`numbers.len()` is the kind's arity and the
    /// kind is of dimension `D`: checked by the callers).
    fn of(kind: Kind, numbers: &[f64]) -> Self {
        let mut a = [0.0; D];
        a.copy_from_slice(&numbers[..D]);
        if kind.is_ball() {
            Geometry::Ball {
                centre: a,
                radius: numbers[D],
            }
        } else {
            let mut extent = [0.0; D];
            extent.copy_from_slice(&numbers[D..2 * D]);
            Geometry::Aabb { corner: a, extent }
        }
    }

    /// World-space bounding box.
    fn aabb(&self) -> ([f64; D], [f64; D]) {
        match self {
            Geometry::Ball { centre, radius } => {
                (centre.map(|c| c - radius), centre.map(|c| c + radius))
            }
            Geometry::Aabb { corner, extent } => {
                let mut hi = *corner;
                for (h, e) in hi.iter_mut().zip(extent) {
                    *h += e;
                }
                (*corner, hi)
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Shape<const D: usize> {
    id: String,
    geometry: Geometry<D>,
}

/// The current obstacle set of a geometric session on a `D`-dimensional
/// map.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSet<const D: usize> {
    bounds: ([f64; D], [f64; D]),
    resolution: f64,
    shapes: Vec<Shape<D>>,
}

impl<const D: usize> ObstacleSet<D> {
    /// The set of an `obstacles` map, ids by list and index.
    ///
    /// # Errors
    /// [`MapError::Invalid`] when the bounds or a shape do not have the
    /// numbers a `D`-dimensional map needs (not expected once the same
    /// spec has built the initial map).
    pub fn from_spec(spec: &ObstaclesSpec) -> Result<Self, MapError> {
        let corner = |v: Option<&Vec<f64>>| -> Result<[f64; D], MapError> {
            v.and_then(|v| <[f64; D]>::try_from(v.as_slice()).ok())
                .ok_or_else(|| {
                    MapError::Invalid(format!("obstacles bounds must be two {D}D corners"))
                })
        };
        let bounds = (corner(spec.bounds.first())?, corner(spec.bounds.get(1))?);
        let mut shapes = Vec::new();
        for (kind, list) in [
            (Kind::Circle, &spec.circles),
            (Kind::Rectangle, &spec.rectangles),
            (Kind::Sphere, &spec.spheres),
            (Kind::Cuboid, &spec.boxes),
        ] {
            for (i, numbers) in list.iter().enumerate() {
                if kind.dimension() != D || numbers.len() != kind.arity() {
                    return Err(MapError::Invalid(format!(
                        "{} {i} does not fit a {D}D obstacles map",
                        kind.name()
                    )));
                }
                shapes.push(Shape {
                    id: format!("{}/{i}", kind.list()),
                    geometry: Geometry::of(kind, numbers),
                });
            }
        }
        Ok(Self {
            bounds,
            resolution: spec.resolution,
            shapes,
        })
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
    pub fn remove(&mut self, id: &str) -> Result<([f64; D], [f64; D]), String> {
        let at = self
            .shapes
            .iter()
            .position(|s| s.id == id)
            .ok_or_else(|| format!("no obstacle with id {id:?}"))?;
        Ok(self.shapes.remove(at).geometry.aabb())
    }

    /// Adds `o` and returns its bounding box.
    ///
    /// # Errors
    /// A message for a duplicate id, not exactly one shape, a shape of the
    /// other dimension, the wrong count of numbers, a non-finite number or
    /// a size that is not positive.
    pub fn add(&mut self, o: &NamedObstacle) -> Result<([f64; D], [f64; D]), String> {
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
        if kind.dimension() != D {
            return Err(format!(
                "obstacle {:?}: a {} is for {}D maps, this map is {D}D",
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
        if numbers[D..].iter().any(|v| *v <= 0.0) {
            return Err(format!(
                "obstacle {:?} sizes (radius or extents) must be > 0",
                o.id
            ));
        }
        let shape = Shape {
            id: o.id.clone(),
            geometry: Geometry::of(*kind, numbers),
        };
        let aabb = shape.geometry.aabb();
        self.shapes.push(shape);
        Ok(aabb)
    }

    /// The obstacle map of the current set, not inflated, built like the
    /// initial `obstacles` map, within `budget`.
    ///
    /// # Errors
    /// As [`rasterize`]: [`MapError::TooComplex`] when the shapes added
    /// since cover more than `limits.max_raster_cells`, and `budget`'s
    /// [`MapError::OutOfTime`] / [`MapError::Cancelled`].
    pub fn rasterize(&self, limits: &MapLimits, budget: &WorkBudget) -> Result<Grid<D>, MapError> {
        let mut balls = Vec::new();
        let mut boxes = Vec::new();
        for s in &self.shapes {
            match s.geometry {
                Geometry::Ball { centre, radius } => balls.push((centre, radius)),
                Geometry::Aabb { corner, extent } => boxes.push((corner, extent)),
            }
        }
        rasterize(self.bounds, self.resolution, &balls, &boxes, limits, budget)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> ObstacleSet<2> {
        ObstacleSet::from_spec(&ObstaclesSpec {
            bounds: vec![vec![0.0, 0.0], vec![10.0, 10.0]],
            resolution: 1.0,
            circles: vec![vec![2.0, 2.0, 1.0]],
            rectangles: vec![vec![5.0, 5.0, 2.0, 3.0]],
            spheres: Vec::new(),
            boxes: Vec::new(),
        })
        .unwrap()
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
        assert_eq!(s.remove("rectangles/0").unwrap(), ([5.0, 5.0], [7.0, 8.0]));
        assert_eq!(s.remove("circles/0").unwrap(), ([1.0, 1.0], [3.0, 3.0]));
        assert!(s.is_empty());
        assert!(s.remove("circles/0").is_err());
    }

    #[test]
    fn a_spec_of_the_other_dimension_is_refused() {
        let spec = ObstaclesSpec {
            bounds: vec![vec![0.0, 0.0], vec![10.0, 10.0]],
            resolution: 1.0,
            circles: vec![vec![2.0, 2.0, 1.0]],
            rectangles: Vec::new(),
            spheres: Vec::new(),
            boxes: Vec::new(),
        };
        assert!(ObstacleSet::<3>::from_spec(&spec).is_err());
        assert_eq!(ObstacleSet::<2>::from_spec(&spec).unwrap().len(), 1);
    }

    #[test]
    fn add_checks_every_field() {
        let mut s = set();
        let ok = NamedObstacle {
            circle: Some(vec![8.0, 2.0, 0.5]),
            ..named("mover")
        };
        assert_eq!(s.add(&ok).unwrap(), ([7.5, 1.5], [8.5, 2.5]));
        assert!(s.add(&ok).unwrap_err().contains("already exists"));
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
            let e = s.add(&bad).unwrap_err();
            assert!(e.contains(why), "{e}");
        }
        assert_eq!(s.len(), 3, "rejected shapes were not added");
    }

    #[test]
    fn rasterize_reflects_the_edits() {
        let mut s = set();
        let before = s
            .rasterize(&MapLimits::default(), &WorkBudget::unlimited())
            .unwrap();
        assert!(before.is_blocked([5, 6]) && before.is_blocked([2, 2]));
        s.remove("rectangles/0").unwrap();
        s.add(&NamedObstacle {
            rectangle: Some(vec![0.0, 8.0, 3.0, 1.0]),
            ..named("shelf")
        })
        .unwrap();
        let after = s
            .rasterize(&MapLimits::default(), &WorkBudget::unlimited())
            .unwrap();
        assert!(!after.is_blocked([5, 6]));
        assert!(after.is_blocked([2, 2]) && after.is_blocked([1, 8]));
    }

    #[test]
    fn rasterize_builds_the_initial_map_again() {
        use crate::api::map_spec::MapSpec;
        use crate::map::{AnyGrid, MapOptions};
        let spec = ObstaclesSpec {
            bounds: vec![vec![0.0, 0.0, 0.0], vec![6.0, 5.0, 4.0]],
            resolution: 0.5,
            circles: Vec::new(),
            rectangles: Vec::new(),
            spheres: vec![vec![2.0, 2.0, 2.0, 1.2]],
            boxes: vec![vec![4.0, 0.5, 0.0, 1.0, 3.0, 2.5]],
        };
        let AnyGrid::D3(initial) = MapSpec::Obstacles(spec.clone())
            .to_grid(&MapOptions::default(), &MapLimits::default())
            .unwrap()
        else {
            panic!("3D")
        };
        let again = ObstacleSet::<3>::from_spec(&spec)
            .unwrap()
            .rasterize(&MapLimits::default(), &WorkBudget::unlimited())
            .unwrap();
        assert_eq!(again.size(), initial.size());
        assert_eq!(again.blocked_cells(), initial.blocked_cells());
    }
}
