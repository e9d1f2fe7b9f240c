//! Finding the feet by joint name, across the naming styles of motion-capture skeletons.
//!
//! docs/CLI.md#metrics: "each foot is one point (its toe joint, else its foot joint)". A joint name is
//! read as a side and a part:
//!
//! - the name is first stripped of namespaces (`mixamorig:LeftToeBase` → `LeftToeBase`,
//!   `rig|Foot_L` → `Foot_L`);
//! - **part**, case-insensitive: `toe` or `ball` (Unreal's toe joint) is a toe, `foot` a
//!   foot, `ankle` an ankle; a toe or foot joint that is a leaf marker (`end`, `nub`,
//!   `tip`, as in `LeftToe_End`) ranks last;
//! - **side**: the word `left`/`right` anywhere (`LeftFoot`, `foot_left`); a separate
//!   token `l`/`r` between `_ . - :` or spaces (`L_Foot`, `Foot_L`, `foot.L`, `l_ankle`,
//!   `Bip01 L Toe0`); a leading `L`/`R` before a capital (`LToe`); a trailing capital
//!   `L`/`R` after a lower-case letter (`FootL`).
//!
//! Each side takes its best-ranked joint: toe, then foot, then ankle, then a toe/foot end
//! marker; among equals the first in the hierarchy.

use crate::Skeleton;

/// Left or right.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The left foot.
    Left,
    /// The right foot.
    Right,
}

/// What part of the foot a joint name describes, best first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Part {
    /// A toe joint (`LeftToeBase`, `Toes_L`, `toe.L`, `ball_l`).
    Toe,
    /// A foot joint (`LeftFoot`, `Foot_L`, `L_Foot`).
    Foot,
    /// An ankle joint (`LeftAnkle`, `l_ankle`).
    Ankle,
    /// A leaf marker below a toe or foot (`LeftToe_End`).
    End,
}

/// The side and part a joint name describes, if it names a foot joint of one side.
pub fn classify(name: &str) -> Option<(Side, Part)> {
    let base = name.rsplit([':', '|']).next().unwrap_or(name);
    Some((side_of(base)?, part_of(&base.to_ascii_lowercase())?))
}

fn part_of(lower: &str) -> Option<Part> {
    let is_end = ["end", "nub", "tip"].iter().any(|m| lower.contains(m));
    if lower.contains("toe") || lower.contains("ball") {
        Some(if is_end { Part::End } else { Part::Toe })
    } else if lower.contains("foot") {
        Some(if is_end { Part::End } else { Part::Foot })
    } else if lower.contains("ankle") {
        Some(Part::Ankle)
    } else {
        None
    }
}

fn side_of(base: &str) -> Option<Side> {
    let lower = base.to_ascii_lowercase();
    let (l, r) = (lower.find("left"), lower.find("right"));
    match (l, r) {
        (Some(a), Some(b)) => return Some(if a < b { Side::Left } else { Side::Right }),
        (Some(_), None) => return Some(Side::Left),
        (None, Some(_)) => return Some(Side::Right),
        (None, None) => {}
    }
    let letter = |c: char| match c.to_ascii_lowercase() {
        'l' => Some(Side::Left),
        'r' => Some(Side::Right),
        _ => None,
    };
    let tokens = lower.split(|c: char| !c.is_ascii_alphanumeric());
    if let Some(side) = tokens.filter(|t| t.len() == 1).find_map(|t| letter(t.chars().next()?)) {
        return Some(side);
    }
    let chars: Vec<char> = base.chars().collect();
    if chars.len() >= 2 && chars[1].is_ascii_uppercase() {
        if let Some(side) = letter(chars[0]) {
            return Some(side);
        }
    }
    let n = chars.len();
    if n >= 2 && chars[n - 2].is_ascii_lowercase() && matches!(chars[n - 1], 'L' | 'R') {
        return letter(chars[n - 1]);
    }
    None
}

/// The joints chosen as the left and right foot, if found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FeetFound {
    /// The left foot's joint index.
    pub left: Option<usize>,
    /// The right foot's joint index.
    pub right: Option<usize>,
}

/// Finds each side's best foot joint by name (see the module docs).
pub fn find_feet(skeleton: &Skeleton) -> FeetFound {
    let mut best: [Option<(Part, usize)>; 2] = [None, None];
    for (i, joint) in skeleton.joints().iter().enumerate() {
        let Some((side, part)) = classify(&joint.name) else {
            continue;
        };
        let slot = &mut best[side as usize];
        if slot.is_none_or(|(p, _)| part < p) {
            *slot = Some((part, i));
        }
    }
    FeetFound { left: best[0].map(|(_, i)| i), right: best[1].map(|(_, i)| i) }
}

