//! SVG figures: valid XML, one polyline per series, labels, thinning.

use hydrac_runtime::figures::{
    ErrorPanel, ErrorScale, MAX_POINTS, PALETTE, PC_COLOR, PressurePanel, Series, pressures_svg,
    thin, tracking_error_svg,
};

fn hex(c: plotters::style::RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Data polylines (stroked in a series colour, not the black axes), as lists
/// of points.
fn series(doc: &roxmltree::Document) -> Vec<(String, Vec<(f64, f64)>)> {
    let colours: Vec<String> = PALETTE.iter().copied().chain([PC_COLOR]).map(hex).collect();
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| {
            let stroke = n.attribute("stroke")?.to_string();
            colours.contains(&stroke).then(|| {
                let pts = n
                    .attribute("points")
                    .unwrap()
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect();
                (stroke, pts)
            })
        })
        .collect()
}

fn texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect()
}

fn signals() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..6001).map(|i| i as f64 / 300.0).collect();
    let a = t.iter().map(|t| 0.002 * (1.5 * t).sin()).collect();
    let b = t.iter().map(|t| 0.0005 * (0.7 * t).cos()).collect();
    (t, a, b)
}

#[test]
fn tracking_error_figure_has_one_line_per_trace_and_labels() {
    let (t, a, b) = signals();
    let panels = [
        ErrorPanel {
            joint: "swing",
            prismatic: false,
            traces: vec![
                Series {
                    label: "C1",
                    time: &t,
                    values: &a,
                },
                Series {
                    label: "C2",
                    time: &t,
                    values: &b,
                },
            ],
        },
        ErrorPanel {
            joint: "boom",
            prismatic: false,
            traces: vec![Series {
                label: "pid <k=2> & ff",
                time: &t,
                values: &b,
            }],
        },
        ErrorPanel {
            joint: "slide",
            prismatic: true,
            traces: vec![Series {
                label: "",
                time: &t,
                values: &a,
            }],
        },
    ];
    let svg =
        tracking_error_svg("rig4 set1 <tracking> & error", &panels, ErrorScale::Milli).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("valid XML");
    assert!(doc.root_element().has_tag_name("svg"));
    let lines = series(&doc);
    assert_eq!(lines.len(), 4, "one polyline per trace");
    assert_eq!(
        lines.iter().map(|l| l.0.as_str()).collect::<Vec<_>>(),
        [
            hex(PALETTE[0]),
            hex(PALETTE[1]),
            hex(PALETTE[0]),
            hex(PALETTE[0])
        ]
    );
    assert!(
        lines
            .iter()
            .all(|l| l.1.len() > 100 && l.1.len() <= MAX_POINTS)
    );
    let texts = texts(&doc);
    for want in [
        "rig4 set1 <tracking> & error",
        "e swing [mrad]",
        "e boom [mrad]",
        "e slide [mm]",
        "C1",
        "C2",
        "pid <k=2> & ff",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "no text `{want}` in {texts:?}"
        );
    }
    assert_eq!(
        texts.iter().filter(|t| *t == "time [s]").count(),
        1,
        "time axis label on the bottom panel only"
    );
    // Same input, same bytes.
    assert_eq!(
        svg,
        tracking_error_svg("rig4 set1 <tracking> & error", &panels, ErrorScale::Milli).unwrap()
    );
    // In rad the tick labels change, the geometry does not.
    let rad = tracking_error_svg("x", &panels, ErrorScale::Base).unwrap();
    let rad_doc = roxmltree::Document::parse(&rad).unwrap();
    assert!(texts_contain(&rad_doc, "e swing [rad]"));
    assert_eq!(series(&rad_doc), lines);
}

fn texts_contain(doc: &roxmltree::Document, s: &str) -> bool {
    texts(doc).iter().any(|t| t == s)
}

