//! Property tests: no input makes the spline-path parser panic; random point sets give a
//! toolpath through every point.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::program::ParseOptions;
use nanofeed::program::splinepath::parse;
use proptest::prelude::*;

const VALID: &str = include_str!("../programs/naca2412.txt");
const VALID_CSV: &str = "x,y,label\n10,10,a\n20,15.5,b\n30,12,c\n40,30,d\n";

/// Position tolerance, µm: the builder's arc-length reparametrisation keeps end points to
/// rounding; 1e-9 of the 100 µm scale.
const POSITION_TOL_UM: f64 = 1e-7;

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize),
    Insert(usize, char),
    Replace(usize, char),
}

fn edit() -> impl Strategy<Value = Edit> {
    let ch = prop::sample::select(vec![
        ' ', ',', '\t', '\n', '\r', '#', '@', '"', '.', '-', '+', 'e', 'x', 'y', '0', '9', 'é',
    ]);
    prop_oneof![
        any::<usize>().prop_map(Edit::Delete),
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Edit::Insert(i, c)),
        (any::<usize>(), ch).prop_map(|(i, c)| Edit::Replace(i, c)),
    ]
}

fn apply(src: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = src.chars().collect();
    for e in edits {
        let n = chars.len().max(1);
        match *e {
            Edit::Delete(i) if !chars.is_empty() => {
                chars.remove(i % n);
            }
            Edit::Insert(i, c) => chars.insert(i % (chars.len() + 1), c),
            Edit::Replace(i, c) if !chars.is_empty() => chars[i % n] = c,
            _ => {}
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: crate::util::cases(256), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let src = String::from_utf8_lossy(&bytes);
        let _ = parse("r.txt", &src, &ParseOptions::default());
        let _ = nanofeed::program::splinepath::looks_like_point_list(&src);
    }

    #[test]
    fn mutations_of_valid_programs_never_panic(
        edits in proptest::collection::vec(edit(), 1..12),
        csv in any::<bool>(),
    ) {
        let src = apply(if csv { VALID_CSV } else { VALID }, &edits);
        if let Err(e) = parse("m.txt", &src, &ParseOptions::default()) {
            prop_assert!(e.location.line >= 1 && e.location.col >= 1);
            prop_assert!(!e.message.is_empty());
        }
    }

    #[test]
    fn random_points_are_interpolated(
        raw in proptest::collection::vec((2.0f64..98.0, 2.0f64..98.0, -5.0f64..5.0), 3..25),
        param in prop::sample::select(vec!["chord", "centripetal", "uniform"]),
        ends in prop::sample::select(vec!["natural", "not-a-knot", "periodic"]),
        sep in prop::sample::select(vec![" ", ",", ", ", "\t", " ,\t"]),
        three_d in any::<bool>(),
    ) {
        let closed = ends == "periodic";
        let mut src = format!("@param {param}\n@ends {ends}\n");
        if closed {
            src.push_str("@curve closed\n");
        }
        let pts: Vec<Vector3<f64>> = raw
            .iter()
            .map(|&(x, y, z)| Vector3::new(x, y, if three_d { z } else { 0.0 }))
            .collect();
        for p in &pts {
            if three_d {
                src.push_str(&format!("{:e}{sep}{:e}{sep}{:e}  # a point\n", p.x, p.y, p.z));
            } else {
                src.push_str(&format!("{:e}{sep}{:e}\n", p.x, p.y));
            }
        }
        let parsed = parse("p.txt", &src, &ParseOptions::default()).unwrap();
        let segs = &parsed.toolpath.segments;
        let pieces = if closed { pts.len() } else { pts.len() - 1 };
        prop_assert_eq!(segs.len(), pieces);
        for (i, s) in segs.iter().enumerate() {
            assert_relative_eq!(s.curve.start(), pts[i], epsilon = POSITION_TOL_UM);
            let next = pts[(i + 1) % pts.len()];
            assert_relative_eq!(s.curve.end(), next, epsilon = POSITION_TOL_UM);
        }
        // A spline with unit speed pieces: total length at least the polygon's.
        let polygon: f64 = (0..pieces).map(|i| (pts[(i + 1) % pts.len()] - pts[i]).norm()).sum();
        prop_assert!(parsed.toolpath.arc_length() >= polygon * (1.0 - 1e-12));
    }
}
