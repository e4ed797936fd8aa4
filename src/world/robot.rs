//! The arm: a robot description read from data, and its forward kinematics.
//!
//! The description (a standard Denavit–Hartenberg chain with fixed and active
//! joints, limits and a home posture) lives under `assets/robot/`, not in code.
//! Forward kinematics is plain nalgebra: the world uses it to place the hand
//! collider, the logger to draw the links. The agent never sees it.

use nalgebra::{Matrix3, Matrix4, Vector3};
use serde::{Deserialize, Serialize};

/// The description shipped with grail: the iCub's right arm, iKin v2.
pub const ICUB_RIGHT_ARM: &str = include_str!("../../assets/robot/icub_right_arm.toml");

/// Number of joints the agent moves (shoulder pitch, roll, yaw, elbow).
pub const ACTIVE_JOINTS: usize = 4;

/// One joint configuration of the active joints, radians.
pub type Joints = [f64; ACTIVE_JOINTS];

/// One link of the chain as written in the description file (metres, degrees).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    pub name: String,
    pub a: f64,
    pub d: f64,
    pub alpha: f64,
    pub offset: f64,
    /// Joint limits in degrees: present on active joints.
    #[serde(default)]
    pub limits: Option<[f64; 2]>,
    /// Angle in degrees at which a passive joint is held.
    #[serde(default)]
    pub fixed: Option<f64>,
}

/// A robot description file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub name: String,
    /// Fixed base rotation, rows.
    pub base: [[f64; 3]; 3],
    /// Home posture of the active joints, degrees.
    pub home: [f64; ACTIVE_JOINTS],
    #[serde(rename = "link")]
    pub links: Vec<LinkSpec>,
}

/// A kinematic chain ready to evaluate: angles in radians.
#[derive(Debug, Clone)]
pub struct Arm {
    pub name: String,
    base: Matrix4<f64>,
    links: Vec<Link>,
    /// Index into `links` of each active joint.
    active: [usize; ACTIVE_JOINTS],
    pub joint_names: [String; ACTIVE_JOINTS],
    pub lower: Joints,
    pub upper: Joints,
    pub home: Joints,
}

#[derive(Debug, Clone)]
struct Link {
    a: f64,
    d: f64,
    cos_alpha: f64,
    sin_alpha: f64,
    offset: f64,
    /// Angle of a passive joint (radians); active joints take theirs from `q`.
    fixed: f64,
}

impl Link {
    /// Rz(theta) · Tz(d) · Tx(a) · Rx(alpha), theta already including the offset.
    fn transform(&self, theta: f64) -> Matrix4<f64> {
        let (s, c) = theta.sin_cos();
        let (sa, ca) = (self.sin_alpha, self.cos_alpha);
        Matrix4::new(
            c,
            -s * ca,
            s * sa,
            self.a * c,
            s,
            c * ca,
            -c * sa,
            self.a * s,
            0.0,
            sa,
            ca,
            self.d,
            0.0,
            0.0,
            0.0,
            1.0,
        )
    }
}

/// Why a robot description was refused.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("robot description: {0}")]
    Parse(String),
    #[error(
        "robot description: expected {ACTIVE_JOINTS} active joints (links with `limits`), found {0}"
    )]
    ActiveCount(usize),
    #[error("robot description: link `{0}` needs exactly one of `limits` or `fixed`")]
    LinkKind(String),
    #[error("robot description: link `{name}`: limits [{lo}, {hi}] are empty")]
    Limits { name: String, lo: f64, hi: f64 },
    #[error("robot description: home posture of `{name}` ({value}°) is outside its limits")]
    Home { name: String, value: f64 },
}

impl RobotSpec {
    pub fn parse(text: &str) -> Result<Self, RobotError> {
        toml::from_str(text).map_err(|e| RobotError::Parse(e.message().to_string()))
    }
}

impl Arm {
    /// The arm grail ships with.
    pub fn icub() -> Self {
        let spec = RobotSpec::parse(ICUB_RIGHT_ARM).expect("shipped robot description parses");
        Arm::from_spec(&spec).expect("shipped robot description is valid")
    }

