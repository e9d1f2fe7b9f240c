use super::*;
use mps_model::{DQuat, Joint, Skeleton};
use std::f64::consts::TAU;

const RADIUS_M: f64 = 3.0;
const FRAMES: usize = 120;

/// Hips with two legs (hip → foot, toe end site pointing forward) and a chest with a
/// head.
fn skeleton() -> Skeleton {
    let j = Joint::rotating_zxy;
    let toe = Some(DVec3::new(0.0, 0.0, 0.15));
    Skeleton::new(vec![
        j("hips", None, DVec3::new(0.0, 0.9, 0.0), None),
        j("hip_l", Some(0), DVec3::new(0.1, 0.0, 0.0), None),
        j("foot_l", Some(1), DVec3::new(0.0, -0.9, 0.0), toe),
        j("hip_r", Some(0), DVec3::new(-0.1, 0.0, 0.0), None),
        j("foot_r", Some(3), DVec3::new(0.0, -0.9, 0.0), toe),
        j("chest", Some(0), DVec3::new(0.0, 0.5, 0.0), None),
        j("head", Some(5), DVec3::new(0.0, 0.15, 0.0), Some(DVec3::new(0.0, 0.2, 0.0))),
    ])
    .unwrap()
}

/// One turn of the default `circle:radius=3` (centre (3, 0), starting at the origin
/// heading +z), facing along it, feet lifting 10 cm in turn, one stride a second.
fn circle_walk(frames: usize) -> Clip {
    let sk = skeleton();
    let (mut t, mut r) = (Vec::new(), Vec::new());
    for f in 0..frames {
        let theta = TAU * f as f64 / (frames.max(2) - 1) as f64;
        let phase = (TAU * f as f64 / 30.0).sin();
        let (lift_l, lift_r) = (0.1 * phase.max(0.0), 0.1 * (-phase).max(0.0));
        for (i, j) in sk.joints().iter().enumerate() {
            t.push(match i {
                0 => DVec3::new(RADIUS_M - RADIUS_M * theta.cos(), 0.9, RADIUS_M * theta.sin()),
                2 => j.offset + DVec3::Y * lift_l,
                4 => j.offset + DVec3::Y * lift_r,
                _ => j.offset,
            });
            r.push(if i == 0 { DQuat::from_rotation_y(theta) } else { DQuat::IDENTITY });
        }
    }
    Clip::new("circle walk", sk, 1.0 / 30.0, t, r).unwrap()
}

fn segments() -> Vec<SvgSegment> {
    let names = ["walk_normal", "walk_feminine", "walk_normal", "a&b <c> \"d\""];
    let clips = [0, 1, 0, 12];
    (0..4)
        .map(|k| SvgSegment {
            start_frame: k * 30,
            end_frame: (k + 1) * 30,
            clip: clips[k],
            clip_name: names[k].to_string(),
        })
        .collect()
}

fn render(motion: &Clip, route: Option<&Route>, contacts: &[u8], segments: &[SvgSegment]) -> String {
    let feet = [motion.skeleton.find("foot_l"), motion.skeleton.find("foot_r")];
    let feet = feet[0].zip(feet[1]).map(|(l, r)| [l, r]);
    render_svg(&SvgInput { motion, route, feet, contacts, segments, title: "test & <title>" })
}

/// Parses the SVG as XML (roxmltree: tags closed in order, attributes quoted, entities
/// valid, one root) and returns the element names in document order.
fn check_xml(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not well-formed XML: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants().filter(|n| n.is_element()).map(|n| n.tag_name().name().to_string()).collect()
}

