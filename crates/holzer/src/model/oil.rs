//! An oil's viscosity over temperature by Vogel's law, eta(T) = a exp(b / (T + c)) (T in degC), through
//! three of its viscosities: a datasheet's at 40 and 100 degC (kinematic times density) and its HTHS
//! viscosity at 150 degC, say. Three points fix the three constants exactly; the law is what engine
//! simulation programs use for the film's viscosity at its temperature. No built-in named grades: the SAE
//! and ISO grades fix a range, not a curve, so the oil's own data are asked for, once per oil in an
//! `[[oil]]` that bearings name (`oil = "15W-40"`), or on the bearing itself.

/// Vogel's constants: eta = a exp(b / (T + c)), T in degC.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Vogel {
    /// Pa s.
    pub a: f64,
    /// K.
    pub b: f64,
    /// K (added to the temperature in degC).
    pub c: f64,
}

impl Vogel {
    /// The law through three (temperature degC, dynamic viscosity Pa s) points, temperatures increasing.
    ///
    /// # Errors
    /// A message when the temperatures do not increase, the viscosities do not fall, or ln(eta) does not
    /// fall ever more slowly with temperature as Vogel's law does (no such law through the points).
    pub fn through(points: [(f64, f64); 3]) -> Result<Vogel, String> {
        let [(t1, e1), (t2, e2), (t3, e3)] = points;
        if !(t1 < t2 && t2 < t3) {
            return Err(format!("the temperatures must increase, got {t1}, {t2}, {t3} degC"));
        }
        if !(e1 > e2 && e2 > e3 && e3 > 0.0) {
            return Err(format!(
                "the viscosities must fall with temperature and stay positive, got {e1}, {e2}, {e3} Pa s"
            ));
        }
        let (y1, y2, y3) = (e1.ln(), e2.ln(), e3.ln());
        // (y1 - y2) / (y2 - y3) = (T2 - T1)(T3 + c) / ((T3 - T2)(T1 + c)), linear in c.
        let r = (y1 - y2) / (y2 - y3);
        let den = r * (t3 - t2) - (t2 - t1);
        if den <= 0.0 {
            return Err("ln(viscosity) must fall more slowly at higher temperatures (Vogel's law); these three \
                        points do not"
                .to_string());
        }
        let c = ((t2 - t1) * t3 - r * (t3 - t2) * t1) / den;
        if t1 + c <= 0.0 {
            return Err(format!("the points give T + c = {} K at {t1} degC: not a Vogel law", t1 + c));
        }
        let b = (y1 - y2) / (1.0 / (t1 + c) - 1.0 / (t2 + c));
        let a = (y1 - b / (t1 + c)).exp();
        Ok(Vogel { a, b, c })
    }

    /// Dynamic viscosity at `t` degC, Pa s; `None` where the law has no meaning (T + c <= 0).
    pub fn at(&self, t: f64) -> Option<f64> {
        (t + self.c > 0.0).then(|| self.a * (self.b / (t + self.c)).exp())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_goes_through_its_points_and_recovers_its_constants() {
        let law = Vogel { a: 7.0e-5, b: 900.0, c: 95.0 };
        let pts = [40.0, 100.0, 150.0].map(|t| (t, law.at(t).unwrap()));
        let fit = Vogel::through(pts).unwrap();
        for (t, e) in pts {
            assert!((fit.at(t).unwrap() - e).abs() < 1e-12 * e);
        }
        assert!((fit.a - law.a).abs() < 1e-9 * law.a && (fit.b - law.b).abs() < 1e-7 && (fit.c - law.c).abs() < 1e-8);
        // Between and beyond: the same law.
        assert!((fit.at(120.0).unwrap() / law.at(120.0).unwrap() - 1.0).abs() < 1e-12);
        assert!(Vogel::through([(40.0, 0.05), (100.0, 0.06), (150.0, 0.003)]).is_err());
        assert!(Vogel::through([(100.0, 0.05), (40.0, 0.01), (150.0, 0.003)]).is_err());
        // ln(eta) straight or bending the wrong way: no Vogel law.
        assert!(Vogel::through([(40.0, 0.1), (100.0, 0.01), (160.0, 0.001)]).is_err());
    }
}

/// `[[oil]]` as written: a named oil by three of its viscosities.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOil {
    pub name: Option<toml::Spanned<String>>,
    pub temperatures: Option<toml::Spanned<Vec<toml::Spanned<super::file::RawValue>>>>,
    pub viscosities: Option<toml::Spanned<Vec<toml::Spanned<super::file::RawValue>>>>,
}