    pub fn from_spec(spec: &RobotSpec) -> Result<Self, RobotError> {
        let mut links = Vec::with_capacity(spec.links.len());
        let mut active = Vec::new();
        let mut names = Vec::new();
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        for (i, l) in spec.links.iter().enumerate() {
            let fixed = match (l.limits, l.fixed) {
                (Some([lo, hi]), None) => {
                    if lo >= hi || lo.is_nan() || hi.is_nan() {
                        return Err(RobotError::Limits {
                            name: l.name.clone(),
                            lo,
                            hi,
                        });
                    }
                    active.push(i);
                    names.push(l.name.clone());
                    lower.push(lo.to_radians());
                    upper.push(hi.to_radians());
                    0.0
                }
                (None, Some(angle)) => angle.to_radians(),
                _ => return Err(RobotError::LinkKind(l.name.clone())),
            };
            let alpha = l.alpha.to_radians();
            links.push(Link {
                a: l.a,
                d: l.d,
                cos_alpha: alpha.cos(),
                sin_alpha: alpha.sin(),
                offset: l.offset.to_radians(),
                fixed,
            });
        }
        if active.len() != ACTIVE_JOINTS {
            return Err(RobotError::ActiveCount(active.len()));
        }
        let mut home = [0.0; ACTIVE_JOINTS];
        for j in 0..ACTIVE_JOINTS {
            let h = spec.home[j].to_radians();
            if h < lower[j] || h > upper[j] {
                return Err(RobotError::Home {
                    name: names[j].clone(),
                    value: spec.home[j],
                });
            }
            home[j] = h;
        }
        let b = spec.base;
        let rot = Matrix3::new(
            b[0][0], b[0][1], b[0][2], b[1][0], b[1][1], b[1][2], b[2][0], b[2][1], b[2][2],
        );
        let mut base = Matrix4::identity();
        base.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
        Ok(Arm {
            name: spec.name.clone(),
            base,
            links,
            active: [active[0], active[1], active[2], active[3]],
            joint_names: [
                names[0].clone(),
                names[1].clone(),
                names[2].clone(),
                names[3].clone(),
            ],
            lower: [lower[0], lower[1], lower[2], lower[3]],
            upper: [upper[0], upper[1], upper[2], upper[3]],
            home,
        })
    }

    /// Clamp a configuration to the joint limits.
    pub fn clamp(&self, q: &mut Joints) {
        for j in 0..ACTIVE_JOINTS {
            q[j] = q[j].clamp(self.lower[j], self.upper[j]);
        }
    }

    /// Map a configuration to [0, 1] per joint over the limits (the expert's input).
    pub fn normalise(&self, q: &Joints) -> Joints {
        let mut out = [0.0; ACTIVE_JOINTS];
        for j in 0..ACTIVE_JOINTS {
            out[j] = (q[j] - self.lower[j]) / (self.upper[j] - self.lower[j]);
        }
        out
    }

    fn angles(&self, q: &Joints) -> impl Iterator<Item = (&Link, f64)> {
        let mut next_active = 0;
        self.links.iter().enumerate().map(move |(i, l)| {
            let theta = if next_active < ACTIVE_JOINTS && self.active[next_active] == i {
                next_active += 1;
                q[next_active - 1]
            } else {
                l.fixed
            };
            (l, theta + l.offset)
        })
    }

    /// Position of the hand (end of the last link) in the root frame.
    pub fn hand(&self, q: &Joints) -> Vector3<f64> {
        let mut t = self.base;
        for (link, theta) in self.angles(q) {
            t *= link.transform(theta);
        }
        Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
    }

