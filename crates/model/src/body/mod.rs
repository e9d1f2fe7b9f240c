//! Reading a body off a skeleton and its motion: which joints are the feet ([`feet`], by
//! name), which way the body faces ([`facing_from_hips`]), and each frame's foot-contact
//! bits ([`contact_bits`], the rule of [`crate::contact`]). The one definition that
//! extract stores, eval measures with and the SVG preview draws.

pub mod feet;

use crate::formats::library::{CONTACT_LEFT, CONTACT_RIGHT};
use crate::DVec3;

/// The body's heading (radians, `atan2(x, z)`: 0 faces +z) from the world positions of its
/// left and right hip joints: forward = (left − right) × up, on the ground. `None` when
/// the hips are one above the other (no lateral direction).
pub fn facing_from_hips(left: DVec3, right: DVec3) -> Option<f64> {
    let forward = (left - right).cross(DVec3::Y);
    (forward.x.hypot(forward.z) > 1e-9).then(|| forward.x.atan2(forward.z))
}

/// Per frame, the contact bits ([`CONTACT_LEFT`], [`CONTACT_RIGHT`]) of two feet given by
/// their heights in metres, y up: [`crate::contact::planted`] for each foot.
pub fn contact_bits(heights_m: &[[f64; 2]]) -> Vec<u8> {
    let [left, right] =
        [0, 1].map(|side| crate::contact::planted(&heights_m.iter().map(|h| h[side]).collect::<Vec<_>>()));
    left.iter().zip(&right).map(|(l, r)| (u8::from(*l) * CONTACT_LEFT) | (u8::from(*r) * CONTACT_RIGHT)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_body_faces_forward_of_its_hips_and_feet_low_in_two_frames_are_planted() {
        // Left hip at +x: seen from above with y up, the body faces +z.
        assert_eq!(facing_from_hips(DVec3::new(0.1, 1.0, 0.0), DVec3::new(-0.1, 1.0, 0.0)), Some(0.0));
        let h = facing_from_hips(DVec3::new(0.0, 1.0, -0.1), DVec3::new(0.0, 1.0, 0.1)).unwrap();
        assert!((h - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "left hip at −z: facing +x");
        assert_eq!(facing_from_hips(DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.5, 0.0)), None);
        // The left foot is down in frames 0–2, the right in frames 3–5 (and a one-frame dip
        // at 7 is not a contact).
        let heights: Vec<[f64; 2]> = [
            [0.0, 0.3],
            [0.0, 0.3],
            [0.0, 0.3],
            [0.3, 0.0],
            [0.3, 0.0],
            [0.3, 0.0],
            [0.3, 0.3],
            [0.3, 0.0],
            [0.3, 0.3],
        ]
        .to_vec();
        let bits = contact_bits(&heights);
        assert_eq!(bits, [1, 1, 1, 2, 2, 2, 0, 0, 0]);
    }
}