#[test]
fn pressure_figure_draws_head_rod_and_a_flat_p_c_line() {
    let t: Vec<f64> = (0..3000).map(|i| i as f64 / 300.0).collect();
    let head: Vec<f64> = t.iter().map(|t| 5e6 + 2e6 * (0.5 * t).sin()).collect();
    let rod: Vec<f64> = t.iter().map(|t| 1e6 + 1e5 * (3.0 * t).sin()).collect();
    let panels = [
        PressurePanel {
            cylinder: "swing",
            time: &t,
            p_head: &head,
            p_rod: &rod,
            p_c: 1e6,
        },
        PressurePanel {
            cylinder: "boom",
            time: &t,
            p_head: &rod,
            p_rod: &head,
            p_c: 1e6,
        },
    ];
    let svg = pressures_svg("rig4 set1: chamber pressures", &panels).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let lines = series(&doc);
    let traces: Vec<_> = lines.iter().filter(|l| l.0 != hex(PC_COLOR)).collect();
    assert_eq!(traces.len(), 4, "head and rod per panel");
    // p_c: dashes, each horizontal, at one height per panel.
    let pc: Vec<_> = lines.iter().filter(|l| l.0 == hex(PC_COLOR)).collect();
    assert!(pc.len() > 20, "p_c is dashed: {} segments", pc.len());
    let mut heights: Vec<f64> = Vec::new();
    for l in pc {
        assert_eq!(l.1.len(), 2);
        assert_eq!(l.1[0].1, l.1[1].1, "p_c is horizontal");
        if !heights.contains(&l.1[0].1) {
            heights.push(l.1[0].1);
        }
    }
    assert_eq!(heights.len(), 2, "one p_c line per panel");
    for want in ["p swing [MPa]", "p boom [MPa]", "head", "rod", "p_c"] {
        assert!(texts_contain(&doc, want), "no `{want}`");
    }
}

#[test]
fn thinning_keeps_peaks_in_time_order() {
    let t: Vec<f64> = (0..100_000).map(|i| i as f64 * 1e-4).collect();
    let mut v: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
    v[54_321] = 7.0;
    v[12_345] = -7.0;
    let p = thin(&t, &v, MAX_POINTS);
    assert!(
        p.len() <= MAX_POINTS && p.len() >= MAX_POINTS / 2,
        "{}",
        p.len()
    );
    assert!(p.windows(2).all(|w| w[0].0 < w[1].0));
    assert!(p.contains(&(t[54_321], 7.0)) && p.contains(&(t[12_345], -7.0)));
    // Short traces pass through; non-finite points are dropped.
    let p = thin(&[0.0, 1.0, 2.0], &[1.0, f64::NAN, 3.0], MAX_POINTS);
    assert_eq!(p, vec![(0.0, 1.0), (2.0, 3.0)]);
}

#[test]
fn degenerate_inputs_still_draw_or_fail_cleanly() {
    let t = [0.0, 1.0];
    let nan = [f64::NAN, f64::NAN];
    let flat = [0.0, 0.0];
    let panels = [ErrorPanel {
        joint: "j",
        prismatic: false,
        traces: vec![
            Series {
                label: "nan",
                time: &t,
                values: &nan,
            },
            Series {
                label: "zero",
                time: &t,
                values: &flat,
            },
        ],
    }];
    let svg = tracking_error_svg("x", &panels, ErrorScale::Milli).unwrap();
    assert!(roxmltree::Document::parse(&svg).is_ok());
    assert!(tracking_error_svg("x", &[], ErrorScale::Milli).is_err());
    assert!(pressures_svg("x", &[]).is_err());
}

/// Guard: plotters must use its built-in naive text metrics (no font files).
/// If some crate in the workspace turned on plotters' `ttf` feature (e.g.
/// criterion's `plotters` feature), feature unification would switch every
/// figure to font-kit, which needs fontconfig and installed fonts.
#[test]
fn plotters_uses_the_font_free_text_backend() {
    use plotters::style::IntoFont;
    let font = ("sans-serif", 20.0).into_font();
    let (w, h) = font.box_size("abcdefghij").expect("no font backend needed");
    let em = 20.0 / 1.24 / 1.24;
    assert_eq!(w, (em * 0.7 * 10.0_f64).round() as u32);
    assert_eq!(h, ((em * 0.24).round() + em.round()) as u32);
}

