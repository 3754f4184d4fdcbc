//! `vorocosm corr`: outputs, the Corrfunc-compatible columns, and bad input (one line, exit 2,
//! no partial output file).

use std::path::{Path, PathBuf};
use std::process::Command;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vorocosm-corr-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_points(p: &Path, n: usize, side: f64, extra: &str) {
    let mut s = format!("x,y,z{}\n", if extra.is_empty() { "" } else { ",w" });
    let mut state = 12345u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..n {
        let (x, y, z) = (next() * side, next() * side, next() * side);
        if extra.is_empty() {
            s.push_str(&format!("{x},{y},{z}\n"));
        } else {
            s.push_str(&format!("{x},{y},{z},{extra}\n"));
        }
    }
    std::fs::write(p, s).unwrap();
}

fn corr(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vorocosm"))
        .arg("corr")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn old_plot_option_is_an_alias_of_figure() {
    let d = dir("alias");
    let data = d.join("box.csv");
    write_points(&data, 300, 20.0, "");
    let plot = d.join("old.png");
    let o = corr(&[
        "--data",
        data.to_str().unwrap(),
        "--periodic",
        "--side",
        "20",
        "--rmin",
        "1",
        "--rmax",
        "5",
        "--nbins",
        "4",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(plot.exists() && d.join("old.svg").exists());
}

#[test]
fn periodic_box_table_and_plot() {
    let d = dir("ok");
    let data = d.join("box.csv");
    write_points(&data, 3000, 50.0, "");
    let out = d.join("xi.csv");
    let plot = d.join("xi.png");
    let o = corr(&[
        "--data",
        data.to_str().unwrap(),
        "--periodic",
        "--side",
        "50",
        "--rmin",
        "1",
        "--rmax",
        "10",
        "--nbins",
        "6",
        "--log",
        "--jackknife",
        "8",
        "--out",
        out.to_str().unwrap(),
        "--figure",
        plot.to_str().unwrap(),
        "--summary",
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(
        header,
        "rmin,rmax,ravg,npairs,weightavg,xi,sigma_xi,DD,DR,RR"
    );
    assert_eq!(text.lines().filter(|l| !l.starts_with('#')).count(), 7);
    assert!(d.join("xi.svg").exists() && plot.exists());
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["error_kind"], "jackknife");
    // counts-only equals the DD column, and threads do not change a digit
    let c1 = d.join("dd1.csv");
    let c2 = d.join("dd2.csv");
    for (f, t) in [(&c1, "1"), (&c2, "3")] {
        let o = corr(&[
            "--data",
            data.to_str().unwrap(),
            "--periodic",
            "--side",
            "50",
            "--rmin",
            "1",
            "--rmax",
            "10",
            "--nbins",
            "6",
            "--log",
            "--counts-only",
            "--out",
            f.to_str().unwrap(),
            "--threads",
            t,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let body = |p: &Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(String::from)
            .collect::<Vec<_>>()
    };
    assert_eq!(body(&c1), body(&c2));
    assert_eq!(body(&c1)[0], "rmin,rmax,ravg,npairs,weightavg");
}

#[test]
fn bad_input_is_one_line_exit_2_and_no_file() {
    let d = dir("bad");
    let data = d.join("box.csv");
    write_points(&data, 200, 10.0, "");
    let weighted_neg = d.join("neg.csv");
    write_points(&weighted_neg, 50, 10.0, "-1");
    let nan = d.join("nan.csv");
    std::fs::write(&nan, "x,y,z\n1,2,3\nnan,1,1\n").unwrap();
    let empty = d.join("empty.csv");
    std::fs::write(&empty, "x,y,z\n").unwrap();
    let out = d.join("xi.csv");
    let o = out.to_str().unwrap();
    // (data file, the other options); every case also gets `--out xi.csv`.
    let periodic = "--periodic --side 10 --rmin 1 --rmax 2 --nbins 4";
    let cases: Vec<(&Path, String)> = vec![
        // rmin ≥ rmax
        (
            &data,
            "--periodic --side 10 --rmin 3 --rmax 2 --nbins 4".into(),
        ),
        // rmin ≤ 0 with --log
        (
            &data,
            "--periodic --side 10 --rmin 0 --rmax 2 --nbins 4 --log".into(),
        ),
        // rmax beyond half the period
        (
            &data,
            "--periodic --side 10 --rmin 1 --rmax 6 --nbins 4".into(),
        ),
        // empty catalogue
        (&empty, periodic.into()),
        // weights column missing
        (&data, format!("{periodic} --weights w")),
        // negative weights
        (&weighted_neg, format!("{periodic} --weights w")),
        // NaN coordinate
        (&nan, periodic.into()),
        // open box without randoms
        (&data, "--rmin 1 --rmax 2 --nbins 4".into()),
        // no bins
        (&data, "--periodic --side 10".into()),
        // huge sizes: refused before anything is generated (they aborted on allocation before)
        (&data, format!("{periodic} --nbins 1000000000")),
        (
            &data,
            "--side 10 --rmin 1 --rmax 2 --nbins 4 --random-factor 1e12".into(),
        ),
        (
            &data,
            "--side 10 --rmin 1 --rmax 2 --nbins 4 --random-factor 2 --jackknife 100000".into(),
        ),
    ];
    for (file, rest) in &cases {
        let mut args = vec!["--data", file.to_str().unwrap()];
        args.extend(rest.split_whitespace());
        args.extend(["--out", o]);
        let c = &args;
        let r = corr(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{c:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{c:?}: {err}");
        assert!(!out.exists(), "{c:?} left {}", out.display());
        let leftovers: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains("xi"))
            .collect();
        assert!(leftovers.is_empty(), "{c:?}: {leftovers:?}");
    }
}

/// `--out -` is standard output (it wrote a file named `-` before), and a full stdout is an
/// error, not a silent success.
#[test]
fn out_dash_is_stdout_and_a_full_stdout_fails() {
    let d = dir("dash");
    let data = d.join("box.csv");
    write_points(&data, 300, 10.0, "");
    let args = [
        "corr",
        "--data",
        data.to_str().unwrap(),
        "--periodic",
        "--side",
        "10",
        "--rmin",
        "1",
        "--rmax",
        "2",
        "--nbins",
        "4",
        "--out",
        "-",
    ];
    let r = Command::new(env!("CARGO_BIN_EXE_vorocosm"))
        .args(args)
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(text.contains("rmin,rmax,ravg,npairs"), "{text}");
    assert!(!d.join("-").exists(), "wrote a file named '-'");
    if let Ok(full) = std::fs::File::create("/dev/full") {
        for extra in [&["--summary"][..], &[][..]] {
            let r = Command::new(env!("CARGO_BIN_EXE_vorocosm"))
                .args(args)
                .args(extra)
                .current_dir(&d)
                .stdout(full.try_clone().unwrap())
                .output()
                .unwrap();
            assert_eq!(r.status.code(), Some(2), "{extra:?}");
        }
    }
}
