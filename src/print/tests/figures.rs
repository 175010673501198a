//! Print figures: every figure of the book study renders to SVG that an SVG parser accepts,
//! holds one series per visible variant in the variant's colour (none of a hidden one),
//! labels its axes with units, carries a zoom, and converts to a PDF a PDF parser reads and
//! to a PNG of the asked resolution.

use std::sync::OnceLock;
use std::sync::atomic::AtomicBool;

use resvg::usvg;
use suspension_engine::pipeline::{Analysis, RunResults};
use suspension_engine::project::{self, Project};
use suspension_engine::runner;
use suspension_print::figure::{
    self, FigureKind, FigureView, PrintStyle, Zoom, render_svg, svg_to_pdf, svg_to_png,
};

/// The book study on coarse grids, run once for every test.
fn book() -> &'static (Project, RunResults) {
    static RUN: OnceLock<(Project, RunResults)> = OnceLock::new();
    RUN.get_or_init(|| {
        let p = project::examples::coarse_book_study();
        let r = runner::run_project(&p, &Analysis::ALL, &|_| {}, &AtomicBool::new(false))
            .unwrap_or_else(|e| panic!("{e}"));
        (p, r)
    })
}

/// Colours of every stroked or filled path of a parsed SVG.
fn colours(tree: &usvg::Tree) -> Vec<[u8; 3]> {
    fn walk(g: &usvg::Group, out: &mut Vec<[u8; 3]>) {
        for n in g.children() {
            match n {
                usvg::Node::Group(g) => walk(g, out),
                usvg::Node::Path(p) => {
                    let paints = p
                        .stroke()
                        .map(|s| s.paint())
                        .into_iter()
                        .chain(p.fill().map(|f| f.paint()));
                    for paint in paints {
                        if let usvg::Paint::Color(c) = paint {
                            out.push([c.red, c.green, c.blue]);
                        }
                    }
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(tree.root(), &mut out);
    out
}

/// The texts of the SVG, unescaped.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let start = t.find('>')? + 1;
            let end = t.find("</text>")?;
            Some(
                t[start..end]
                    .trim()
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&quot;", "\"")
                    .replace("&#39;", "'")
                    .replace("&amp;", "&"),
            )
        })
        .collect()
}

/// The figures that draw variants as series (not the tables, study or loops).
fn variant_figures(p: &Project, r: &RunResults) -> Vec<FigureKind> {
    FigureKind::all(p, r)
        .into_iter()
        .filter(|k| {
            !matches!(
                k,
                FigureKind::Checks | FigureKind::Modes | FigureKind::Study(_) | FigureKind::Loops
            )
        })
        .collect()
}

#[test]
fn every_figure_of_the_book_study_is_valid_svg_with_its_labels_and_units() {
    let (p, r) = book();
    let kinds = FigureKind::all(p, r);
    assert!(kinds.len() >= 9, "{kinds:?}");
    for style in [PrintStyle::COLUMN, PrintStyle::PAGE] {
        for &kind in &kinds {
            let f = figure::build(kind, p, r, &FigureView::default());
            let svg = render_svg(&f, &style).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
            let tree = figure::parse_svg(&svg).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
            // The size in mm, as asked.
            assert!(
                svg.contains(&format!("width=\"{:.2}mm\"", style.width_mm)),
                "{kind:?}: {}",
                &svg[..200.min(svg.len())]
            );
            let w_px = f64::from(tree.size().width());
            assert!(
                (w_px - style.width_mm / 25.4 * 96.0).abs() < 0.5,
                "{kind:?}: {w_px} px"
            );
            let t = texts(&svg);
            assert!(t.contains(&f.title), "{kind:?}: no title in {t:?}");
            for panel in &f.panels {
                // Every axis names its unit in brackets (a category axis names its
                // categories instead).
                for a in [&panel.x, &panel.y] {
                    if a.categories.is_empty() {
                        assert!(
                            a.label.contains('[') && a.label.ends_with(']'),
                            "{kind:?}: axis '{}' has no unit",
                            a.label
                        );
                    } else {
                        for c in &a.categories {
                            assert!(t.contains(c), "{kind:?}: category {c} not drawn");
                        }
                    }
                    assert!(t.contains(&a.label), "{kind:?}: '{}' not drawn", a.label);
                }
            }
            for table in &f.tables {
                for h in &table.header {
                    assert!(t.contains(h), "{kind:?}: header {h} not drawn");
                }
                assert!(!table.rows.is_empty(), "{kind:?}: an empty table");
            }
            // The caption line names the project.
            assert!(f.caption.contains(&p.name), "{kind:?}: {}", f.caption);
        }
    }
}

