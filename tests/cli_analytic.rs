//! The `curve`, `meijer-g` and `fit` commands, run as a user would.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vorocosm"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

#[test]
fn curve_prints_points() {
    let (code, out, err) = run(&["curve", "kiang-pdf", "--at", "0.5,1,7/3", "--param", "c=5"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let a = v["points"].as_array().unwrap();
    assert_eq!(a.len(), 3);
    assert_eq!(v["curve"], "kiang-pdf");
    assert_eq!(v["params"]["c"], 5.0);
    assert!(v["meta"]["version"]
        .as_str()
        .unwrap()
        .starts_with("vorocosm "));
    assert!(v["meta"]["command"].as_str().unwrap().contains("kiang-pdf"));
    assert_eq!(a[2]["x"].as_f64().unwrap(), 7.0 / 3.0);
    // H(1; 5) = 5/24 · 5⁴ e^{−5}.
    let e = 5.0 / 24.0 * 625.0 * (-5f64).exp();
    assert!((a[1]["value"].as_f64().unwrap() - e).abs() < 1e-14);
    // Key order x, value.
    assert!(out.find("\"x\"").unwrap() < out.find("\"value\"").unwrap());
}

#[test]
fn every_curve_name_evaluates() {
    let names = [
        ("kiang-pdf", vec!["c=4"]),
        ("kiang-sf", vec!["c=4"]),
        ("gengamma-pdf", vec!["a=2", "b=1", "c=1.5"]),
        ("gengamma-sf", vec!["a=2", "b=1", "c=1.5"]),
        ("fn-pdf", vec!["d=3"]),
        ("fn-sf", vec!["d=3"]),
        ("exp-pdf", vec!["b=1"]),
        ("exp-sf", vec![]),
        ("kiang-radius-pdf", vec!["c=5", "rho=1"]),
        ("kiang-radius-sf", vec!["c=5"]),
        ("fn-radius-pdf", vec!["rho=1"]),
        ("fn-radius-sf", vec![]),
        ("kiang-radius23-pdf", vec!["c=2.25", "rho=13"]),
        ("kiang-radius23-sf", vec!["c=2.25", "rho=13"]),
        ("exp-radius23-pdf", vec!["rho=7"]),
        ("exp-radius23-sf", vec!["c=2", "rho=7"]),
        ("npvt-radius-pdf", vec!["b=31.33", "c=1.768"]),
        ("pvt-section-radius-pdf", vec![]),
        ("pvt-section-radius-df", vec!["b=2.0514"]),
        ("pvt-section-area-pdf", vec![]),
        ("pvt-section-area-df", vec![]),
        ("npvt-section-radius-pdf", vec![]),
        ("npvt-section-radius-sf", vec!["b=1"]),
    ];
    for (name, params) in names {
        let mut args = vec!["curve", name, "--at", "0.3,1,2"];
        for p in &params {
            args.push("--param");
            args.push(p);
        }
        let (code, out, err) = run(&args);
        assert_eq!(code, 0, "{name}: {err}");
        let v = json(&out);
        for p in v["points"].as_array().unwrap() {
            let x = p["value"].as_f64().unwrap();
            assert!(x.is_finite() && x >= 0.0, "{name}: {p}");
        }
    }
}

#[test]
fn curve_values_match_the_paper() {
    // f_A(0) = 0.443, F_A at large A → 1, SF(x, b) = 1 − DF.
    let (_, out, _) = run(&["curve", "pvt-section-area-pdf", "--at", "0"]);
    let v = json(&out)["points"][0]["value"].as_f64().unwrap();
    assert!((v - 0.4433249356057635).abs() < 1e-12);
    let (_, out, _) = run(&["curve", "pvt-section-area-df", "--at", "6"]);
    assert!((json(&out)["points"][0]["value"].as_f64().unwrap() - 1.0).abs() < 1e-15);
    // Comma-separated params.
    let (code, out, _) = run(&[
        "curve",
        "kiang-radius-pdf",
        "--at",
        "0.5",
        "--param",
        "c=5,rho=1",
    ]);
    assert_eq!(code, 0);
    let (_, out2, _) = run(&["curve", "fn-radius-pdf", "--at", "0.5"]);
    assert_eq!(
        json(&out)["points"][0]["value"],
        json(&out2)["points"][0]["value"]
    );
}

#[test]
fn far_tail_logarithm() {
    let (code, out, err) = run(&[
        "curve",
        "fn-sf",
        "--at",
        "1371.742112482853",
        "--param",
        "d=3",
        "--ln",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["points"][0]["value"].as_f64().unwrap(), 0.0);
    assert!((v["points"][0]["ln_value"].as_f64().unwrap() + 6826.554934006033).abs() < 1e-8);
}

#[test]
fn curve_errors_exit_2() {
    for args in [
        vec!["curve", "kiang-pdf", "--at", "1", "--param", "c=0"],
        vec!["curve", "kiang-pdf", "--at", "1", "--param", "c=-2"],
        vec!["curve", "kiang-pdf", "--at", "1"],
        vec!["curve", "fn-pdf", "--at", "1", "--param", "d=-1"],
        vec!["curve", "kiang-pdf", "--at", "-1", "--param", "c=2"],
        vec!["curve", "pvt-section-radius-pdf", "--at", "-0.5"],
        vec!["curve", "nonsense-pdf", "--at", "1"],
        vec!["curve", "kiang-pdf", "--at", "1", "--param", "q=2"],
        vec!["curve", "kiang-pdf", "--at", "x", "--param", "c=2"],
        vec![
            "curve",
            "gengamma-pdf",
            "--at",
            "0",
            "--param",
            "a=0.5,b=1,c=1",
        ],
        vec![
            "curve",
            "pvt-section-radius-pdf",
            "--at",
            "1",
            "--param",
            "b=0",
        ],
    ] {
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {out}");
        assert!(
            err.starts_with("error:") && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}

#[test]
fn meijer_g_command() {
    let (code, out, err) = run(&[
        "meijer-g", "--order", "1,0", "--lower", "0.5", "--at", "1,2",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert!(v["meta"]["version"]
        .as_str()
        .unwrap()
        .starts_with("vorocosm "));
    assert_eq!(v["order"], serde_json::json!([1, 0]));
    let v = &v["points"];
    assert_eq!(v[1]["z"].as_f64().unwrap(), 2.0);
    let e = 2f64.sqrt() * (-2f64).exp();
    assert!((v[1]["value"].as_f64().unwrap() - e).abs() < 1e-14);
    // The paper's f(r) G-function with fractions, DLMF order.
    let (code, out, err) = run(&[
        "meijer-g",
        "--order",
        "4,1",
        "--upper",
        "5/6,1/6,1/2",
        "--lower",
        "7/3,2/3,1/3,0,17/6",
        "--at",
        "0.5",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(json(&out)["points"][0]["value"].as_f64().unwrap() > 0.0);
    // Errors: m > q, negative z, coincident poles.
    for args in [
        vec!["meijer-g", "--order", "2,0", "--lower", "0.5", "--at", "1"],
        vec!["meijer-g", "--order", "1,0", "--lower", "0.5", "--at", "-1"],
        vec![
            "meijer-g", "--order", "1,1", "--upper", "1.5", "--lower", "0.5", "--at", "1",
        ],
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.starts_with("error:"), "{err}");
    }
}

fn write_csv(name: &str, body: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("vorocosm-cli-{name}-{}.csv", std::process::id()));
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn fit_command() {
    use vorocosm::analytic::{Distribution1D, Kiang};
    let xs = Kiang::new(4.0).unwrap().sample_n(1500, 5);
    let mut body = String::from("# a comment\nid,area\n");
    for (i, x) in xs.iter().enumerate() {
        body.push_str(&format!("{i},{}\n", x * 3.0));
    }
    let p = write_csv("fit", &body);
    let (code, out, err) = run(&[
        "fit",
        "--data",
        p.to_str().unwrap(),
        "--column",
        "area",
        "--normalize",
        "mean",
        "--models",
        "kiang,fn,exp",
        "--bins",
        "25",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["n"].as_u64().unwrap(), 1500);
    let models = v["models"].as_array().unwrap();
    assert_eq!(models.len(), 3);
    let k = &models[0];
    assert_eq!(k["model"], "kiang");
    assert!(
        (k["parameters"]["c"].as_f64().unwrap() - 4.0).abs() < 0.4,
        "{k}"
    );
    assert_eq!(k["bins"].as_u64().unwrap(), 25);
    assert!(k["chi2"].as_f64().unwrap() >= 0.0 && k["d_max"].as_f64().unwrap() < 0.05);
    // The exponential is a worse fit.
    assert!(models[2]["d_max"].as_f64().unwrap() > k["d_max"].as_f64().unwrap());
    let _ = std::fs::remove_file(&p);
}

#[test]
fn fit_errors_exit_2() {
    let empty = write_csv("empty", "area\n\n");
    let bad = write_csv("bad", "area\n1\nx\n");
    let ok = write_csv("ok", "area\n1\n2\n3\n");
    let cases: Vec<Vec<String>> = vec![
        vec![
            "--data".into(),
            empty.display().to_string(),
            "--column".into(),
            "area".into(),
        ],
        vec![
            "--data".into(),
            bad.display().to_string(),
            "--column".into(),
            "area".into(),
        ],
        vec![
            "--data".into(),
            ok.display().to_string(),
            "--column".into(),
            "volume".into(),
        ],
        vec![
            "--data".into(),
            "/nonexistent/file.csv".into(),
            "--column".into(),
            "area".into(),
        ],
        vec![
            "--data".into(),
            ok.display().to_string(),
            "--column".into(),
            "area".into(),
            "--models".into(),
            "gauss".into(),
        ],
        vec![
            "--data".into(),
            ok.display().to_string(),
            "--column".into(),
            "area".into(),
            "--normalize".into(),
            "median".into(),
        ],
    ];
    for c in cases {
        let mut args = vec!["fit"];
        args.extend(c.iter().map(|s| s.as_str()));
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.starts_with("error:") && err.trim().lines().count() == 1,
            "{err}"
        );
    }
    for p in [empty, bad, ok] {
        let _ = std::fs::remove_file(p);
    }
}

/// Kiang's survival function at very large c (the gamma shape): the distribution narrows to
/// x = 1, where SF(1; c) = Q(c, c) = ½ − 1/(3√(2πc)) + …. Before Temme's expansion the series
/// ran out of terms: c = 1e10 gave 0.5227, c = 1e12 0.9207, and c = 1e300 was refused.
#[test]
fn kiang_sf_at_huge_shapes() {
    // mpmath: Q(1e10, 1e10) = 0.49999867019239866115
    for (c, want) in [
        ("1e10", 0.499_998_670_192_398_7),
        (
            "1e12",
            0.5 - 1.0 / (3.0 * (2.0 * std::f64::consts::PI * 1e12).sqrt()),
        ),
        ("1e300", 0.5),
    ] {
        let (code, out, err) = run(&[
            "curve",
            "kiang-sf",
            "--param",
            &format!("c={c}"),
            "--at",
            "1",
        ]);
        assert_eq!(code, 0, "c={c}: {err}");
        let v = json(&out)["points"][0]["value"].as_f64().unwrap();
        assert!((v - want).abs() < 1e-15, "c={c}: {v} vs {want}");
    }
}
