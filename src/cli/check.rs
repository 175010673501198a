//! `check`: validate a project and print what `run` would do, with its work estimate.

use suspension_engine::analysis::alg1;
use suspension_engine::project::{self};
use suspension_engine::runner::{self};

use crate::cli::args::*;
use crate::cli::console::say;
use crate::cli::load::{EXIT_OK, bad_input, load_for_run};

pub(crate) fn cmd_check(a: &CheckArgs) -> i32 {
    let analyses = a.selection.analyses();
    let (project, estimate) = match load_for_run(&a.project, &a.selection, true) {
        Ok(p) => p,
        Err(e) => return bad_input(&e),
    };
    let models = match runner::models(&project) {
        Ok(m) => m,
        Err(e) => return bad_input(&e.to_string()),
    };
    let s = &project.settings;
    let grid = suspension_engine::analysis::sine_grid(&s.sine_sweep);
    say!("{}: valid", a.project.display());
    say!(
        "  project '{}': {} vehicle(s), {} variant(s), reference '{}'",
        project.name,
        project.vehicles.len(),
        project.variants.len(),
        s.reference
    );
    say!("  {}", suspension_engine::analysis::settings_summary(s));
    for m in &models {
        let steps: u64 = grid.iter().map(|&f| alg1::cost_steps(m, s, f)).sum();
        let path = match m.mr() {
            _ if m.is_lti() => "exact LTI stepping".to_string(),
            Some(r) => {
                let n = r.base_substeps(s.dt_s);
                format!(
                    "RK4 with the MR damper's states, at least {n} sub-step{} per step, each \
                     counted as {} steps",
                    if n == 1 { "" } else { "s" },
                    suspension_engine::mr::SUBSTEP_COST
                )
            }
            None => "RK4".to_string(),
        };
        say!(
            "  variant {:<14} {:<11} Algorithm 1: {} points, {} steps ({path})",
            m.name,
            project
                .variant(&m.name)
                .map(|v| v.damper.controller_id())
                .unwrap_or(""),
            grid.len(),
            steps
        );
        if let Some(v) = project.variant(&m.name)
            && let suspension_engine::project::Damper::SemiActive { law: doc, .. } = &v.damper
            && let Some(text) = m.law_text(v)
        {
            say!("    {} parameters: {text}", doc.id());
        }
        if let Some(mr) = project.variant(&m.name).and_then(|v| v.damper.mr()) {
            say!("    {}", suspension_engine::mr::parameters_text(mr));
        }
    }
    say!(
        "  run would do: Algorithm 1 ({} points {:.3}–{:.3} Hz, A = {} m, {} periods), \
         random road {} s (skip {} s, seed {}), bump {} m over {} s, trade-off {} points",
        grid.len(),
        s.sine_sweep.f_min_hz,
        s.sine_sweep.f_max_hz,
        s.sine_sweep.amplitude_m,
        s.sine_sweep.periods,
        s.noise.duration_s,
        s.noise.skip_s,
        s.noise.seed,
        s.bump.height_m,
        s.bump.duration_s,
        s.tradeoff.points
    );
    match &s.noise.iso_road {
        Some(r) => say!(
            "  random road: ISO 8608 {} (Gd(n0) = {:.4e} m³ at n0 = 0.1 cycles/m, one-sided; \
             w = {}; band {}–{} cycles/m, seed {})",
            r.label(),
            r.class.level().0,
            r.class.level().1,
            r.n_min_cycles_per_m,
            r.n_max_cycles_per_m,
            r.seed
        ),
        None => say!(
            "  random road: shaped white noise, {} m RMS, corner {} Hz",
            s.noise.rms_m,
            s.noise.corner_hz
        ),
    }
    for (j, t) in s.iso_tests.iter().enumerate() {
        if let Some(spec) = &t.profile {
            let read = suspension_engine::profile::load(spec, &project.settings.base_dir)
                .map(|p| {
                    format!(
                        "{}, {:.1} m long, {} value(s) filled",
                        p.what,
                        p.length_m(),
                        p.filled
                    )
                })
                .unwrap_or_else(|e| e);
            say!(
                "  ISO test {j} '{}': {} ({read}), from {} m for {} m, {} s (skip {} s){}{}",
                t.name,
                t.road_label(),
                spec.start_m,
                t.road.speed_m_s * t.duration_s,
                t.duration_s,
                t.skip_s,
                if spec.detrend { ", detrended" } else { "" },
                spec.high_pass_m
                    .map(|l| format!(", high-passed at {l} m"))
                    .unwrap_or_default()
            );
            continue;
        }
        let (gd, w) = t.road.class.level();
        let f = (
            t.road.n_min_cycles_per_m * t.road.speed_m_s,
            t.road.n_max_cycles_per_m * t.road.speed_m_s,
        );
        say!(
            "  ISO test {j} '{}': {} (Gd(n0) = {gd:.4e} m³, w = {w}), {}–{} cycles/m = \
             {:.3}–{:.2} Hz, {} s (skip {} s), seed {}, road σ = {:.2} mm",
            t.name,
            t.road.label(),
            t.road.n_min_cycles_per_m,
            t.road.n_max_cycles_per_m,
            f.0,
            f.1,
            t.duration_s,
            t.skip_s,
            t.road.seed,
            1e3 * suspension_engine::road::iso_rms_m(&t.road)
        );
    }
    say!(
        "  ride: comfort figures weighted {:?} (ISO 2631-1, chassis acceleration as the seat's), \
         low tire load below {} % of static",
        s.ride.weighting,
        100.0 * s.ride.low_load_fraction
    );
    if let Some(r) = suspension_engine::pipeline::resolve_bound(&project) {
        let (t0, t1) = r.window.span_s(s.dt_s);
        say!(
            "  optimal bound: on the {}, window {t0}–{t1} s, vehicle and range of '{}' \
             ([{}, {}] N·s/m), {} weights, at most {} iterations each (tolerance {:e}); \
             non-causal: a limit, not a controller",
            r.label,
            project.variants[r.variant].name,
            r.c_min,
            r.c_max,
            suspension_engine::analysis::bound::weights(r.settings.frontier_points).len(),
            r.settings.max_iterations,
            r.settings.tolerance
        );
    }
    for st in &project.studies {
        let axes: Vec<String> = st
            .axes
            .iter()
            .map(|ax| {
                let v = ax.values.values();
                let unit = project::study::Parameter::parse(&ax.parameter)
                    .map_or("", |p| p.field.spec().unit);
                format!(
                    "{} over {} value(s) {}{}{}",
                    ax.parameter,
                    v.len(),
                    v.first()
                        .map_or(String::new(), |x| project::fields::num(*x)),
                    v.last()
                        .filter(|_| v.len() > 1)
                        .map_or(String::new(), |x| format!("…{}", project::fields::num(*x))),
                    if unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {unit}")
                    }
                )
            })
            .collect();
        say!(
            "  study '{}': variant '{}', {} point(s): {}; indexes {}; best by {}·J̃c + {}·J̃rh",
            st.name,
            st.variant,
            st.len(),
            axes.join(" × "),
            if st.time_indexes {
                "J̃c, J̃rh, Jc, Jrh"
            } else {
                "J̃c, J̃rh"
            },
            project::fields::num(st.comfort_weight),
            project::fields::num(1.0 - st.comfort_weight)
        );
    }
    let budget = s.budget.unwrap_or_default();
    let threads = rayon::current_num_threads();
    say!(
        "  time estimate: about {:.2} s on {threads} threads at the development machine's speed \
         ({:.2} s with the CSV files a run writes)",
        estimate.seconds(threads, false),
        estimate.seconds(threads, true)
    );
    say!(
        "  work estimate ({}): {}",
        analyses
            .iter()
            .map(|a| a.id())
            .collect::<Vec<_>>()
            .join(","),
        estimate.describe()
    );
    say!(
        "  budget: {:.2e} steps, {:.0} MB of output (settings.budget, --max-steps, --max-output-mb)",
        budget.max_steps,
        budget.max_output_mb
    );
    EXIT_OK
}