/// The joint named `name`: the exact name, else the only case-insensitive match.
pub fn find_joint(skeleton: &Skeleton, name: &str) -> Option<usize> {
    skeleton.find(name).or_else(|| {
        let mut hits = skeleton.joints().iter().enumerate().filter(|(_, j)| j.name.eq_ignore_ascii_case(name));
        match (hits.next(), hits.next()) {
            (Some((i, _)), None) => Some(i),
            _ => None,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DVec3, Joint};

    fn skeleton(names: &[&str]) -> Skeleton {
        let joints = names
            .iter()
            .enumerate()
            .map(|(i, n)| Joint {
                name: n.to_string(),
                parent: if i == 0 { None } else { Some(0) },
                offset: DVec3::ZERO,
                channels: vec![],
                end_site: None,
            })
            .collect();
        Skeleton::new(joints).unwrap()
    }

    fn feet(names: &[&str]) -> (Option<String>, Option<String>) {
        let f = find_feet(&skeleton(names));
        let name = |i: Option<usize>| i.map(|i| names[i].to_string());
        (name(f.left), name(f.right))
    }

    #[test]
    fn naming_styles() {
        let cases: &[(&[&str], &str, &str)] = &[
            (
                &["Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"],
                "LeftToeBase",
                "RightToeBase",
            ),
            (
                &["Hips", "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe", "RightAnkle", "RightToe", "LThumb"],
                "LeftToe",
                "RightToe",
            ),
            (
                &["joint_Root", "Hips", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L", "Foot_R", "Toes_R"],
                "Toes_L",
                "Toes_R",
            ),
            (
                &[
                    "mixamorig:Hips",
                    "mixamorig:LeftFoot",
                    "mixamorig:LeftToeBase",
                    "mixamorig:LeftToe_End",
                    "mixamorig:RightFoot",
                    "mixamorig:RightToeBase",
                    "mixamorig:RightToe_End",
                ],
                "mixamorig:LeftToeBase",
                "mixamorig:RightToeBase",
            ),
            (&["root", "shin.L", "foot.L", "toe.L", "foot.R", "toe.R"], "toe.L", "toe.R"),
            (&["Pelvis", "L_Hip", "L_Ankle", "L_Foot", "R_Ankle", "R_Foot"], "L_Foot", "R_Foot"),
            (&["pelvis", "l_knee", "l_ankle", "r_knee", "r_ankle"], "l_ankle", "r_ankle"),
            (&["Hips", "LeftAnkle", "RightAnkle"], "LeftAnkle", "RightAnkle"),
            (&["pelvis", "foot_l", "ball_l", "foot_r", "ball_r"], "ball_l", "ball_r"),
            (
                &["Bip01", "Bip01 L Foot", "Bip01 L Toe0", "Bip01 R Foot", "Bip01 R Toe0"],
                "Bip01 L Toe0",
                "Bip01 R Toe0",
            ),
            (&["Hips", "LFoot", "RFoot"], "LFoot", "RFoot"),
            (&["Hips", "FootL", "FootR", "ToeL", "ToeR"], "ToeL", "ToeR"),
            (&["Hips", "LeftToe_End", "RightFoot"], "LeftToe_End", "RightFoot"),
        ];
        for (names, left, right) in cases {
            let want = (Some(left.to_string()), Some(right.to_string()));
            assert_eq!(feet(names), want, "{names:?}");
        }
    }

    #[test]
    fn non_feet_are_not_feet() {
        for name in ["LowerLeg_L", "LeftHand", "RightForeArm", "Spine", "Hips", "LHipJoint"] {
            assert_eq!(classify(name), None, "{name}");
        }
        assert_eq!(classify("toe"), None, "a toe of no side");
        assert_eq!(classify("Toes_L"), Some((Side::Left, Part::Toe)));
        assert_eq!(feet(&["a", "b", "c"]), (None, None));
    }

    #[test]
    fn override_names_match_exactly_or_uniquely_ignoring_case() {
        let s = skeleton(&["Hips", "LeftFoot", "leftfoot2", "RIGHTFOOT"]);
        assert_eq!(find_joint(&s, "LeftFoot"), Some(1));
        assert_eq!(find_joint(&s, "rightfoot"), Some(3));
        assert_eq!(find_joint(&s, "nope"), None);
    }
}