#[test]
fn each_visible_variant_is_one_series_in_its_colour_and_a_hidden_one_is_absent() {
    let (p, r) = book();
    let hidden = "skyhook";
    let hidden_colour = p.variant(hidden).map(|v| v.color).expect("skyhook");
    assert_eq!(
        p.variants
            .iter()
            .filter(|v| v.color == hidden_colour)
            .count(),
        1,
        "the test needs a colour no other variant has"
    );
    let mut view = FigureView::default();
    view.hidden.insert(hidden.to_string());
    for kind in variant_figures(p, r) {
        for (view, hide) in [(&FigureView::default(), false), (&view, true)] {
            let f = figure::build(kind, p, r, view);
            let svg = render_svg(&f, &PrintStyle::PAGE).unwrap_or_else(|e| panic!("{e}"));
            let tree = figure::parse_svg(&svg).unwrap_or_else(|e| panic!("{e}"));
            let used = colours(&tree);
            let t = texts(&svg);
            for (i, v) in p.variants.iter().enumerate() {
                let drawn = !(hide && v.name == hidden);
                // The figure's data: the variant's series in its colour, once per panel
                // (a bar per index on the bar figure).
                // (The road's panel of the time figures draws the road alone.)
                let of_variants = f.panels.iter().filter(|q| {
                    !q.bars.is_empty() || !q.series.iter().all(|s| s.variant.is_none())
                });
                for panel in of_variants {
                    let mine: Vec<_> = panel
                        .series
                        .iter()
                        .filter(|s| s.variant == Some(i) && s.marker.is_some())
                        .collect();
                    let bars = panel.bars.iter().filter(|b| b.variant == Some(i)).count();
                    if drawn {
                        assert!(
                            mine.len() == 1 || bars > 0,
                            "{kind:?} '{}': {} series, {bars} bars for '{}'",
                            panel.title,
                            mine.len(),
                            v.name
                        );
                        assert!(mine.iter().all(|s| s.colour == v.color));
                    } else {
                        assert!(mine.is_empty() && bars == 0, "{kind:?}: '{}' drawn", v.name);
                    }
                }
                // The drawing: the colour among the paths, the name in the legend.
                assert_eq!(
                    used.contains(&v.color),
                    drawn,
                    "{kind:?}: colour of '{}' {}",
                    v.name,
                    if drawn {
                        "missing"
                    } else {
                        "drawn while hidden"
                    }
                );
                // (A legend entry may add a figure after the name: "name — 0.84 m/s² RMS".)
                let dash = format!("{} — ", v.name);
                assert_eq!(
                    t.iter().any(|x| x == &v.name || x.starts_with(&dash)),
                    drawn,
                    "{kind:?}: legend of '{}'",
                    v.name
                );
            }
        }
    }
}

#[test]
fn a_zoom_is_carried_over_to_the_figure() {
    let (p, r) = book();
    let full = figure::build(FigureKind::ComfortFr, p, r, &FigureView::default());
    let full_svg = render_svg(&full, &PrintStyle::PAGE).unwrap_or_else(|e| panic!("{e}"));
    let view = FigureView {
        zoom: vec![Some(Zoom {
            x: [1.0, 10.0],
            y: [-20.0, 10.0],
        })],
        ..FigureView::default()
    };
    let f = figure::build(FigureKind::ComfortFr, p, r, &view);
    assert_eq!(f.panels[0].x.range, Some([1.0, 10.0]));
    assert_eq!(f.panels[1].x.range, None, "the zoom is per panel");
    let svg = render_svg(&f, &PrintStyle::PAGE).unwrap_or_else(|e| panic!("{e}"));
    let t = texts(&svg);
    let full_t = texts(&full_svg);
    // 1–10 Hz is one decade: 2 and 5 are labelled too, 0.1 is not on the zoomed panel (it
    // stays on the second, which is not zoomed: once instead of twice).
    let count = |t: &[String], s: &str| t.iter().filter(|x| *x == s).count();
    assert_eq!(count(&full_t, "0.1"), 2);
    assert_eq!(count(&t, "0.1"), 1);
    assert!(count(&t, "2") >= 1 && count(&t, "5") >= 1, "{t:?}");
    assert!(count(&t, "-20") >= 1 && count(&t, "10") >= 2, "{t:?}");
}

