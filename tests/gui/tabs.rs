//! The result tabs: every tab draws its plot after a run, the spectra with each variant's
//! band RMS in the legend, the modes table (no run needed) and the analytic and phase
//! curves of the frequency responses.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use suspension_engine::project::Damper;
use suspension_print::figure::views::View;
use suspension_window::WorkbenchApp;

use crate::harness::{
    coarse_harness, coarse_project, harness_on, iso_harness, open_tab, run_all_and_wait,
    write_project,
};

#[test]
fn opens_runs_and_every_tab_shows_its_plot() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "book-motorcycle.ron", &coarse_project());
    let mut h = harness_on(&path);
    assert_eq!(h.state().path(), Some(path.as_path()));
    assert!(h.state().error_message().is_none());
    assert!(
        h.state().title().starts_with("book-motorcycle.ron - "),
        "{}",
        h.state().title()
    );
    run_all_and_wait(&mut h);
    assert!(
        h.state().status().starts_with("Run finished"),
        "{}",
        h.state().status()
    );

    let names: Vec<String> = h
        .state()
        .project()
        .variants
        .iter()
        .map(|v| v.name.clone())
        .collect();
    // The Studies and Optimal bound tabs have their own tests (this project has neither).
    for tab in View::ALL
        .into_iter()
        .filter(|t| !matches!(t, View::Studies | View::Bound))
    {
        open_tab(&mut h, tab);
        let out = h.state().tab_output().clone();
        assert!(!out.items.is_empty(), "{tab:?} drew nothing");
        assert!(out.stale.is_empty(), "{tab:?}: stale {:?}", out.stale);
        match tab {
            View::Checks | View::Modes => {}
            // The loops of the selected variant's damper (passive-cmin here): its
            // curves, not the variants.
            View::Loops => {
                assert!(out.rect.is_some(), "{tab:?} has no plot rect");
                assert_eq!(
                    out.items,
                    ["c = 900 N·s/m — peak 212.1 N, ∮F dx 9.993 J"],
                    "{tab:?}"
                );
            }
            View::Tradeoff => {
                assert!(out.items.iter().any(|i| i == "passive sweep"));
                for n in &names {
                    assert!(out.items.contains(n), "{tab:?} lacks {n}");
                }
            }
            _ => {
                assert!(out.rect.is_some(), "{tab:?} has no plot rect");
                for n in &names {
                    assert!(
                        out.items.iter().any(|i| i.starts_with(n.as_str())),
                        "{tab:?} lacks {n}"
                    );
                }
            }
        }
    }
    // The indexes of the reference are exactly 1.
    let r = h.state().results().reference.expect("reference");
    let ix = h.state().results().variants[r].indexes;
    for v in [
        ix.jt_comfort,
        ix.jt_roadholding,
        ix.j_comfort,
        ix.j_roadholding,
    ] {
        assert!((v.expect("index computed") - 1.0).abs() < 1e-12);
    }
}

#[test]
fn the_spectra_tab_shows_each_variants_psd_with_its_band_rms_in_the_legend() {
    use suspension_print::figure::rms_text;
    let mut h = iso_harness();
    run_all_and_wait(&mut h);
    open_tab(&mut h, View::Spectra);
    let p = h.state().project().clone();
    let check = |h: &Harness<'_, WorkbenchApp>, test: Option<usize>, sig: usize| {
        let out = h.state().tab_output().clone();
        assert!(out.rect.is_some(), "no plot rect");
        for (i, v) in p.variants.iter().enumerate() {
            let r = &h.state().results().variants[i];
            let o = match test {
                None => r.noise.clone().expect("noise"),
                Some(j) => r.iso[j].clone().expect("ISO result").0,
            };
            let entry = format!("{} — {}", v.name, rms_text(sig, o.psd.band_rms(sig)));
            assert!(
                out.items.contains(&v.name),
                "items lack {}: {:?}",
                v.name,
                out.items
            );
            assert!(h.query_by_label(&entry).is_some(), "legend lacks {entry:?}");
        }
    };
    check(&h, None, 0);
    assert!(h.query_all_by_label_contains("m/s² RMS").count() > 0);
    // The ISO test, the tire deflection (in mm) and the road's PSD.
    h.get_by_label("class C, 20 m/s").click();
    h.step();
    h.get_by_label("zdeft").click();
    h.step();
    h.get_by_label("road PSD").click();
    h.step();
    h.step();
    check(&h, Some(0), 2);
    assert!(h.query_all_by_label_contains("mm RMS").count() > 0);
    assert!(
        h.state()
            .tab_output()
            .items
            .iter()
            .any(|i| i.starts_with("road zr")),
        "no road PSD drawn"
    );
    // Its data exports as the command line's psd.csv.
    let csv =
        suspension_window::views::tab_csv(View::Spectra, &p, h.state().results()).expect("csv");
    assert!(
        csv.starts_with(
            "variant,test,f_hz,zdd_m2_per_s4_per_hz,wzdd_m2_per_s4_per_hz,zdeft_m2_per_hz,\
             zdef_m2_per_hz,zr_m2_per_hz"
        ),
        "{}",
        &csv[..80]
    );
    assert!(
        csv.contains("iso:class C, 20 m/s"),
        "no rows of the ISO test"
    );
}