    /// Origins of every frame along the chain, base first, hand last
    /// (for drawing links and joints).
    pub fn frames(&self, q: &Joints) -> Vec<Vector3<f64>> {
        let mut t = self.base;
        let mut out = Vec::with_capacity(self.links.len() + 1);
        out.push(Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]));
        for (link, theta) in self.angles(q) {
            t *= link.transform(theta);
            out.push(Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]));
        }
        out
    }

    /// The shoulder: where the first active link ends (about (−0.011, 0.110, 0.175);
    /// docs/design.md, "The world").
    pub fn shoulder(&self) -> Vector3<f64> {
        self.frames(&self.home)[self.active[0] + 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(q: [f64; 4]) -> Joints {
        q.map(f64::to_radians)
    }

    /// Standard DH by hand for one link, written out independently of `Link::transform`.
    fn dh(a: f64, d: f64, alpha_deg: f64, theta_deg: f64) -> Matrix4<f64> {
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), theta_deg.to_radians())
            .to_homogeneous();
        let tz = Matrix4::new_translation(&Vector3::new(0.0, 0.0, d));
        let tx = Matrix4::new_translation(&Vector3::new(a, 0.0, 0.0));
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), alpha_deg.to_radians())
            .to_homogeneous();
        rz * tz * tx * rx
    }

    #[test]
    fn home_hand_matches_the_reference_pose() {
        let arm = Arm::icub();
        let p = arm.hand(&arm.home);
        // docs/design.md, "The world": hand at about (-0.196, 0.181, -0.117) at home.
        assert!(
            (p - Vector3::new(-0.196, 0.181, -0.117)).norm() < 2e-3,
            "hand at {p}"
        );
        let s = arm.shoulder();
        assert!(
            (s - Vector3::new(-0.011, 0.110, 0.175)).norm() < 5e-3,
            "shoulder at {s}"
        );
        assert!(((p - s).norm() - 0.35).abs() < 0.01);
    }

    #[test]
    fn chain_matches_hand_composed_dh_at_several_poses() {
        let arm = Arm::icub();
        let table = [
            (0.032, 0.0, 90.0, 0.0, None),
            (0.0, -0.0055, 90.0, -90.0, None),
            (-0.0233647, -0.1433, 90.0, -105.0, None),
            (0.0, -0.10774, 90.0, -90.0, Some(0)),
            (0.0, 0.0, -90.0, -90.0, Some(1)),
            (-0.015, -0.15228, -90.0, -105.0, Some(2)),
            (0.015, 0.0, 90.0, 0.0, Some(3)),
            (0.0, -0.1413, 90.0, -90.0, None),
            (0.0, 0.0, 90.0, 90.0, None),
            (0.0625, 0.02598, 0.0, 180.0, None),
        ];
        for q in [
            [0.0, 0.0, 0.0, 5.5],
            [-10.0, 20.0, 0.0, 30.0],
            [-60.0, 90.0, 45.0, 90.0],
        ] {
            let mut t = Matrix4::identity();
            t.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0));
            for &(a, d, alpha, offset, j) in &table {
                let theta = offset + j.map_or(0.0, |j: usize| q[j]);
                t *= dh(a, d, alpha, theta);
            }
            let want = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
            let got = arm.hand(&deg(q));
            assert!((want - got).norm() < 1e-12, "q={q:?}: {got} vs {want}");
        }
    }

    #[test]
    fn zero_pose_by_hand() {
        // With every angle at zero the chain is a fixed sequence of axis swaps;
        // this pins a number computed on paper from the table, not from the code.
        let arm = Arm::icub();
        let frames = arm.frames(&[0.0; 4]);
        assert_eq!(frames.len(), 11);
        // The first link only translates by a = 0.032 along the rotated x, which H0
        // maps to root z: the first frame origin is (0, 0, 0.032).
        assert!(
            (frames[1] - Vector3::new(0.0, 0.0, 0.032)).norm() < 1e-12,
            "{}",
            frames[1]
        );
    }

    #[test]
    fn refuses_bad_descriptions() {
        let mut spec = RobotSpec::parse(ICUB_RIGHT_ARM).unwrap();
        spec.links[3].fixed = Some(0.0);
        assert!(matches!(
            Arm::from_spec(&spec),
            Err(RobotError::LinkKind(_))
        ));
        let mut spec = RobotSpec::parse(ICUB_RIGHT_ARM).unwrap();
        spec.home[3] = 200.0;
        assert!(matches!(
            Arm::from_spec(&spec),
            Err(RobotError::Home { .. })
        ));
        assert!(RobotSpec::parse("name = 3").is_err());
    }

    #[test]
    fn normalise_spans_the_limits() {
        let arm = Arm::icub();
        assert_eq!(arm.normalise(&arm.lower), [0.0; 4]);
        let n = arm.normalise(&arm.upper);
        assert!(n.iter().all(|v| (v - 1.0).abs() < 1e-12));
    }
}
