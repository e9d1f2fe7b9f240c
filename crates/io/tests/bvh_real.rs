//! The BVH reader and writer on every real clip in the shared mocap folder.

use mps_io::bvh::{parse_bvh, read_bvh, write_bvh_string};
use std::path::Path;

#[test]
fn every_real_clip_round_trips_bvh_to_bvh() {
    let Some(files) = mps_io::shared_bvh_clips() else { return };
    for path in files {
        let clip = read_bvh(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(clip.frames() > 1, "{}", path.display());
        let text = write_bvh_string(&clip);
        let again = parse_bvh(Path::new("again.bvh"), text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(again.skeleton.joints().len(), clip.skeleton.joints().len());
        for (a, b) in clip.skeleton.joints().iter().zip(again.skeleton.joints()) {
            assert_eq!((&a.name, a.parent, &a.channels), (&b.name, b.parent, &b.channels));
        }
        assert_eq!(again.frame_time_s, clip.frame_time_s);
        let height = mps_model::units::standing_height(&clip);
        assert_eq!(clip.frames(), again.frames());
        let diff = clip.max_world_distance(&again);
        assert!(diff <= 1e-6 * height, "{}: {diff} > 1e-6 × {height}", path.display());
    }
}

#[test]
fn manifest_frame_counts_match() {
    let Some(dir) = mps_io::mocap_dir() else { return };
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.tsv")).unwrap();
    let mut checked = 0;
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split('\t').collect();
        let clip = read_bvh(&dir.join(cols[0]).join(cols[1])).unwrap();
        assert_eq!(clip.frames(), cols[7].parse::<usize>().unwrap(), "{}", cols[1]);
        assert_eq!(clip.skeleton.len(), cols[10].parse::<usize>().unwrap(), "{}", cols[1]);
        assert_eq!(clip.skeleton.channel_count(), cols[12].parse::<usize>().unwrap(), "{}", cols[1]);
        checked += 1;
    }
    assert_eq!(checked, 50);
}