#[test]
fn pdf_and_png_conversions_give_files_their_parsers_read() {
    let (p, r) = book();
    for kind in [
        FigureKind::ComfortFr,
        FigureKind::Indexes,
        FigureKind::Tradeoff,
        FigureKind::Checks,
    ] {
        let f = figure::build(kind, p, r, &FigureView::default());
        let style = PrintStyle::COLUMN;
        let svg = render_svg(&f, &style).unwrap_or_else(|e| panic!("{e}"));
        let pdf = svg_to_pdf(&svg).unwrap_or_else(|e| panic!("{e}"));
        let doc = lopdf::Document::load_mem(&pdf).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        let pages = doc.get_pages();
        assert_eq!(pages.len(), 1, "{kind:?}");
        let page = doc
            .get_object(*pages.values().next().expect("a page"))
            .and_then(|o| o.as_dict().cloned())
            .unwrap_or_else(|e| panic!("{e}"));
        let media = page
            .get(b"MediaBox")
            .and_then(|m| m.as_array().cloned())
            .unwrap_or_else(|e| panic!("{e}"));
        let num = |o: &lopdf::Object| {
            o.as_float()
                .map(f64::from)
                .or_else(|_| o.as_i64().map(|v| v as f64))
        };
        let width_pt =
            num(&media[2]).unwrap_or_else(|e| panic!("{e}")) - num(&media[0]).unwrap_or(0.0);
        assert!(
            (width_pt - style.width_mm / 25.4 * 72.0).abs() < 0.5,
            "{kind:?}: a {width_pt} pt wide page"
        );
        // The text is embedded as fonts (searchable), not only drawn.
        let fonts: usize = pages
            .values()
            .map(|id| doc.get_page_fonts(*id).map(|f| f.len()).unwrap_or(0))
            .sum();
        assert!(fonts >= 1, "{kind:?}: no font in the PDF");

        for dpi in [96.0, 300.0] {
            let png = svg_to_png(&svg, dpi).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(&png[1..4], b"PNG");
            let be = |k: usize| u32::from_be_bytes([png[k], png[k + 1], png[k + 2], png[k + 3]]);
            let (w, h) = (be(16), be(20));
            let expect = style.width_mm / 25.4 * dpi;
            assert!(
                (f64::from(w) - expect).abs() <= 1.5,
                "{kind:?} at {dpi} dpi: {w} px wide"
            );
            assert!(h > w / 3, "{kind:?}: {w} × {h}");
        }
    }
}

