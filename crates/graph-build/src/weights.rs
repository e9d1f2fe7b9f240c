//! The joints the pose term compares, and their weights ω_j (paper §3.2).
//!
//! The pose of a frame, for comparison, is the hips' *tilt* (its world rotation with the
//! body's heading taken out, so that two frames facing different ways compare alike) and
//! the local rotation of every joint below the hips. Joints above the hips (Bandai's
//! static `joint_Root`) carry no pose. The weights are normalised to sum to 1, so that
//! the pose distance d_p is a weighted mean squared angle in radians².

use crate::config::JointWeights;
use crate::GraphError;
use mps_model::Skeleton;

/// One compared rotation of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseJoint {
    /// The hips' world rotation with the heading removed.
    Tilt,
    /// The local rotation of this joint.
    Local(usize),
}

/// The compared joints with their normalised weights (zero weights left out), heaviest
/// first (ties in skeleton order), so that a running sum over them grows fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseWeights {
    /// Joints and weights ω_j, Σ ω_j = 1.
    pub joints: Vec<(PoseJoint, f64)>,
}

/// The joints below `hips`, in skeleton order.
fn below_hips(sk: &Skeleton, hips: usize) -> Vec<usize> {
    (0..sk.len()).filter(|&j| j != hips && sk.is_in_subtree(j, hips)).collect()
}

/// Total bone length of the subtree under joint `j`: the offsets of all its descendants
/// and every end site in it, `j`'s own included.
fn subtree_length(sk: &Skeleton, j: usize) -> f64 {
    sk.joints()
        .iter()
        .enumerate()
        .filter(|(k, _)| sk.is_in_subtree(*k, j))
        .map(|(k, joint)| {
            let bone = if k == j { 0.0 } else { joint.offset.length() };
            bone + joint.end_site.map_or(0.0, |e| e.length())
        })
        .sum()
}

impl PoseWeights {
    /// The weights of `scheme` on this skeleton.
    pub fn new(sk: &Skeleton, hips: usize, scheme: &JointWeights) -> Result<PoseWeights, GraphError> {
        let mut all = vec![PoseJoint::Tilt];
        all.extend(below_hips(sk, hips).into_iter().map(PoseJoint::Local));
        let raw: Vec<f64> = match scheme {
            JointWeights::Uniform => vec![1.0; all.len()],
            JointWeights::Length => all
                .iter()
                .map(|p| match p {
                    PoseJoint::Tilt => subtree_length(sk, hips),
                    PoseJoint::Local(j) => subtree_length(sk, *j),
                })
                .collect(),
            JointWeights::List(list) => listed(sk, hips, &all, list)?,
        };
        let total: f64 = raw.iter().sum();
        if !(total.is_finite() && total > 0.0) {
            return Err(GraphError::Library(
                "every joint weight is zero: name at least one joint below the hips with --joint-weights".into(),
            ));
        }
        let mut joints: Vec<(PoseJoint, f64)> =
            all.into_iter().zip(raw).filter(|(_, w)| *w > 0.0).map(|(p, w)| (p, w / total)).collect();
        joints.sort_by(|a, b| b.1.total_cmp(&a.1));
        Ok(PoseWeights { joints })
    }
}

/// Weights from a `NAME=W` list; unknown names and joints that carry no pose are errors.
fn listed(sk: &Skeleton, hips: usize, all: &[PoseJoint], list: &[(String, f64)]) -> Result<Vec<f64>, GraphError> {
    let mut raw = vec![0.0; all.len()];
    for (name, w) in list {
        let Some(j) = sk.find(name) else {
            return Err(GraphError::Library(format!("--joint-weights names {name:?}, which the skeleton lacks")));
        };
        let want = if j == hips { PoseJoint::Tilt } else { PoseJoint::Local(j) };
        let Some(slot) = all.iter().position(|p| *p == want) else {
            return Err(GraphError::Library(format!(
                "--joint-weights names {name:?}, which is not the hips or below them and carries no pose"
            )));
        };
        raw[slot] = *w;
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mps_model::rotation::Axis;
    use mps_model::{Channel, DVec3, Joint};

    /// root → hips → (thigh → shin [end 0.1]) and (spine [end 0.5]).
    fn skeleton() -> Skeleton {
        let j = |name: &str, parent, y: f64, end: Option<f64>| Joint {
            name: name.into(),
            parent,
            offset: DVec3::new(0.0, y, 0.0),
            channels: vec![Channel::Rotation(Axis::X)],
            end_site: end.map(|e| DVec3::new(0.0, e, 0.0)),
        };
        Skeleton::new(vec![
            j("root", None, 0.0, None),
            j("hips", Some(0), 1.0, None),
            j("thigh", Some(1), -0.4, None),
            j("shin", Some(2), -0.4, Some(-0.1)),
            j("spine", Some(1), 0.2, Some(0.5)),
        ])
        .unwrap()
    }

    #[test]
    fn length_weights_follow_the_subtree() {
        let w = PoseWeights::new(&skeleton(), 1, &JointWeights::Length).unwrap();
        let get = |p: PoseJoint| w.joints.iter().find(|(q, _)| *q == p).map(|(_, w)| *w).unwrap();
        // tilt 0.4+0.4+0.1+0.2+0.5 = 1.6, thigh 0.5, shin 0.1, spine 0.5; total 2.7.
        assert!((get(PoseJoint::Tilt) - 1.6 / 2.7).abs() < 1e-12);
        assert!((get(PoseJoint::Local(2)) - 0.5 / 2.7).abs() < 1e-12);
        assert!((get(PoseJoint::Local(3)) - 0.1 / 2.7).abs() < 1e-12);
        assert!(w.joints.iter().all(|(p, _)| *p != PoseJoint::Local(0) && *p != PoseJoint::Local(1)));
    }

    #[test]
    fn lists_name_joints_and_refuse_strangers() {
        let sk = skeleton();
        let w = PoseWeights::new(&sk, 1, &JointWeights::parse("hips=1,shin=3").unwrap()).unwrap();
        assert_eq!(w.joints, vec![(PoseJoint::Local(3), 0.75), (PoseJoint::Tilt, 0.25)]);
        let err = |s: &str| PoseWeights::new(&sk, 1, &JointWeights::parse(s).unwrap()).unwrap_err().to_string();
        assert!(err("knee=1").contains("lacks"));
        assert!(err("root=1").contains("carries no pose"));
        assert!(err("shin=0").contains("every joint weight is zero"));
        let u = PoseWeights::new(&sk, 1, &JointWeights::Uniform).unwrap();
        assert_eq!(u.joints.len(), 4);
    }
}