#[test]
fn the_modes_tab_lists_body_and_wheel_hop_modes_of_every_variant() {
    let mut h = coarse_harness(false);
    // The modes come from the linear model: no run needed.
    h.step();
    open_tab(&mut h, View::Modes);
    for head in [
        "body f_n [Hz]",
        "body ζ [-]",
        "wheel-hop f_n [Hz]",
        "wheel-hop ζ [-]",
    ] {
        assert!(h.query_by_label(head).is_some(), "no column {head}");
    }
    let p = h.state().project().clone();
    let items = h.state().tab_output().items.clone();
    for (i, v) in p.variants.iter().enumerate() {
        let lin = h.state().results().variants[i]
            .linear
            .clone()
            .expect("linear analytics of every variant");
        let ats: Vec<&str> = lin.modes.iter().map(|m| m.0).collect();
        match v.damper {
            Damper::Passive { .. } => assert_eq!(ats, ["c"]),
            Damper::SemiActive { .. } => assert_eq!(ats, ["c_min", "c_max"]),
        }
        for (at, m) in &lin.modes {
            assert!(
                items.contains(&format!("{} {at}", v.name)),
                "{} {at}",
                v.name
            );
            assert!(
                h.query_all_by_label(&format!("{:.3}", m.body.f_n_hz))
                    .count()
                    > 0,
                "{}: body f_n not shown",
                v.name
            );
            assert!(
                h.query_all_by_label(&format!("{:.2}", m.wheel_hop.f_n_hz))
                    .count()
                    > 0,
                "{}: wheel-hop f_n not shown",
                v.name
            );
        }
    }
}

#[test]
fn the_analytic_and_phase_toggles_add_their_curves_to_the_frequency_responses() {
    let mut h = coarse_harness(false);
    run_all_and_wait(&mut h);
    let p = h.state().project().clone();
    for tab in [View::ComfortFr, View::RoadHoldingFr] {
        open_tab(&mut h, tab);
        let before = h.state().tab_output().clone();
        assert!(!before.items.iter().any(|i| i.contains("(analytic)")));
        assert!(!before.items.iter().any(|i| i.ends_with(" phase")));
        h.get_by_label("analytic |H|").click();
        h.step();
        h.step();
        let items = h.state().tab_output().items.clone();
        for v in &p.variants {
            let analytic = items.contains(&format!("{} (analytic)", v.name));
            let passive = matches!(v.damper, Damper::Passive { .. });
            assert_eq!(analytic, passive, "{tab:?}: analytic curve of {}", v.name);
        }
        h.get_by_label("phase").click();
        h.step();
        h.step();
        let out = h.state().tab_output().clone();
        for v in &p.variants {
            assert!(
                out.items.contains(&format!("{} phase", v.name)),
                "{tab:?}: no phase of {}",
                v.name
            );
        }
        // Off again for the next tab (the options are shared).
        h.get_by_label("analytic |H|").click();
        h.step();
        h.get_by_label("phase").click();
        h.step();
        h.step();
    }
}
