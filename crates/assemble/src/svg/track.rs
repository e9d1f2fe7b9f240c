//! The body's ground track: hips, facing and feet per frame, and the footprints.

use super::*;

/// Per frame: the hips' ground position, the body's facing and the feet's world positions.
pub(super) struct Track {
    pub(super) hips: Vec<DVec2>,
    pub(super) heading_rad: Vec<f64>,
    pub(super) feet: Option<Vec<[DVec3; 2]>>,
}

impl Track {
    pub(super) fn new(motion: &Clip, feet: Option<[usize; 2]>) -> Track {
        let sk = &motion.skeleton;
        let hips_joint = sk.hips();
        let feet = feet.filter(|f| f[0] < sk.len() && f[1] < sk.len());
        let hip_joints = feet.and_then(|f| sk.hip_joints(hips_joint, f));
        let n = motion.frames();
        let (mut hips, mut yaw, mut facing) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        let mut feet_pos = feet.map(|_| Vec::with_capacity(n));
        for f in 0..n {
            let xf = motion.world_transforms(f);
            let (q, p) = xf[hips_joint];
            hips.push(DVec2::new(p.x, p.z));
            yaw.push(yaw_of(q));
            facing.push(hip_joints.and_then(|[l, r]| mps_model::body::facing_from_hips(xf[l].1, xf[r].1)));
            if let (Some(v), Some([l, r])) = (feet_pos.as_mut(), feet) {
                v.push([xf[l].1, xf[r].1]);
            }
        }
        let heading_rad = if facing.iter().all(Option::is_some) {
            facing.into_iter().flatten().collect()
        } else {
            let offset = travel_offset(&hips, &yaw, motion.fps());
            yaw.iter().map(|y| wrap_angle(y + offset)).collect()
        };
        Track { hips, heading_rad, feet: feet_pos }
    }

    pub(super) fn frames(&self) -> usize {
        self.hips.len()
    }
}

/// The angle to add to the hips' yaw to get the direction of travel: the circular mean,
/// over frames where the hips move at least 10 cm within ±0.5 s, of travel direction
/// minus yaw. 0 if the body never travels.
pub(super) fn travel_offset(hips: &[DVec2], yaw: &[f64], fps: f64) -> f64 {
    let w = ((0.5 * fps).round() as usize).max(1);
    let (mut s, mut c) = (0.0, 0.0);
    for f in 0..hips.len() {
        let d = hips[(f + w).min(hips.len() - 1)] - hips[f.saturating_sub(w)];
        if d.length() >= 0.1 {
            let a = wrap_angle(d.x.atan2(d.y) - yaw[f]);
            s += a.sin();
            c += a.cos();
        }
    }
    if s.hypot(c) > 1e-9 {
        s.atan2(c)
    } else {
        0.0
    }
}

/// A footprint: where a contact run of one foot starts.
pub(super) struct Footprint {
    pub(super) at: DVec2,
    pub(super) heading_rad: f64,
    pub(super) left: bool,
}

/// The footprints: for each foot, every frame where its contact bit is set and was not in
/// the previous frame. Without contacts they are derived from the feet's heights.
pub(super) fn footprints(track: &Track, contacts: &[u8]) -> Vec<Footprint> {
    let Some(feet) = &track.feet else {
        return Vec::new();
    };
    let derived;
    let contacts = if contacts.is_empty() {
        derived = derive_contacts(feet);
        &derived
    } else {
        contacts
    };
    let mut out = Vec::new();
    for f in 0..track.frames().min(contacts.len()) {
        for (side, bit) in [(0, 1u8), (1, 2u8)] {
            let on = contacts[f] & bit != 0;
            let before = f > 0 && contacts[f - 1] & bit != 0;
            if on && !before {
                let p = feet[f][side];
                out.push(Footprint { at: DVec2::new(p.x, p.z), heading_rad: track.heading_rad[f], left: side == 0 });
            }
        }
    }
    out
}

/// The hips' ground path and the footprints (ground position, heading from +z towards +x,
/// left foot?) as this preview places them, for the other views of a motion (the HTML page).
pub(crate) fn ground_marks(
    motion: &Clip,
    feet: Option<[usize; 2]>,
    contacts: &[u8],
) -> (Vec<DVec2>, Vec<(DVec2, f64, bool)>) {
    let track = Track::new(motion, feet);
    let prints = footprints(&track, contacts).into_iter().map(|p| (p.at, p.heading_rad, p.left)).collect();
    (track.hips, prints)
}

/// The contact rule of docs/CLI.md#metrics, per foot ([`mps_model::contact::planted`]) as contact bits.
pub(super) fn derive_contacts(feet: &[[DVec3; 2]]) -> Vec<u8> {
    mps_model::body::contact_bits(&feet.iter().map(|p| [p[0].y, p[1].y]).collect::<Vec<_>>())
}