#[test]
fn bad_sizes_and_resolutions_are_refused_naming_the_setting() {
    let (p, r) = book();
    let f = figure::build(FigureKind::Indexes, p, r, &FigureView::default());
    for (style, what) in [
        (
            PrintStyle {
                width_mm: 5.0,
                ..PrintStyle::COLUMN
            },
            "width_mm",
        ),
        (
            PrintStyle {
                height_mm: Some(f64::NAN),
                ..PrintStyle::COLUMN
            },
            "height_mm",
        ),
        (
            PrintStyle {
                font_pt: 100.0,
                ..PrintStyle::COLUMN
            },
            "font_pt",
        ),
    ] {
        let e = render_svg(&f, &style).expect_err("refused").to_string();
        assert!(e.contains(what), "{e}");
    }
    let svg = render_svg(&f, &PrintStyle::PAGE).unwrap_or_else(|e| panic!("{e}"));
    for dpi in [0.0, -3.0, f64::INFINITY, 5000.0] {
        let e = svg_to_png(&svg, dpi).expect_err("refused").to_string();
        assert!(e.contains("dpi"), "{e}");
    }
    // Within the dpi range but too many pixels for a page-wide figure 800 mm tall.
    let tall = render_svg(
        &f,
        &PrintStyle {
            width_mm: 600.0,
            height_mm: Some(800.0),
            font_pt: 9.0,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let e = svg_to_png(&tall, 1200.0)
        .expect_err("too large")
        .to_string();
    assert!(e.contains("megapixels"), "{e}");
    assert!(figure::parse_svg("<svg").is_err());
}

#[test]
fn a_half_car_s_figures_show_either_corner_and_the_pitch_from_one_run() {
    use suspension_engine::project::Corner;
    use suspension_print::figure::views::View;
    let mut p = project::load_str(project::examples::HALF_CAR, "half-car.ron").expect("example");
    p.variants.truncate(3);
    p.settings.sine_sweep.points = 8;
    let r = runner::run_project(&p, &[Analysis::Alg1], &|_| {}, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("{e}"));
    let gains = |f: &figure::Figure, title: &str, i: usize| -> Vec<f64> {
        let panel = f
            .panels
            .iter()
            .find(|q| q.title == title)
            .unwrap_or_else(|| panic!("no panel '{title}'"));
        let s = panel
            .series
            .iter()
            .find(|s| s.variant == Some(i) && s.marker.is_some())
            .expect("the variant's Algorithm 1 series");
        s.points.iter().map(|q| q[1]).collect()
    };
    let db = |g: f64| 10.0 * g.log10();
    let est = p.settings.estimator;
    let mut view = FigureView::default();
    let front = figure::build(FigureKind::ComfortFr, &p, &r, &view);
    view.corner = Some(Corner::Rear);
    let rear = figure::build(FigureKind::ComfortFr, &p, &r, &view);
    for i in 0..p.variants.len() {
        let res = &r.variants[i];
        let (pts, extra) = (
            res.alg1.as_ref().expect("alg1"),
            res.alg1_half.as_ref().expect("half"),
        );
        // The front: the run's own points; the rear: the other corner's; the pitch from
        // the same simulations, in both.
        let want_front: Vec<f64> = pts.iter().map(|q| db(q.gain(est, 0))).collect();
        let want_rear: Vec<f64> = extra.iter().map(|x| db(x.other.gain(est, 0))).collect();
        let want_pitch: Vec<f64> = extra.iter().map(|x| db(x.pitch_gain(est))).collect();
        assert_eq!(gains(&front, "Body over the front axle", i), want_front);
        assert_eq!(gains(&rear, "Body over the rear axle", i), want_rear);
        assert_eq!(gains(&front, "Pitch acceleration", i), want_pitch);
        assert_eq!(gains(&rear, "Pitch acceleration", i), want_pitch);
    }
    // Results shown while the car's reported corner has just changed (the window draws
    // them, stale, until the re-run ends) are drawn by the corner they say they are of.
    let mut edited = p.clone();
    if let suspension_engine::project::VehicleKind::Half(h) = &mut edited.vehicles[0].kind {
        h.corner = Corner::Rear;
    }
    let v = FigureView {
        corner: Some(Corner::Front),
        ..FigureView::default()
    };
    let stale_front = figure::build(FigureKind::ComfortFr, &edited, &r, &v);
    for i in 0..p.variants.len() {
        let pts = r.variants[i].alg1.as_ref().expect("alg1");
        let want: Vec<f64> = pts.iter().map(|q| db(q.gain(est, 0))).collect();
        assert_eq!(gains(&stale_front, "Body over the front axle", i), want);
    }
    // The view's CSV is the table of the corner it shows.
    assert_eq!(View::ComfortFr.table(&p, &r, &view), "half_fr_alg1.csv");
    view.corner = Some(Corner::Front);
    assert_eq!(View::ComfortFr.table(&p, &r, &view), "fr_alg1.csv");
}
