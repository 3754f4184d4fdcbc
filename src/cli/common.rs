//! Helpers shared by the sub-commands.

/// Prints an error and its causes on one line of stderr.
pub fn report_error(e: &anyhow::Error) {
    let mut msg = format!("error: {e}");
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg.push_str(": ");
            msg.push_str(&c);
        }
    }
    eprintln!("{}", msg.replace('\n', " "));
}

/// Parses a number, accepting fractions like `7/3`.
pub fn parse_number(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let v = if let Some((a, b)) = t.split_once('/') {
        let a: f64 = a
            .trim()
            .parse()
            .map_err(|_| format!("'{s}' is not a number"))?;
        let b: f64 = b
            .trim()
            .parse()
            .map_err(|_| format!("'{s}' is not a number"))?;
        if b == 0.0 {
            return Err(format!("'{s}': division by zero"));
        }
        a / b
    } else {
        t.parse().map_err(|_| format!("'{s}' is not a number"))?
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("'{s}' is not a finite number"))
    }
}

/// Parses a comma-separated list of numbers (fractions accepted).
pub fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .filter(|t| !t.trim().is_empty())
        .map(parse_number)
        .collect()
}