/// A named oil's law.
#[derive(Clone, Debug, PartialEq)]
pub struct Oil {
    /// Its name, unique among the oils.
    pub name: String,
    /// Its viscosity over temperature.
    pub law: Vogel,
}

/// Vogel's law through three temperatures (degC) and dynamic viscosities (Pa s) as written, the messages
/// naming `fields` (temperatures, viscosities) of element `el`.
pub(super) fn law_through(
    v: &mut super::validate::Validator,
    (ts, es): (
        &toml::Spanned<Vec<toml::Spanned<super::file::RawValue>>>,
        &toml::Spanned<Vec<toml::Spanned<super::file::RawValue>>>,
    ),
    el: &str,
    fields: [&str; 2],
) -> Option<Vogel> {
    use super::validate::{span, Rule};
    use crate::units::Quantity;
    let list = |v: &mut super::validate::Validator,
                l: &toml::Spanned<Vec<toml::Spanned<super::file::RawValue>>>,
                q,
                rule,
                field| {
        let vals: Vec<Option<f64>> = l.get_ref().iter().map(|x| v.quantity(x, q, rule, el, field)).collect();
        vals.into_iter().collect::<Option<Vec<f64>>>()
    };
    let t = list(v, ts, Quantity::Temperature, Rule::Any, fields[0])?;
    let e = list(v, es, Quantity::Viscosity, Rule::Positive, fields[1])?;
    let ([t1, t2, t3], [e1, e2, e3]) = (t.as_slice(), e.as_slice()) else {
        v.push(el, fields[1], "Vogel's law needs three temperatures and three viscosities", span(es));
        return None;
    };
    match Vogel::through([(*t1, *e1), (*t2, *e2), (*t3, *e3)]) {
        Ok(l) => Some(l),
        Err(m) => {
            v.push(el, fields[1], m, span(es));
            None
        }
    }
}

/// Reads the `[[oil]]` tables.
pub(super) fn oils(v: &mut super::validate::Validator, raw: &[toml::Spanned<RawOil>]) -> Vec<Oil> {
    use super::validate::span;
    let mut out: Vec<Oil> = Vec::new();
    for (k, item) in raw.iter().enumerate() {
        let (r, at) = (item.get_ref(), span(item));
        let Some(name) = &r.name else {
            v.push(&format!("oil #{}", k + 1), "name", "missing; the name bearings give as `oil`", at);
            continue;
        };
        let el = format!("oil '{}'", name.get_ref());
        let (Some(ts), Some(es)) = (&r.temperatures, &r.viscosities) else {
            let msg = "needs `temperatures` (degC) and `viscosities` (Pa s), three each (Vogel's law through them)";
            v.push(&el, if r.temperatures.is_none() { "temperatures" } else { "viscosities" }, msg, at);
            continue;
        };
        if out.iter().any(|o| &o.name == name.get_ref()) {
            v.push(&el, "name", format!("'{}' is used by another oil", name.get_ref()), span(name));
            continue;
        }
        if let Some(law) = law_through(v, (ts, es), &el, ["temperatures", "viscosities"]) {
            out.push(Oil { name: name.get_ref().clone(), law });
        }
    }
    out
}
