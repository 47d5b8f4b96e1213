//! Start and goal as sent: a plain coordinate array (`[x, y]`, `[x, y, z]`)
//! or a ROS `geometry_msgs/PoseStamped` as rosbridge and `ros2 topic echo
//! --json` write it, so a Nav2 `ComputePathToPose` goal can be forwarded
//! as is.
//!
//! A pose's `header.frame_id` must be the map's frame (see
//! [`Position::check_frame`]); an empty one means the map's frame, as in
//! Nav2. On a 2D map `position.z` is ignored; the orientation is kept
//! for the `nav_msgs/Path` output (the goal's heading).

use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

/// The frame of a map that names none (every format but `occupancy_grid`
/// with a `header.frame_id`): ROS's global map frame.
pub const DEFAULT_MAP_FRAME: &str = "map";

/// A start or goal: coordinates, or a `geometry_msgs/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum Position {
    /// World coordinates, 2 or 3 numbers (matching the map).
    Coords(Vec<f64>),
    /// A ROS pose in the map's frame.
    Pose(PoseStamped),
}

/// `geometry_msgs/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PoseStamped {
    /// `std_msgs/Header`: only `frame_id` is read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<Header>,
    /// The pose.
    pub pose: Pose,
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Accepted and ignored (`builtin_interfaces/Time`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Object)]
    pub stamp: Option<serde_json::Value>,
    /// The pose's frame: the map's frame, or empty for "the map's".
    #[serde(default)]
    #[schema(example = "map")]
    pub frame_id: String,
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// `geometry_msgs/Point`.
    pub position: Point3,
    /// `geometry_msgs/Quaternion`; the goal's heading in a `nav_msgs/Path`
    /// answer. Default: the identity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<Quaternion>,
}

/// `geometry_msgs/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Point3 {
    /// x, world units.
    pub x: f64,
    /// y, world units.
    pub y: f64,
    /// z, world units (ignored on 2D maps). Default 0.
    #[serde(default)]
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// Rotation about z (yaw), radians, of a non-zero quaternion; `None`
    /// for a zero or non-finite one.
    pub fn yaw(&self) -> Option<f64> {
        let Quaternion { x, y, z, w } = *self;
        let norm2 = x * x + y * y + z * z + w * w;
        if !(norm2.is_finite() && norm2 > 0.0) {
            return None;
        }
        Some((2.0 * (w * z + x * y)).atan2(norm2 - 2.0 * (y * y + z * z)))
    }

    /// The rotation about z by `yaw` radians.
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, c) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }
}

impl Position {
    /// The coordinates for a `dim`-dimensional map (a pose gives `x, y`,
    /// and `z` in 3D). An array's length is checked later, with the map.
    pub fn coords(&self, dim: usize) -> Vec<f64> {
        match self {
            Position::Coords(c) => c.clone(),
            Position::Pose(p) => {
                let q = p.pose.position;
                [q.x, q.y, q.z][..dim.clamp(2, 3)].to_vec()
            }
        }
    }

    /// The pose's heading (yaw, radians) when it was sent as a pose with an
    /// orientation.
    pub fn yaw(&self) -> Option<f64> {
        match self {
            Position::Pose(p) => p.pose.orientation.and_then(|q| q.yaw()),
            Position::Coords(_) => None,
        }
    }

    /// `Ok` when the position is in `map_frame`: an array, a pose without
    /// a header or with an empty `frame_id`, or one that names `map_frame`.
    ///
    /// # Errors
    /// The frame the pose named, when it is another.
    pub fn check_frame<'a>(&'a self, map_frame: &str) -> Result<(), &'a str> {
        match self {
            Position::Pose(PoseStamped {
                header: Some(h), ..
            }) if !h.frame_id.is_empty() && h.frame_id != map_frame => Err(&h.frame_id),
            _ => Ok(()),
        }
    }
}

impl From<Vec<f64>> for Position {
    fn from(c: Vec<f64>) -> Self {
        Position::Coords(c)
    }
}

// An array or an object, told apart by the first token, so each shape
// gets its own precise error (an untagged enum only says "did not match").
impl<'de> Deserialize<'de> for Position {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct PositionVisitor;

        impl<'de> Visitor<'de> for PositionVisitor {
            type Value = Position;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(
                    "coordinates ([x, y] or [x, y, z]) or a geometry_msgs/PoseStamped object",
                )
            }

            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Position, A::Error> {
                Vec::<f64>::deserialize(de::value::SeqAccessDeserializer::new(seq))
                    .map(Position::Coords)
            }

            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Position, A::Error> {
                PoseStamped::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(Position::Pose)
            }
        }

        d.deserialize_any(PositionVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;
    use std::f64::consts::FRAC_1_SQRT_2;

    fn parse(v: serde_json::Value) -> Result<Position, serde_json::Error> {
        serde_json::from_value(v)
    }

    #[test]
    fn arrays_and_rosbridge_poses_parse_and_round_trip() {
        assert_eq!(
            parse(json!([1.0, 2.0])).unwrap(),
            Position::Coords(vec![1.0, 2.0])
        );
        let echo = json!({
            "header": {"stamp": {"sec": 5, "nanosec": 7}, "frame_id": "map"},
            "pose": {"position": {"x": 1.5, "y": -2.0, "z": 0.25},
                     "orientation": {"x": 0.0, "y": 0.0, "z": FRAC_1_SQRT_2, "w": FRAC_1_SQRT_2}}
        });
        let p = parse(echo).unwrap();
        assert_eq!(p.coords(2), vec![1.5, -2.0]);
        assert_eq!(p.coords(3), vec![1.5, -2.0, 0.25]);
        assert!((p.yaw().unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let again = parse(serde_json::to_value(&p).unwrap()).unwrap();
        assert_eq!(again, p);
        // Header and orientation are optional.
        let bare = parse(json!({"pose": {"position": {"x": 1, "y": 2}}})).unwrap();
        assert_eq!(bare.coords(2), vec![1.0, 2.0]);
        assert_eq!(bare.yaw(), None);
    }

    #[test]
    fn bad_shapes_say_what_is_wrong() {
        let e = parse(json!("1,2")).unwrap_err().to_string();
        assert!(e.contains("geometry_msgs/PoseStamped"), "{e}");
        let e = parse(json!({"pose": {"position": {"x": 1}}}))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing field `y`"), "{e}");
        let e = parse(json!({"pose": {"position": {"x": 1, "y": 2}}, "extra": 1}))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `extra`"), "{e}");
        assert!(parse(json!([1.0, "a"])).is_err());
    }

    #[test]
    fn frames_must_match_the_map_unless_empty() {
        let in_frame = |f: &str| {
            parse(json!({"header": {"frame_id": f}, "pose": {"position": {"x": 1, "y": 2}}}))
                .unwrap()
        };
        assert_eq!(in_frame("map").check_frame("map"), Ok(()));
        assert_eq!(in_frame("").check_frame("map"), Ok(()));
        assert_eq!(in_frame("odom").check_frame("map"), Err("odom"));
        assert_eq!(Position::Coords(vec![1.0, 2.0]).check_frame("x"), Ok(()));
    }

    #[test]
    fn yaw_round_trips_and_rejects_a_zero_quaternion() {
        for yaw in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            let q = Quaternion::from_yaw(yaw);
            assert!((q.yaw().unwrap() - yaw).abs() < 1e-12);
        }
        let zero = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(zero.yaw(), None);
    }
}
