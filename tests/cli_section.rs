//! `vorocosm section`: tables, summary keys, errors.

mod cli_common;
use cli_common::{bin, tmp};

#[test]
fn plane_tables_and_summary() {
    let (s, p) = (tmp("s.csv"), tmp("p.csv"));
    let out = bin()
        .args([
            "section",
            "--poisson",
            "400",
            "--seed",
            "3",
            "--plane",
            "0,0,1,0.5",
        ])
        .args(["--plane", "1,1,1,1.2", "--out"])
        .arg(&s)
        .arg("--polygons")
        .arg(&p)
        .arg("--summary")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "polygons",
        "total_area",
        "mean_vertices",
        "mean_area",
        "var_area_normalized",
    ] {
        assert!(j.get(k).is_some(), "missing key {k}");
    }
    let st = std::fs::read_to_string(&s).unwrap();
    let mut lines = st.lines();
    assert_eq!(
        lines.next().unwrap(),
        "plane,cell,area,perimeter,vertices,boundary"
    );
    let mut area = [0.0f64; 2];
    let mut nverts = 0usize;
    let mut interior = 0usize;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), 6);
        let pl: usize = f[0].parse().unwrap();
        area[pl] += f[2].parse::<f64>().unwrap();
        nverts += f[4].parse::<usize>().unwrap();
        if f[5] == "0" {
            interior += 1;
        } else {
            assert_eq!(f[5], "1");
        }
    }
    // z = 0.5 in the unit cube: area 1.
    assert!((area[0] - 1.0).abs() < 1e-12);
    assert_eq!(j["polygons"].as_u64().unwrap() as usize, interior);
    let pt = std::fs::read_to_string(&p).unwrap();
    let mut pl = pt.lines();
    assert_eq!(pl.next().unwrap(), "plane,cell,k,x,y,z");
    assert_eq!(pl.count(), nverts);
}

#[test]
fn triples_and_periodic() {
    let out = bin()
        .args([
            "section",
            "--poisson",
            "500",
            "--periodic",
            "--triples",
            "2",
        ])
        .args(["--plane-seed", "5", "--summary"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["planes"].as_u64(), Some(6));
    let out2 = bin()
        .args([
            "section",
            "--poisson",
            "500",
            "--periodic",
            "--plane",
            "0,0,1,0.3",
            "--summary",
        ])
        .output()
        .unwrap();
    let j2: serde_json::Value = serde_json::from_slice(&out2.stdout).unwrap();
    // Axis-aligned plane of a periodic box: complete polygons tile one period, none flagged.
    assert!((j2["total_area"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(j2["polygons"], j2["polygons_all"]);
}

#[test]
fn sphere_table_and_summary() {
    let s = tmp("sp.csv");
    let out = bin()
        .args([
            "section",
            "--poisson",
            "300",
            "--sphere",
            "0.5,0.5,0.5,0.3",
            "--out",
        ])
        .arg(&s)
        .arg("--summary")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let om = j["total_solid_angle"].as_f64().unwrap();
    assert!((om - 4.0 * std::f64::consts::PI).abs() < 1e-10);
    let st = std::fs::read_to_string(&s).unwrap();
    assert_eq!(
        st.lines().next().unwrap(),
        "sphere,cell,solid_angle,area,arcs"
    );
    let sum: f64 = st
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap())
        .sum();
    assert!((sum - om).abs() < 1e-12);
}

#[test]
fn bad_input_exits_with_code_2() {
    let cases: Vec<Vec<&str>> = vec![
        vec!["--plane", "0,0,0,1"],
        vec!["--plane", "0,0,1,2"],
        vec!["--plane", "0,0,1"],
        vec!["--triples", "0"],
        vec!["--sphere", "0.9,0.5,0.5,0.3"],
        vec!["--sphere", "0.5,0.5,0.5,-1"],
    ];
    for c in cases {
        let out = bin()
            .args(["section", "--poisson", "50"])
            .args(&c)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{c:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{c:?}: {err}");
        assert!(err.starts_with("error:"), "{err}");
    }
}
