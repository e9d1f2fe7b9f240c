//! The BVH grammar: what is accepted, what is refused and with which message.

use mps_io::bvh::{parse_bvh, parse_f64, write_bvh_string};
use mps_model::rotation::Axis;
use mps_model::skeleton::Channel;
use std::path::Path;

const SMALL: &str = "HIERARCHY\r\nROOT Hips\r\n{\r\n\tOFFSET 0 0 0\r\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n\tJOINT Left Leg\r\n\t{\r\n\t\tOFFSET 1 -2 .5\r\n\t\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\r\n\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 0 -1 0\r\n\t\t}\r\n\t}\r\n\tJOINT Still\r\n\t{\r\n\t\tOFFSET 0 1 0\r\n\t}\r\n}\r\nMOTION\r\nFrames: 2\r\nFrame Time: .0083333\r\n1 2 3 0 0 90 1.5 -2 5.1e-06 0 0 0\r\n-1 2 3 0 90 0\t1 -2 0 0 0 -0\r\n";

fn parse(text: &str) -> Result<mps_model::Clip, mps_io::Error> {
    parse_bvh(Path::new("t.bvh"), text.as_bytes())
}

fn error_of(text: &str) -> String {
    parse(text).err().map(|e| e.to_string()).unwrap_or_else(|| "no error".into())
}

#[test]
fn reads_crlf_tabs_names_with_spaces_and_zero_channel_joints() {
    let clip = parse(SMALL).unwrap();
    let sk = &clip.skeleton;
    assert_eq!(sk.len(), 3);
    assert_eq!(sk.joints()[1].name, "Left Leg");
    assert_eq!(sk.joints()[2].channels, vec![]);
    assert_eq!(sk.joints()[1].channels[3], Channel::Rotation(Axis::Y));
    assert_eq!(sk.joints()[1].end_site, Some(mps_model::DVec3::new(0.0, -1.0, 0.0)));
    assert_eq!(clip.frames(), 2);
    assert_eq!(clip.frame_time_s, 0.0083333);
    // The position channels of a non-root joint replace its offset.
    assert_eq!(clip.translations(0)[1], mps_model::DVec3::new(1.5, -2.0, 5.1e-06));
    assert_eq!(clip.translations(0)[2], mps_model::DVec3::new(0.0, 1.0, 0.0));
    // Frame 0 root: Z=0 X=0 Y=90 degrees.
    let p = clip.world_points(0);
    assert!((p[1] - mps_model::DVec3::new(1.0 + 5.1e-06, 0.0, 3.0 - 1.5)).length() < 1e-9, "{:?}", p[1]);
}

#[test]
fn write_then_read_is_identity() {
    let clip = parse(SMALL).unwrap();
    let again = parse(&write_bvh_string(&clip)).unwrap();
    for f in 0..2 {
        for (a, b) in clip.world_points(f).iter().zip(again.world_points(f)) {
            assert!((*a - b).length() < 1e-6);
        }
    }
    assert_eq!(write_bvh_string(&again), write_bvh_string(&clip));
}

#[test]
fn numbers_parse_exactly() {
    for s in
        ["0", "-0", ".0083333", "5.1e-06", "-1.71443", "90.2704", "1e22", "123456789012345678", "3.", "+4.5", "1E3"]
    {
        assert_eq!(parse_f64(s.as_bytes()), s.parse::<f64>().ok(), "{s}");
    }
    for s in ["", "-", ".", "e5", "1e", "1.2.3", "abc", "0x10"] {
        assert_eq!(parse_f64(s.as_bytes()), None, "{s}");
    }
    assert!(parse_f64(b"nan").unwrap().is_nan());
}

#[test]
fn refusals_name_the_line_and_the_problem() {
    let cases: &[(&str, &str)] = &[
        ("", "t.bvh:1: empty file"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Wrotation\n}\n", "t.bvh:5: unknown channel \"Wrotation\""),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0\n", "t.bvh:5: file ends where an OFFSET number was expected"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 nan\n}\n", "t.bvh:4: an OFFSET number is not a finite number"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 2 Xrotation Xrotation\n}\n", "t.bvh:5: channel Xrotation is listed twice"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1\n2 3\n", "t.bvh:11: frame 2 has 2 numbers, but the hierarchy declares 1 channels"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1000000000\nFrame Time: 0.1\n1\n", "t.bvh:11: truncated: the header says 1000000000 frames, the file has 1"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1\n2\n", "t.bvh:11: more frame lines than the header's `Frames: 1`"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0\n1\n", "t.bvh:9: frame time must be positive"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\ninf\n", "t.bvh:10: frame 1: non-finite number \"inf\""),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1x\n", "t.bvh:10: frame 1: expected a number, found \"1x\""),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\n}\n", "t.bvh:6: unbalanced `}`"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nJOINT b\n{\nOFFSET 0 0 0\n}\nMOTION\n", "t.bvh:9: MOTION before the hierarchy is closed (1 `}` missing)"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nROOT b\n", "t.bvh:6: a second ROOT"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nJOINT a\n", "t.bvh:5: joint name \"a\" is used twice"),
        ("HIERARCHY\nMOTION\n", "t.bvh:2: the hierarchy has no ROOT"),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 9 Xrotation\n", "t.bvh:5: CHANNELS 9: a joint has at most 6 channels"),
        ("hello world", "t.bvh:1: expected HIERARCHY"),
    ];
    for (text, want) in cases {
        let got = error_of(text);
        assert!(got.contains(want), "for {text:?}\n got: {got}\nwant: {want}");
    }
    // Non-UTF-8 bytes in a name.
    let bad = b"HIERARCHY\nROOT \xff\xfe\n{\n";
    let e = parse_bvh(Path::new("t.bvh"), bad).unwrap_err().to_string();
    assert!(e.contains("t.bvh:2: joint name is not valid UTF-8"), "{e}");
}

#[test]
fn deep_hierarchies_do_not_overflow_the_stack() {
    let mut text = String::from("HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n");
    for i in 1..20_000 {
        text.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\n"));
    }
    let e = error_of(&text);
    assert!(e.contains("more than 10000 joints"), "{e}");
}
