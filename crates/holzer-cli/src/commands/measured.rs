//! Reading measured or simulated traces from a CSV file: a header line naming the columns, then one row of
//! numbers per sample. Every problem is reported with the file, the line and the column.

use std::path::Path;

use crate::Failure;

/// Columns read from a CSV file, all of the same length.
pub struct Columns {
    /// The file, for messages.
    pub file: String,
    /// The time column's values, s, strictly increasing.
    pub time: Vec<f64>,
    /// The requested columns' values, in the order asked for.
    pub values: Vec<Vec<f64>>,
    /// The file line of each row (from 1; the header is line 1 when it is the first line).
    pub lines: Vec<u64>,
}

impl Columns {
    /// The line of sample `i` in the file, for messages that name a sample.
    pub fn line_of(&self, i: usize) -> u64 {
        self.lines.get(i).copied().unwrap_or(0)
    }
}

fn input(msg: String) -> Failure {
    Failure::Input(format!("error: {msg}"))
}

/// The header of `path` (for choosing default columns).
pub fn header(path: &Path) -> Result<Vec<String>, Failure> {
    let mut reader = reader(path)?;
    let file = path.display().to_string();
    let h = reader.headers().map_err(|e| input(format!("{file}: {e}")))?;
    if h.iter().all(|c| c.trim().is_empty()) {
        return Err(input(format!(
            "{file}: the file is empty: expected a header line naming the columns, e.g. time_s,angle@engine"
        )));
    }
    Ok(h.iter().map(|s| s.trim().to_string()).collect())
}

fn reader(path: &Path) -> Result<csv::Reader<std::fs::File>, Failure> {
    let f = std::fs::File::open(path).map_err(|e| input(format!("cannot read '{}': {e}", path.display())))?;
    Ok(csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(f))
}

/// Reads the column `time` (strictly increasing, s) and the columns `wanted` from `path`.
///
/// Errors (exit 2) name the file and, where it applies, the line and the column: an unreadable file, a
/// missing time column or an unknown column (listing the columns there are), a row with another number of
/// fields than the header, an empty cell, a cell that is not a number or not finite, a time that is not
/// later than the one before, fewer than two rows.
pub fn read(path: &Path, time: &str, wanted: &[&str]) -> Result<Columns, Failure> {
    let file = path.display().to_string();
    let mut reader = reader(path)?;
    let header: Vec<String> =
        reader.headers().map_err(|e| input(format!("{file}: {e}")))?.iter().map(|s| s.trim().to_string()).collect();
    if header.iter().all(|c| c.is_empty()) {
        return Err(input(format!(
            "{file}: the file is empty: expected a header line naming the columns, e.g. time_s,angle@engine"
        )));
    }
    // One map, not a scan per wanted column: a file of 10^5 columns is read in O(columns).
    let mut index = std::collections::HashMap::with_capacity(header.len());
    for (i, h) in header.iter().enumerate() {
        index.entry(h.as_str()).or_insert(i);
    }
    let find = |name: &str, what: &str| {
        index.get(name).copied().ok_or_else(|| {
            input(format!(
                "{file}:1: no column '{name}'{what}; the columns are: {}",
                header.iter().map(|h| format!("'{h}'")).collect::<Vec<_>>().join(", ")
            ))
        })
    };
    let tcol = find(time, " (the time in s; the first line must name the columns, e.g. time_s,angle@engine)")?;
    let cols = wanted.iter().map(|w| find(w, "")).collect::<Result<Vec<_>, _>>()?;
    let mut out =
        Columns { file: file.clone(), time: Vec::new(), values: vec![Vec::new(); cols.len()], lines: Vec::new() };
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                let msg = match e.kind() {
                    csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
                        format!("{len} fields, but the header names {expected_len} columns")
                    }
                    _ => e.to_string(),
                };
                return Err(input(format!("{file}:{line}: {msg}")));
            }
        }
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        let cell = |c: usize| -> Result<f64, Failure> {
            let text = record.get(c).unwrap_or("");
            let at = format!("{file}:{line}: column {} '{}'", c + 1, header[c]);
            if text.is_empty() {
                return Err(input(format!("{at}: the value is missing")));
            }
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(input(format!("{at}: '{text}' is not a finite number"))),
                Err(_) => Err(input(format!("{at}: '{text}' is not a number"))),
            }
        };
        let t = cell(tcol)?;
        if let (Some(&prev), Some(&prev_line)) = (out.time.last(), out.lines.last()) {
            if t <= prev {
                return Err(input(format!(
                    "{file}:{line}: column {} '{}': time {t} is not later than {prev} on line {prev_line}; the times \
                     must increase strictly",
                    tcol + 1,
                    header[tcol]
                )));
            }
        }
        out.time.push(t);
        for (k, &c) in cols.iter().enumerate() {
            let v = cell(c)?;
            out.values[k].push(v);
        }
        out.lines.push(line);
    }
    if out.time.len() < 2 {
        return Err(input(format!("{file}: {} row(s) of data; at least two are needed", out.time.len())));
    }
    Ok(out)
}

