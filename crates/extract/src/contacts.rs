//! Feet, hips and foot contacts of the library's skeleton.

use mps_model::{Clip, Skeleton};

/// The left and right foot contact points (toe joints, else foot joints): the names given,
/// or found by name.
pub fn find_feet(sk: &Skeleton, names: Option<&(String, String)>) -> Result<Option<[usize; 2]>, String> {
    match names {
        Some((l, r)) => {
            let find = |n: &str| sk.find(n).ok_or_else(|| format!("no joint named {n:?} (given with --feet)"));
            Ok(Some([find(l)?, find(r)?]))
        }
        None => {
            let found = mps_model::body::feet::find_feet(sk);
            Ok(found.left.zip(found.right).map(|(l, r)| [l, r]))
        }
    }
}

/// Per frame, the contact bits of both feet of a canonical (metres, y up) clip.
pub fn contact_flags(clip: &Clip, feet: [usize; 2]) -> Vec<u8> {
    let heights: Vec<[f64; 2]> = (0..clip.frames())
        .map(|f| {
            let xf = clip.world_transforms(f);
            [xf[feet[0]].1.y, xf[feet[1]].1.y]
        })
        .collect();
    mps_model::body::contact_bits(&heights)
}
