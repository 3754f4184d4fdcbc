//! `vorocosm cells --out`: the cells table holds the summary's numbers — the same bits with or
//! without `--faces`, summed by `--summary`, for any thread count.

mod cli_common;
use cli_common::{bin, tmp};
use vorocosm::cells::stats::{CellNumbers, CellStats};

fn run(args: &[&str], extra: &[&std::ffi::OsStr]) -> Vec<u8> {
    let out = bin().args(args).args(extra).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

const INPUTS: [&[&str]; 5] = [
    &["--poisson", "3000", "--side", "10", "--seed", "4"],
    &[
        "--poisson",
        "3000",
        "--side",
        "10",
        "--seed",
        "4",
        "--periodic",
    ],
    &[
        "--poisson",
        "3000",
        "--side",
        "10",
        "--seed",
        "4",
        "--amplify",
        "1.2",
    ],
    &["--lattice", "fcc", "--per-side", "6", "--periodic"],
    &["--lattice", "bcc", "--per-side", "7"],
];

#[test]
fn the_cells_table_is_the_same_with_or_without_faces_and_threads() {
    for (k, input) in INPUTS.iter().enumerate() {
        let mut tables = Vec::new();
        for (threads, faces) in [("1", false), ("2", false), ("1", true), ("2", true)] {
            let c = tmp(&format!("c{k}-{threads}-{faces}.csv"));
            let f = tmp(&format!("f{k}-{threads}-{faces}.csv"));
            let mut args = vec!["cells", "--threads", threads];
            args.extend_from_slice(input);
            let mut extra = vec![std::ffi::OsStr::new("--out"), c.as_os_str()];
            if faces {
                extra.extend([std::ffi::OsStr::new("--faces"), f.as_os_str()]);
            }
            run(&args, &extra);
            tables.push(std::fs::read(&c).unwrap());
        }
        for t in &tables[1..] {
            assert!(t == &tables[0], "input {input:?}: cells tables differ");
        }
    }
}

/// The number after `"key":` in a JSON text (the first such key whose value is a number),
/// parsed exactly (serde_json's default float parsing may be one ulp off).
fn number(json: &str, key: &str) -> f64 {
    let pat = format!("\"{key}\":");
    json.match_indices(&pat)
        .find_map(|(at, _)| {
            let rest = json[at + pat.len()..].trim_start();
            let end = rest
                .find(|ch: char| !(ch.is_ascii_digit() || "+-.eE".contains(ch)))
                .unwrap_or(rest.len());
            rest[..end].parse().ok()
        })
        .unwrap()
}

#[test]
fn the_summary_sums_the_tables_volumes() {
    for (k, input) in INPUTS.iter().enumerate() {
        let c = tmp(&format!("s{k}.csv"));
        let mut args = vec!["cells", "--summary"];
        args.extend_from_slice(input);
        let text_j =
            String::from_utf8(run(&args, &[std::ffi::OsStr::new("--out"), c.as_os_str()])).unwrap();
        let j: serde_json::Value = serde_json::from_str(&text_j).unwrap();
        // The summary of the same run sums these rows in this (id) order.
        let text = std::fs::read_to_string(&c).unwrap();
        let mut st = CellStats::default();
        for l in text.lines().skip(1) {
            let r: Vec<&str> = l.split(',').collect();
            st.add(&CellNumbers {
                volume: r[4].parse().unwrap(),
                area: r[5].parse().unwrap(),
                faces: r[6].parse().unwrap(),
                vertices: r[7].parse().unwrap(),
                edges: r[8].parse().unwrap(),
                touches_wall: false,
            });
        }
        let s = st.summary();
        assert_eq!(number(&text_j, "volume_sum"), s.volume_sum, "{input:?}");
        assert_eq!(number(&text_j, "mean_faces"), s.mean_faces, "{input:?}");
        // The summary alone (grid order) sums the same numbers in another order.
        let alone: serde_json::Value = serde_json::from_slice(&run(&args, &[])).unwrap();
        let (a, b) = (
            alone["volume_sum"].as_f64().unwrap(),
            j["volume_sum"].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-13 * a, "{input:?}: {a} vs {b}");
        assert_eq!(alone["mean_faces"], j["mean_faces"], "{input:?}");
        assert_eq!(alone["cells"], j["cells"], "{input:?}");
    }
}