/// Rewrites a library error that names a sample ("sample 12") to name the file line of that sample.
pub fn locate_error(e: holzer::Error, columns: &Columns) -> Failure {
    match e {
        holzer::Error::Input(msg) => {
            let mut out = String::new();
            let mut rest = msg.as_str();
            while let Some(p) = rest.find("sample ") {
                out.push_str(&rest[..p]);
                let after = &rest[p + 7..];
                let digits: String = after.chars().take_while(|c| c.is_ascii_digit()).collect();
                match digits.parse::<usize>() {
                    Ok(i) if !digits.is_empty() => {
                        out.push_str(&format!("line {}", columns.line_of(i)));
                        rest = &after[digits.len()..];
                    }
                    _ => {
                        out.push_str("sample ");
                        rest = after;
                    }
                }
            }
            out.push_str(rest);
            input(format!("{}: {out}", columns.file))
        }
        other => other.into(),
    }
}

/// The measured data of `holzer compare` and `holzer calibrate`: files of natural frequencies and of
/// order responses, told apart by their columns.
#[derive(clap::Args)]
pub struct MeasuredArgs {
    /// Measured data (CSV), repeatable: natural frequencies (mode,frequency_hz[,damping_ratio] and optional
    /// shape@<node> columns, paired by MAC) or order responses (speed_rpm,order,amplitude[,phase_deg] with
    /// a signal column QUANTITY@PLACE, as `holzer orders --output` writes them); told apart by their columns.
    #[arg(long, value_name = "FILE", required = true)]
    pub measured: Vec<std::path::PathBuf>,
    /// The signal of an order-response file without a `signal` column, e.g. twist@pulley-flywheel.
    #[arg(long, value_name = "QUANTITY@PLACE")]
    pub quantity: Option<String>,
    /// With a [crankshaft]: the equivalent torsional chain instead of the 3D frame.
    #[arg(long)]
    pub torsional: bool,
}

/// The files of [`MeasuredArgs`], read.
pub struct Measured {
    /// The natural frequencies and their file (at most one).
    pub modes: Option<(std::path::PathBuf, holzer::modal::compare::MeasuredModes)>,
    /// Each order-response file with its points.
    pub orders: Vec<(std::path::PathBuf, Vec<holzer::forced::compare::MeasuredPoint>)>,
}

impl MeasuredArgs {
    /// Reads every `--measured` file.
    ///
    /// # Errors
    /// A file that cannot be read or parsed (named, with line and column), or a second file of natural
    /// frequencies.
    pub fn read(&self) -> Result<Measured, Failure> {
        let mut out = Measured { modes: None, orders: Vec::new() };
        for path in &self.measured {
            let bad = |e: String| measured_error(path, e);
            let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
            if text.lines().next().unwrap_or("").split(',').any(|h| h.trim() == "frequency_hz") {
                if out.modes.is_some() {
                    return Err(bad("a second file of natural frequencies: give one".into()));
                }
                out.modes = Some((path.clone(), holzer::modal::compare::read_measured_modes(&text).map_err(bad)?));
            } else {
                let points =
                    holzer::forced::compare::read_measured_orders(&text, self.quantity.as_deref()).map_err(bad)?;
                out.orders.push((path.clone(), points));
            }
        }
        Ok(out)
    }
}

/// `error: --measured 'FILE': WHY`, an input error.
pub fn measured_error(path: &Path, why: impl std::fmt::Display) -> Failure {
    Failure::Input(format!("error: --measured '{}': {why}", path.display()))
}