/// Runs `xmllint --noout` on the SVG when xmllint is installed.
fn xmllint(svg: &str, tag: &str) {
    let path = std::env::temp_dir().join(format!("mps-svg-test-{}-{tag}.svg", std::process::id()));
    std::fs::write(&path, svg).unwrap();
    if let Ok(out) = std::process::Command::new("xmllint").arg("--noout").arg(&path).output() {
        assert!(out.status.success(), "xmllint: {}", String::from_utf8_lossy(&out.stderr));
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn circle_walk_draws_every_part() {
    let motion = circle_walk(FRAMES);
    let route = Route::parse("circle:radius=3").unwrap();
    let segs = segments();
    let svg = render(&motion, Some(&route), &[], &segs);
    assert!(svg.starts_with("<svg"));
    assert!(svg.trim_end().ends_with("</svg>"));
    let names = check_xml(&svg);
    xmllint(&svg, "circle");
    assert!(names.contains(&"polyline".to_string()) && names.contains(&"ellipse".to_string()));
    // One polyline per segment, in order, in its clip's colour (clip 12 cycles to 2).
    let seg_lines: Vec<&str> = svg.lines().filter(|l| l.contains(r#"class="seg""#)).collect();
    assert_eq!(seg_lines.len(), 4);
    for (line, colour) in seg_lines.iter().zip(["#1f77b4", "#ff7f0e", "#1f77b4", "#2ca02c"]) {
        assert!(line.contains(&format!(r#"stroke="{colour}""#)), "{line}");
    }
    // Four strides: footprints of both feet from the derived contacts.
    let (left, right) = (svg.matches(r#"class="foot-l""#).count(), svg.matches(r#"class="foot-r""#).count());
    assert!((3..=5).contains(&left) && (3..=5).contains(&right), "{left} left, {right} right");
    // Junctions, the route, its markers, the legend with escaped names, the title.
    assert_eq!(svg.matches(r#"class="junctions""#).count(), 1);
    assert_eq!(svg.matches(r#"class="route""#).count(), 1);
    assert!(svg.contains("a&amp;b &lt;c&gt; &quot;d&quot; ×1"));
    assert!(svg.contains("walk_normal ×2"));
    assert!(svg.contains("test &amp; &lt;title&gt;") && svg.contains("120 frames · 4 s at 30 fps"));
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
    // Side view: about 13 figures, each labelled with its frame.
    let figures = svg.matches(r#"class="figure""#).count();
    assert!((12..=40).contains(&figures), "{figures} figure paths");
    assert!(svg.contains(">108</text>"));
    assert!(svg.len() < 60_000, "{} bytes", svg.len());
    assert_eq!(svg, render(&motion, Some(&route), &[], &segs), "not deterministic");
}

#[test]
fn given_contacts_place_one_footprint_per_run() {
    let motion = circle_walk(FRAMES);
    // Left planted in frames 0–9 and 40–49, right in 20–29; both at 100–119.
    let contacts: Vec<u8> = (0..FRAMES)
        .map(|f| match f {
            0..=9 | 40..=49 => 1,
            20..=29 => 2,
            100.. => 3,
            _ => 0,
        })
        .collect();
    let svg = render(&motion, None, &contacts, &segments());
    assert_eq!(svg.matches(r#"class="foot-l""#).count(), 3);
    assert_eq!(svg.matches(r#"class="foot-r""#).count(), 2);
    check_xml(&svg);
}

#[test]
fn degenerate_inputs_render() {
    let one = circle_walk(1);
    let sk = skeleton();
    let still = Clip::new(
        "still",
        sk.clone(),
        0.1,
        sk.joints().iter().map(|j| j.offset).cycle().take(sk.len() * 5).collect(),
        vec![DQuat::IDENTITY; sk.len() * 5],
    )
    .unwrap();
    let empty = Clip::new("empty", sk, 0.1, vec![], vec![]).unwrap();
    let bad_segments = [SvgSegment { start_frame: 3, end_frame: 1_000, clip: usize::MAX, clip_name: String::new() }];
    for (tag, motion) in [("one", &one), ("still", &still), ("empty", &empty)] {
        for segs in [&[][..], &bad_segments[..]] {
            for feet in [None, Some([2, 4]), Some([99, 4])] {
                let input = SvgInput { motion, route: None, feet, contacts: &[1], segments: segs, title: "" };
                let svg = render_svg(&input);
                check_xml(&svg);
                assert!(!svg.contains("NaN") && !svg.contains("inf"), "{tag}");
            }
        }
    }
    let svg = render(&still, None, &[], &[]);
    xmllint(&svg, "still");
    assert!(svg.contains(r#"class="root""#) && svg.contains("root path (hips on the ground)"));
}

#[test]
fn top_view_is_seen_from_above() {
    // The default circle turns left (towards +x from +z): counter-clockwise from
    // above, so its quarter point (3, 3) is left of its start on the page.
    let route = Route::parse("circle:radius=3").unwrap();
    let track = Track::new(&circle_walk(10), None);
    let view = TopView::fit(Some(&route), &track, &[]);
    let (start, quarter) = (view.page(route.start()), view.page(route.point_at(route.length_m() / 4.0)));
    assert!(quarter.0 < start.0 && quarter.1 < start.1, "{start:?} {quarter:?}");
    // 1:1 aspect and the whole route inside the plot.
    assert!((view.w / (view.x1 - view.x0) - view.h / (view.z1 - view.z0)).abs() < 1e-9);
    for p in route.polyline() {
        let (x, y) = view.page(*p);
        assert!(x > view.ox && x < view.ox + view.w && y > view.oy && y < view.oy + view.h);
    }
}

#[test]
fn figures_face_forward_and_left_prints_lie_left() {
    let motion = circle_walk(FRAMES);
    let feet = Some([2, 4]);
    let track = Track::new(&motion, feet);
    for f in (0..FRAMES).step_by(7) {
        // The toes (end sites 0 and 1) point forward of the feet in the facing frame.
        let fig = Figure::new(&motion, &track, f, head_end_site(&motion, &[f]));
        let toes: Vec<_> = fig.bones.iter().filter(|b| (b.1[0] - b.0[0] - 0.15).abs() < 1e-9).collect();
        assert_eq!(toes.len(), 2, "frame {f}");
        // The left leg is away from the viewer, the right towards.
        assert!(toes.iter().any(|b| b.2 < -0.05) && toes.iter().any(|b| b.2 > 0.05));
        assert!(fig.head.is_some());
        let expected = TAU * f as f64 / (FRAMES - 1) as f64;
        assert!(wrap_angle(track.heading_rad[f] - expected).abs() < 1e-9, "frame {f}");
    }
    // On a left turn the left foot is inside the circle (nearer its centre (3, 0)).
    let prints = footprints(&track, &[]);
    let centre = DVec2::new(RADIUS_M, 0.0);
    for p in &prints {
        let d = p.at.distance(centre);
        assert!(if p.left { d < RADIUS_M } else { d > RADIUS_M }, "{d}");
    }
}

#[test]
fn helpers() {
    let cases = [(0.0, "0"), (-0.001, "0"), (2.5, "2.5"), (3.0, "3"), (-1.234, "-1.23"), (f64::NAN, "0")];
    for (v, text) in cases {
        assert_eq!(Num(v).to_string(), text);
    }
    let pts = thin([(0.0, 0.0), (0.5, 0.0), (2.0, 0.0), (2.3, 0.0), (2.6, 0.0)].into_iter());
    assert_eq!(pts, vec![(0.0, 0.0), (2.6, 0.0)]);
    assert_eq!(thin([(1.0, 1.0)].into_iter()), vec![(1.0, 1.0)]);
    assert_eq!(escape("a&b<c>\"d'"), "a&amp;b&lt;c&gt;&quot;d&apos;");
    assert_eq!(truncate("abcdef", 4), "abc…");
    // Left low in frames 0–1 (a pair), right low in 0 and 2 (never two in a row).
    let feet = [[DVec3::ZERO, DVec3::ZERO], [DVec3::ZERO, DVec3::Y], [DVec3::Y * 0.5, DVec3::ZERO]];
    assert_eq!(derive_contacts(&feet), vec![1, 1, 0]);
}
