//! The generated clips survive a trip through BVH text (mps-io's writer and reader).

use mps_walkgen::{demo_library, generate, GaitParams};

#[test]
fn bvh_round_trip_keeps_the_motion() {
    let clip = generate(&GaitParams { turn_rate_rad_per_s: 0.4, duration_s: 3.0, ..GaitParams::default() });
    let text = mps_io::bvh::write_bvh_string(&clip);
    let back =
        mps_io::bvh::parse_bvh(std::path::Path::new("walk.bvh"), text.as_bytes()).expect("the writer's output parses");
    assert_eq!(back.frames(), clip.frames());
    assert!(back.skeleton.hierarchy_difference(&clip.skeleton).is_none());
    let diff = clip.max_world_distance(&back);
    assert!(diff < 1e-3, "joints moved by {diff} m");
}

#[test]
fn demo_library_fits_in_fixtures() {
    let bytes: usize = demo_library().iter().map(|c| mps_io::bvh::write_bvh_string(c).len()).sum();
    eprintln!("demo library as BVH: {bytes} bytes");
    assert!(bytes < 2_000_000, "{bytes} bytes");
}