/// A text's horizontal extent, px, estimated as wide as plotters' naive
/// metrics would (0.7 em per character) from its anchor.
fn text_span(n: &roxmltree::Node) -> Option<(f64, f64)> {
    let x: f64 = n.attribute("x")?.parse().ok()?;
    let size: f64 = n.attribute("font-size")?.parse().ok()?;
    let w = 0.7 * size * n.text()?.trim().chars().count() as f64;
    Some(match n.attribute("text-anchor") {
        Some("middle") => (x - w / 2.0, x + w / 2.0),
        Some("end") => (x - w, x),
        _ => (x, x + w),
    })
}

/// Issue 12: the last x tick label was clipped at the right edge, the
/// legend covered the data and the p_c line was hidden under the traces.
#[test]
fn labels_stay_on_the_canvas_the_legend_off_the_data_and_p_c_on_top() {
    let t: Vec<f64> = (0..6001).map(|i| i as f64 / 300.0).collect();
    // SeriesRecorder that fill the plot up to its right edge (where the legend was).
    let head: Vec<f64> = t.iter().map(|t| 1.5e6 + 1e6 * (2.0 * t).sin()).collect();
    let rod: Vec<f64> = t.iter().map(|t| 1.5e6 + 1e5 * (9.0 * t).sin()).collect();
    let pressure = pressures_svg(
        "p",
        &[PressurePanel {
            cylinder: "swing",
            time: &t,
            p_head: &head,
            p_rod: &rod,
            p_c: 1.5e6,
        }],
    )
    .unwrap();
    let error = tracking_error_svg(
        "e",
        &[ErrorPanel {
            joint: "swing",
            prismatic: false,
            traces: vec![
                Series {
                    label: "c1",
                    time: &t,
                    values: &head,
                },
                Series {
                    label: "c2",
                    time: &t,
                    values: &rod,
                },
            ],
        }],
        ErrorScale::Base,
    )
    .unwrap();
    for (svg, legend) in [
        (&pressure, &["head", "rod", "p_c"][..]),
        (&error, &["c1", "c2"][..]),
    ] {
        let doc = roxmltree::Document::parse(svg).unwrap();
        let width: f64 = doc
            .root_element()
            .attribute("width")
            .unwrap()
            .parse()
            .unwrap();
        // Every horizontal label (ticks, legend, title) inside the canvas,
        // the last x tick ("20.0") too.
        let labels: Vec<roxmltree::Node> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text") && n.attribute("transform").is_none())
            .collect();
        assert!(
            labels
                .iter()
                .any(|n| n.text().map(str::trim) == Some("20.0"))
        );
        for n in &labels {
            let (a, b) = text_span(n).expect("a positioned text");
            assert!(
                a >= 0.0 && b <= width,
                "`{}` spans {a:.0}..{b:.0} px of {width}",
                n.text().unwrap_or("").trim()
            );
        }
        // The legend lies right of every data point.
        let data_right = series(&doc)
            .iter()
            .flat_map(|l| l.1.iter().map(|p| p.0))
            .fold(f64::NEG_INFINITY, f64::max);
        for entry in legend {
            let n = labels
                .iter()
                .find(|n| n.text().map(str::trim) == Some(*entry))
                .unwrap_or_else(|| panic!("no legend entry `{entry}`"));
            let (a, _) = text_span(n).unwrap();
            assert!(
                a > data_right + 20.0,
                "`{entry}` at {a} over data up to {data_right}"
            );
        }
    }
    // p_c is drawn over the traces, 2 px wide, dashed.
    let doc = roxmltree::Document::parse(&pressure).unwrap();
    let order: Vec<(String, String)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| {
            Some((
                n.attribute("stroke")?.to_string(),
                n.attribute("stroke-width")?.to_string(),
            ))
        })
        .filter(|(c, _)| *c == hex(PC_COLOR) || *c == hex(PALETTE[0]) || *c == hex(PALETTE[1]))
        .collect();
    let first_pc = order
        .iter()
        .position(|(c, _)| *c == hex(PC_COLOR))
        .expect("p_c");
    assert!(
        order[first_pc..]
            .iter()
            .all(|(c, w)| *c == hex(PC_COLOR) && w == "2"),
        "p_c last, 2 px"
    );
}
