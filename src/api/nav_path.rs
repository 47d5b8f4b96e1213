//! The path as a ROS `nav_msgs/Path` (asked for with `"output":
//! "nav_msgs/Path"`): the map's frame and a stamp in the header, and one
//! `PoseStamped` per map cell of travel, as Nav2's grid planners return it,
//! each facing along the path.
//!
//! Headings are yaw only (rotation about z, from the x–y direction of
//! travel; on a 3D map a vertical segment keeps the previous heading). The
//! last pose takes the goal's orientation when the goal was sent as a pose
//! with one, as Nav2's planners do.

use serde::{Deserialize, Serialize};

use super::pose::{Header, Point3, Pose, PoseStamped, Quaternion};

/// Which shape the response's path is also given in.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub enum OutputFormat {
    /// `path` only: an array of points (the default).
    #[default]
    #[serde(rename = "path")]
    Path,
    /// `path`, and `ros_path` as a `nav_msgs/Path`.
    #[serde(rename = "nav_msgs/Path")]
    NavMsgsPath,
}

/// `nav_msgs/Path`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NavPath {
    /// The map's frame and the time the plan was made.
    pub header: Header,
    /// Start first, goal last, about one map cell apart.
    pub poses: Vec<PoseStamped>,
}

/// Seconds and nanoseconds since the Unix epoch (`builtin_interfaces/Time`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stamp {
    /// Whole seconds.
    pub sec: i64,
    /// Nanoseconds past `sec`.
    pub nanosec: u32,
}

impl Stamp {
    /// The current time.
    pub fn now() -> Self {
        let d = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        Stamp {
            sec: i64::try_from(d.as_secs()).unwrap_or(i64::MAX),
            nanosec: d.subsec_nanos(),
        }
    }
}

impl NavPath {
    /// `points` (2 or 3 coordinates each) densified so that consecutive
    /// poses are at most `spacing` apart, in `frame`, stamped `stamp`; the
    /// last pose faces `goal_yaw` when given, otherwise along the last
    /// segment. An empty path gives no poses.
    pub fn from_points(
        points: &[Vec<f64>],
        spacing: f64,
        frame: &str,
        goal_yaw: Option<f64>,
        stamp: Stamp,
    ) -> Self {
        let header = Header {
            stamp: serde_json::to_value(stamp).ok(),
            frame_id: frame.to_string(),
        };
        let mut placed: Vec<([f64; 3], f64)> = Vec::new();
        let mut yaw = 0.0;
        for (i, p) in points.iter().enumerate() {
            let here = xyz(p);
            let Some(next) = points.get(i + 1).map(|q| xyz(q)) else {
                placed.push((here, goal_yaw.unwrap_or(yaw)));
                break;
            };
            let (dx, dy) = (next[0] - here[0], next[1] - here[1]);
            if dx != 0.0 || dy != 0.0 {
                yaw = dy.atan2(dx);
            }
            let length = (0..3)
                .map(|a| (next[a] - here[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            let steps = if spacing > 0.0 && length.is_finite() {
                ((length / spacing).ceil() as usize).max(1)
            } else {
                1
            };
            for k in 0..steps {
                let t = k as f64 / steps as f64;
                let at = std::array::from_fn(|a| here[a] + t * (next[a] - here[a]));
                placed.push((at, yaw));
            }
        }
        let poses = placed
            .into_iter()
            .map(|(p, yaw)| PoseStamped {
                header: Some(header.clone()),
                pose: Pose {
                    position: Point3 {
                        x: p[0],
                        y: p[1],
                        z: p[2],
                    },
                    orientation: Some(Quaternion::from_yaw(yaw)),
                },
            })
            .collect();
        NavPath { header, poses }
    }
}

fn xyz(p: &[f64]) -> [f64; 3] {
    [
        p.first().copied().unwrap_or(0.0),
        p.get(1).copied().unwrap_or(0.0),
        p.get(2).copied().unwrap_or(0.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn yaw(p: &PoseStamped) -> f64 {
        p.pose.orientation.unwrap().yaw().unwrap()
    }

    #[test]
    fn one_pose_per_resolution_step_facing_along_the_path() {
        // 2 m east, then 1 m north, at 0.5 m cells.
        let pts = vec![vec![0.0, 0.0], vec![2.0, 0.0], vec![2.0, 1.0]];
        let stamp = Stamp { sec: 3, nanosec: 4 };
        let p = NavPath::from_points(&pts, 0.5, "map", None, stamp);
        assert_eq!(p.header.frame_id, "map");
        assert_eq!(
            p.header.stamp,
            Some(serde_json::json!({"sec": 3, "nanosec": 4}))
        );
        let xs: Vec<(f64, f64)> = p
            .poses
            .iter()
            .map(|q| (q.pose.position.x, q.pose.position.y))
            .collect();
        assert_eq!(
            xs,
            vec![
                (0.0, 0.0),
                (0.5, 0.0),
                (1.0, 0.0),
                (1.5, 0.0),
                (2.0, 0.0),
                (2.0, 0.5),
                (2.0, 1.0)
            ]
        );
        for q in &p.poses[..4] {
            assert!(yaw(q).abs() < 1e-12);
        }
        for q in &p.poses[4..] {
            assert!((yaw(q) - FRAC_PI_2).abs() < 1e-12);
        }
        assert!(p
            .poses
            .iter()
            .all(|q| q.header.as_ref().unwrap().frame_id == "map"));
    }

    #[test]
    fn the_goal_keeps_its_requested_heading_and_spacing_is_never_exceeded() {
        let pts = vec![vec![0.0, 0.0], vec![1.0, 0.3]];
        let p = NavPath::from_points(&pts, 0.25, "world", Some(-1.0), Stamp::now());
        let last = p.poses.last().unwrap();
        assert!((yaw(last) + 1.0).abs() < 1e-12);
        assert_eq!((last.pose.position.x, last.pose.position.y), (1.0, 0.3));
        for w in p.poses.windows(2) {
            let (a, b) = (&w[0].pose.position, &w[1].pose.position);
            assert!(((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt() <= 0.25 + 1e-12);
        }
        assert!(NavPath::from_points(&[], 0.25, "map", None, Stamp::now())
            .poses
            .is_empty());
    }
}
