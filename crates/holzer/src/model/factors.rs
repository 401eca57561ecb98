//! Catalogue tables of factors over one variable: a rubber's stiffness and damping over frequency,
//! temperature or mean torque, a silicone's viscosity over temperature. Each table is a list of points
//! (strictly increasing) and one or two lists of factors, one per point, interpolated linearly and held
//! beyond the ends.

use toml::Spanned;

use super::coupling_mean::interpolate;
use super::file::RawValue;
use super::validate::{span, Rule, Validator};
use crate::units::Quantity;

/// Factors on a catalogue's stiffness and damping over one variable (temperature degC, mean torque N m).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FactorTable {
    /// The points, strictly increasing, in the variable's SI unit (degC for a temperature).
    pub at: Vec<f64>,
    /// Factor on the stiffness at each point, > 0.
    pub stiffness: Vec<f64>,
    /// Factor on the damping (psi or loss factor) at each point, > 0 (1 where not given).
    pub damping: Vec<f64>,
}

impl FactorTable {
    /// (stiffness factor, damping factor) at `x`: linear between the points, held beyond them.
    pub fn at(&self, x: f64) -> (f64, f64) {
        (interpolate(&self.at, &self.stiffness, x), interpolate(&self.at, &self.damping, x))
    }
}

/// One list key of a table: its name and its value as written.
pub(super) type ListKey<'a> = (&'static str, &'a Option<Spanned<Vec<Spanned<RawValue>>>>);

/// The variable of a table: its key, what one point is called in messages, its quantity and rule.
pub(super) struct Variable<'a> {
    pub key: ListKey<'a>,
    pub point: &'static str,
    pub quantity: Quantity,
    pub rule: Rule,
}

/// Reads a table of `x` with the factors `first` (needed with `x`) and optionally `second` (each one per
/// point, > 0): `Ok(None)` when none of the keys is given, `Err(())` after a reported problem (a key
/// without the others, points not strictly increasing, a list of the wrong length).
pub(super) fn read(
    v: &mut Validator,
    el: &str,
    x: Variable,
    first: ListKey,
    second: Option<ListKey>,
) -> Result<Option<(Vec<f64>, Vec<f64>, Option<Vec<f64>>)>, ()> {
    let (xk, xs) = x.key;
    let (fk, fs) = first;
    let (xs, fs) = match (xs, fs) {
        (None, None) => {
            if let Some((sk, Some(s))) = second {
                v.push(el, sk, format!("needs `{xk}` and `{fk}`"), span(s));
                return Err(());
            }
            return Ok(None);
        }
        (Some(a), Some(b)) => (a, b),
        (a, b) => {
            let at = a.as_ref().map(|x| x.span()).or(b.as_ref().map(|x| x.span()));
            v.push(el, xk, format!("a table over the {} needs both `{xk}` and `{fk}`", x.point), at);
            return Err(());
        }
    };
    let list = |v: &mut Validator, l: &Spanned<Vec<Spanned<RawValue>>>, q, rule, field| -> Result<Vec<f64>, ()> {
        let vals: Vec<Option<f64>> = l.get_ref().iter().map(|e| v.quantity(e, q, rule, el, field)).collect();
        vals.into_iter().collect::<Option<Vec<f64>>>().ok_or(())
    };
    let points = list(v, xs, x.quantity, x.rule, xk)?;
    let a = list(v, fs, Quantity::Dimensionless, Rule::Positive, fk)?;
    let b = match second {
        Some((sk, Some(s))) => Some((list(v, s, Quantity::Dimensionless, Rule::Positive, sk)?, sk, s)),
        _ => None,
    };
    if points.is_empty() {
        v.push(el, xk, "needs at least one point", span(xs));
        return Err(());
    }
    if let Some(i) = (1..points.len()).find(|&i| points[i] <= points[i - 1]) {
        v.push(
            el,
            xk,
            format!(
                "must increase strictly, but {} {u} follows {} {u} (point {})",
                points[i],
                points[i - 1],
                i + 1,
                u = x.quantity.si_unit()
            ),
            span(xs),
        );
        return Err(());
    }
    for (field, n, at) in
        [(fk, a.len(), span(fs))].into_iter().chain(b.as_ref().map(|(l, k, s)| (*k, l.len(), span(*s))))
    {
        if n != points.len() {
            v.push(el, field, format!("needs one value per {} ({} points, {n} values)", x.point, points.len()), at);
            return Err(());
        }
    }
    Ok(Some((points, a, b.map(|(l, _, _)| l))))
}

/// Reads a [`FactorTable`] (the damping factors 1 where `second` is not given).
pub(super) fn table(
    v: &mut Validator,
    el: &str,
    x: Variable,
    first: ListKey,
    second: ListKey,
) -> Result<Option<FactorTable>, ()> {
    Ok(read(v, el, x, first, Some(second))?.map(|(at, stiffness, damping)| {
        let damping = damping.unwrap_or_else(|| vec![1.0; at.len()]);
        FactorTable { at, stiffness, damping }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_interpolates_at_and_between_its_points_and_holds_beyond() {
        let t =
            FactorTable { at: vec![30.0, 60.0, 100.0], stiffness: vec![1.0, 0.8, 0.6], damping: vec![1.0, 0.9, 0.7] };
        assert_eq!(t.at(30.0), (1.0, 1.0));
        assert_eq!(t.at(60.0), (0.8, 0.9));
        let (s, d) = t.at(80.0);
        assert!((s - 0.7).abs() < 1e-15 && (d - 0.8).abs() < 1e-15);
        assert_eq!(t.at(-20.0), (1.0, 1.0));
        assert_eq!(t.at(150.0), (0.6, 0.7));
    }
}
