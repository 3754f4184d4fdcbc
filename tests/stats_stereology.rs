//! The stereology report on samples drawn from known distributions.

use vorocosm::analytic::stereology::{section_area_moments, Model};
use vorocosm::analytic::*;
use vorocosm::reproduce::stereology::write_stereology_files;
use vorocosm::stats::stereology::{analyze_section_areas, StereologyParams};

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("vorocosm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn variates_of_f_a_give_a_small_d_max() {
    let areas = SectionArea::pvt().sample_n(20_000, 41);
    let dir = tmpdir("stereo-ok");
    let s = analyze_section_areas(&areas, &StereologyParams::default()).unwrap();
    write_stereology_files(&dir, &areas, &s, &StereologyParams::default()).unwrap();
    assert_eq!(s.polygons, 20_000);
    assert!(s.ks_dmax_area < 0.012, "d_max = {}", s.ks_dmax_area);
    assert!(s.ks_pvalue_area > 0.01);
    // Sample moments near the model's.
    let m = section_area_moments(Model::Pvt);
    assert!((s.moments.area.sample.mean - m.mean).abs() < 0.01);
    assert_eq!(s.moments.area.model, m);
    assert!((s.moments.normalized_area.model.mean - 1.0).abs() < 1e-14);
    assert!((s.moments.normalized_radius.model.mean - 1.0).abs() < 1e-14);
    assert!((s.moments.normalized_area.sample.mean - 1.0).abs() < 1e-12);
    assert!((s.moments.radius.sample.mean - s.moments.radius.model.mean).abs() < 0.005);
    // χ² rows: f(x, b) fits the normalized radii far better than Kiang fits the areas.
    let row = |m: &str| s.models.iter().find(|r| r.model == m).unwrap();
    let fxb = row("pvt-radius");
    assert_eq!(fxb.variable, "normalized_radius");
    assert!((fxb.parameters["b"] - 2.0514).abs() < 0.03, "{fxb:?}");
    let fa = row("pvt-area");
    assert_eq!(fa.method, "fixed");
    assert!((fa.d_max - s.ks_dmax_area).abs() < 1e-15);
    assert!(
        fa.chi2 < 80.0,
        "χ² of F_A on its own variates = {}",
        fa.chi2
    );
    assert!(row("exp").chi2 > 10.0 * fa.chi2);
    // FN(x; d) is H(x; c) with c = (3d + 1)/2: both fits give the same curve and χ² (as in the
    // paper's Table tablechisquare, 250.8 for c = 5.8 and d = 3.53).
    let (k, f) = (row("kiang"), row("fn"));
    assert!((k.parameters["c"] - (3.0 * f.parameters["d"] + 1.0) / 2.0).abs() < 1e-6);
    assert!((k.chi2 - f.chi2).abs() < 1e-6 * k.chi2);
    assert!(row("kiang").chi2 > fa.chi2);
    // Files: CSV tables and PNG + SVG figures.
    for f in [
        "moments.csv",
        "chi2.csv",
        "hist_normalized_area.csv",
        "hist_normalized_area.png",
        "hist_normalized_area.svg",
        "hist_normalized_radius.png",
        "hist_normalized_radius.svg",
        "hist_area.png",
        "df_area.csv",
        "df_area.png",
        "df_area.svg",
    ] {
        let p = dir.join(f);
        let meta = std::fs::metadata(&p).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(meta.len() > 200, "{f} is too small");
    }
    let svg = std::fs::read_to_string(dir.join("hist_normalized_area.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("kiang"));
    let csv = std::fs::read_to_string(dir.join("chi2.csv")).unwrap();
    assert!(csv.starts_with("model,variable,method,parameter,value,chi2,bins,d_max"));
    assert_eq!(csv.lines().count(), 1 + s.models.len());
    // The summary serializes with the fields the command prints.
    let j = serde_json::to_value(&s).unwrap();
    for k in ["polygons", "ks_dmax_area", "models"] {
        assert!(j.get(k).is_some());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_wrong_model_gives_a_large_d_max() {
    // Areas of a 2D tessellation (FN with d = 2, the paper's Fig. cut_due comparator) scaled to
    // the mean section area: f_A(0) ≠ 0 distinguishes them.
    let mean = SectionArea::pvt().mean();
    let areas: Vec<f64> = FerencNeda::new(2.0)
        .unwrap()
        .sample_n(20_000, 42)
        .iter()
        .map(|x| x * mean)
        .collect();
    let s = analyze_section_areas(&areas, &StereologyParams::default()).unwrap();
    assert!(s.ks_dmax_area > 0.05, "d_max = {}", s.ks_dmax_area);
    assert!(s.ks_pvalue_area < 1e-10);
}

#[test]
fn bad_input() {
    let p = StereologyParams::default();
    assert!(analyze_section_areas(&[], &p).is_err());
    assert!(analyze_section_areas(&[1.0], &p).is_err());
    assert!(analyze_section_areas(&[1.0, -1.0, 2.0], &p).is_err());
    assert!(analyze_section_areas(&[1.0, f64::NAN, 2.0], &p).is_err());
}
