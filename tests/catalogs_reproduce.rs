//! The paper's survey simulations (tables zvalori and rc3catalog) as `vorocosm reproduce` runs
//! them: sanity of our columns against the printed ones.

#[test]
fn survey_tables() {
    // VOROCOSM_KEEP_OUT=DIR keeps the figures there (to look at them).
    let keep = std::env::var_os("VOROCOSM_KEEP_OUT").map(std::path::PathBuf::from);
    let out = keep.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("vc-cat-repro-{}", std::process::id()))
    });
    let sdss = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/sdss-dr7-vollim.fits"
    ));
    let c = vorocosm::reproduce::catalogs::run_catalogs(20_260_213, &out, Some(sdss)).unwrap();
    println!("{}", c.markdown);
    // Seeds from ⟨DV_obs⟩ on the amplified box: V / ((π/6) DV³).
    let v = (1319.08f64 * 1.2).powi(3);
    let expect = v / (std::f64::consts::PI / 6.0 * 36.46f64.powi(3));
    assert_eq!(c.seeds_from_dv, expect.round() as usize);
    let paper = &c.zvalori[2].z;
    // The paper's route keeps the target on average (Poisson-binomial: within 5σ).
    assert!(
        (paper.elements as f64 - 62_559.0).abs() < 5.0 * 62_559f64.sqrt(),
        "{}",
        paper.elements
    );
    assert!(paper.z_max <= 0.2 + 1e-12 && paper.z_min > 0.0);
    // Its mean redshift follows the analytic N(z) (the histogram peak of a broad N(z) on
    // clustered faces is too noisy to compare).
    assert!(
        (paper.z_ave - c.z_ave_analytic).abs() < 0.005,
        "{} vs {}",
        paper.z_ave,
        c.z_ave_analytic
    );
    let noz = &c.rc3catalog[2].z;
    assert!(noz.elements > 3000 && noz.z_max <= 0.14 + 1e-12);
    for f in ["2dfgrs_cone.png", "2dfgrs_nz_paper.svg", "rc3_sky.png"] {
        assert!(out.join("catalogs").join(f).exists(), "{f}");
    }
    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&out);
    }
}
