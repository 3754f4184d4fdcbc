//! Every `--help` (every sub-command, found from the top-level help, so commands added later are
//! covered too) shows examples and its defaults; help goes to stdout with exit 0.

mod cli_common;
use cli_common::bin;

fn help(args: &[&str]) -> String {
    let out = bin().args(args).arg("--help").output().unwrap();
    assert!(out.status.success(), "{args:?} --help failed");
    String::from_utf8(out.stdout).unwrap()
}

/// The names listed under "Commands:" of a help text (without `help`).
fn commands(text: &str) -> Vec<String> {
    text.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect()
}

#[test]
fn every_help_has_examples() {
    let top = help(&[]);
    assert!(top.contains("Examples:"), "top-level help lacks examples");
    let subs = commands(&top);
    assert!(subs.len() >= 9, "{subs:?}");
    let mut checked = 0;
    for s in &subs {
        let h = help(&[s]);
        let nested = commands(&h);
        if nested.is_empty() {
            assert!(
                h.contains("Examples:"),
                "vorocosm {s} --help has no example"
            );
            assert!(
                h.contains("vorocosm"),
                "vorocosm {s} --help: examples name no command"
            );
            checked += 1;
        }
        for n in nested {
            let h = help(&[s, &n]);
            assert!(
                h.contains("Examples:"),
                "vorocosm {s} {n} --help has no example"
            );
            checked += 1;
        }
    }
    assert!(checked >= 11, "{checked}");
}

#[test]
fn hidden_defaults_are_stated() {
    let c = help(&["cells"]);
    assert!(c.contains("[default: 1 when neither --side nor --box is given]"));
    assert!(c.contains("--length-unit"));
    let s = help(&["stereology"]);
    assert!(s.contains("300,000 seeds, amplify 1.2"), "{s}");
    // The global options are accepted after the sub-command.
    assert!(c.contains("--threads") && c.contains("--max-memory") && c.contains("--quiet"));
}

#[test]
fn no_one_letter_long_flags() {
    let top = help(&[]);
    for s in commands(&top) {
        let mut texts = vec![help(&[&s])];
        for n in commands(&texts[0].clone()) {
            texts.push(help(&[&s, &n]));
        }
        for t in texts {
            for w in t.split_whitespace() {
                let w = w.trim_end_matches(',');
                if let Some(name) = w.strip_prefix("--") {
                    let name = name.split(['=', '<', '[']).next().unwrap_or("");
                    assert!(
                        name.is_empty() || name.chars().count() > 1,
                        "vorocosm {s}: one-letter long flag --{name}"
                    );
                }
            }
        }
    }
}
