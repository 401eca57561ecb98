//! Lists of excitation orders as the model file and the command line write them: `start:stop:step` or
//! `1,2,4.5`, per revolution of the node they refer to.

/// Orders 0.5, 1, ..., 12: the half orders of a four-stroke engine.
pub fn default_orders() -> Vec<f64> {
    (1..=24).map(|i| i as f64 * 0.5).collect()
}

/// Checks a list of orders: each finite and positive; duplicates removed, sorted.
///
/// # Errors
/// A message naming the offending order.
pub fn check_orders(mut list: Vec<f64>) -> Result<Vec<f64>, String> {
    if list.is_empty() {
        return Err("the list of orders is empty".into());
    }
    if let Some(bad) = list.iter().find(|q| !(q.is_finite() && **q > 0.0)) {
        return Err(format!("orders must be positive numbers, got {bad}"));
    }
    list.sort_by(f64::total_cmp);
    list.dedup();
    Ok(list)
}

/// Parses `start:stop:step` (both ends included) or a comma list `1,2,4.5`.
///
/// # Errors
/// A message saying what was expected.
///
/// ```
/// assert_eq!(holzer::campbell::parse_orders("0.5:2:0.5").unwrap(), vec![0.5, 1.0, 1.5, 2.0]);
/// assert_eq!(holzer::campbell::parse_orders("1,2,4.5").unwrap(), vec![1.0, 2.0, 4.5]);
/// ```
pub fn parse_orders(text: &str) -> Result<Vec<f64>, String> {
    let num = |s: &str| -> Result<f64, String> {
        s.trim().parse::<f64>().map_err(|_| format!("'{}' is not a number in orders '{text}'", s.trim()))
    };
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let [a, b, c] = parts[..] else {
            return Err(format!("orders '{text}': expected start:stop:step, e.g. 0.5:12:0.5"));
        };
        let (start, stop, step) = (num(a)?, num(b)?, num(c)?);
        if !(step > 0.0 && step.is_finite() && start > 0.0 && stop >= start && stop.is_finite()) {
            return Err(format!("orders '{text}': need 0 < start <= stop and step > 0"));
        }
        let count = ((stop - start) / step + 1e-9).floor() as usize + 1;
        if count > 100_000 {
            return Err(format!("orders '{text}' gives {count} orders; at most 100000"));
        }
        // Multiply, do not accumulate, so 0.1:1:0.1 ends on 1.0, then round off the last bits.
        let round = |x: f64| (x * 1e9).round() / 1e9;
        check_orders((0..count).map(|i| round(start + i as f64 * step)).collect())
    } else {
        check_orders(text.split(',').map(num).collect::<Result<Vec<_>, _>>()?)
    }
}
