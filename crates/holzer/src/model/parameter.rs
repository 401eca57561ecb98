//! Model fields named from outside the file: `<table>.<element>.<field>` (`shaft.coupling.stiffness`,
//! `inertia.flywheel.inertia`, `damper.tvd.damping`, `damping.modal_ratio`), read and changed in SI units
//! on a validated [`Model`], and the `--vary NAME=SPEC` syntax that calibration and studies share.
//!
//! ```
//! use holzer::model::parameter::{Parameter, Variation, Spread};
//! let mut model = holzer::Model::from_toml(r#"
//!     [[inertia]]
//!     name = "a"
//!     inertia = 0.001
//!     [[inertia]]
//!     name = "b"
//!     inertia = 0.002
//!     [[shaft]]
//!     name = "coupling"
//!     between = ["a", "b"]
//!     stiffness = "2.5e4 N m/rad"
//! "#, "two-mass").unwrap();
//! let p = Parameter::parse("shaft.coupling.stiffness").unwrap();
//! assert_eq!(model.parameter(&p).unwrap(), 2.5e4);
//! model.set_parameter(&p, 3.0e4).unwrap();
//! assert_eq!(model.shafts[0].stiffness, 3.0e4);
//! let v = Variation::parse("shaft.coupling.stiffness=0.7:1.3").unwrap();
//! assert_eq!(v.spread, Spread::Range { low: 0.7, high: 1.3 });
//! ```

use super::{Model, Shaft};

/// A model field, as `<table>.<element>.<field>` (the element's name may itself contain dots) or
/// `damping.modal_ratio`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Parameter {
    /// `inertia`, `shaft`, `damper` or `damping`.
    pub table: String,
    /// The element's `name` (empty for `damping`).
    pub element: String,
    /// The field, as the model file spells it.
    pub field: String,
}

/// The fields a [`Parameter`] can name, per table, with their SI unit.
pub const FIELDS: &[(&str, &[(&str, &str)])] = &[
    ("inertia", &[("inertia", "kg m^2"), ("damping", "N m s/rad")]),
    ("shaft", &[("stiffness", "N m/rad"), ("damping", "N m s/rad"), ("inertia", "kg m^2"), ("loss_factor", "1")]),
    ("damper", &[("ring_inertia", "kg m^2"), ("stiffness", "N m/rad"), ("damping", "N m s/rad"), ("loss_factor", "1")]),
    ("damping", &[("modal_ratio", "1")]),
];

impl Parameter {
    /// Reads `<table>.<element>.<field>` or `damping.modal_ratio`.
    ///
    /// # Errors
    /// A message naming the tables and fields that exist when `text` names none of them.
    pub fn parse(text: &str) -> Result<Parameter, String> {
        let t = text.trim();
        let (table, rest) = t.split_once('.').ok_or_else(|| format!("'{t}': expected <table>.<element>.<field>"))?;
        let fields = FIELDS.iter().find(|(name, _)| *name == table).map(|(_, f)| *f).ok_or_else(|| {
            let tables: Vec<&str> = FIELDS.iter().map(|(n, _)| *n).collect();
            format!("'{t}': no table '{table}' can be varied; tables: {}", tables.join(", "))
        })?;
        let (element, field) = match table {
            "damping" => ("", rest),
            _ => rest.rsplit_once('.').ok_or_else(|| {
                format!("'{t}': expected {table}.<element>.<field>, e.g. {table}.NAME.{}", fields[0].0)
            })?,
        };
        if !fields.iter().any(|(f, _)| *f == field) {
            let names: Vec<&str> = fields.iter().map(|(f, _)| *f).collect();
            return Err(format!(
                "'{t}': {table} has no field '{field}' that can be varied; fields: {}",
                names.join(", ")
            ));
        }
        if table != "damping" && element.is_empty() {
            return Err(format!("'{t}': the element's name is empty"));
        }
        Ok(Parameter { table: table.into(), element: element.into(), field: field.into() })
    }

    /// SI unit of the field.
    pub fn unit(&self) -> &'static str {
        FIELDS
            .iter()
            .find(|(t, _)| *t == self.table)
            .and_then(|(_, f)| f.iter().find(|(n, _)| *n == self.field))
            .map_or("", |(_, u)| u)
    }

    /// True for a field that must stay positive (stiffness, inertia); the others may be zero.
    pub fn positive(&self) -> bool {
        matches!(self.field.as_str(), "stiffness" | "inertia" | "ring_inertia")
    }
}

impl std::fmt::Display for Parameter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.table.as_str() {
            "damping" => write!(f, "damping.{}", self.field),
            _ => write!(f, "{}.{}.{}", self.table, self.element, self.field),
        }
    }
}

impl Model {
    /// The value of `p`, SI units (see [`Parameter::unit`]).
    ///
    /// # Errors
    /// A message naming the elements of that table when the element does not exist.
    pub fn parameter(&self, p: &Parameter) -> Result<f64, String> {
        Ok(match (p.table.as_str(), p.field.as_str()) {
            ("inertia", "inertia") => self.inertias[self.find_inertia(p)?].inertia,
            ("inertia", _) => self.inertias[self.find_inertia(p)?].damping,
            ("shaft", "stiffness") => self.shafts[self.find_shaft(p)?].stiffness,
            ("shaft", "damping") => self.shafts[self.find_shaft(p)?].damping,
            ("shaft", "inertia") => self.shafts[self.find_shaft(p)?].own_inertia,
            ("shaft", _) => self.shafts[self.find_shaft(p)?].loss_factor,
            ("damper", field) => {
                let d = &self.dampers[self.find_damper(p)?];
                match field {
                    "ring_inertia" => d.ring_inertia,
                    "stiffness" => d.stiffness,
                    "damping" => d.damping,
                    _ => d.loss_factor,
                }
            }
            _ => self.modal_damping,
        })
    }

    /// Sets `p` to `value` (SI units). A shaft from geometry keeps its geometry consistent: its stiffness
    /// scales the shear modulus, its inertia the density.
    ///
    /// # Errors
    /// As [`Model::parameter`]; a value that is not finite, negative, or zero for a field that must be
    /// positive.
    pub fn set_parameter(&mut self, p: &Parameter, value: f64) -> Result<(), String> {
        if !value.is_finite() || value < 0.0 || (p.positive() && value == 0.0) {
            let want = if p.positive() { "positive" } else { "zero or positive" };
            return Err(format!("{p}: {value} is not {want}"));
        }
        match (p.table.as_str(), p.field.as_str()) {
            ("inertia", "inertia") => {
                let i = self.find_inertia(p)?;
                self.inertias[i].inertia = value;
            }
            ("inertia", _) => {
                let i = self.find_inertia(p)?;
                self.inertias[i].damping = value;
            }
            ("shaft", field) => {
                let i = self.find_shaft(p)?;
                set_shaft(&mut self.shafts[i], field, value);
            }
            ("damper", field) => {
                let i = self.find_damper(p)?;
                let d = &mut self.dampers[i];
                match field {
                    "ring_inertia" => d.ring_inertia = value,
                    "stiffness" => d.stiffness = value,
                    "damping" => d.damping = value,
                    _ => d.loss_factor = value,
                }
            }
            _ => self.modal_damping = value,
        }
        Ok(())
    }

    fn find_inertia(&self, p: &Parameter) -> Result<usize, String> {
        self.inertia_index(&p.element).ok_or_else(|| unknown(p, self.inertias.iter().map(|i| i.name.as_str())))
    }

    fn find_shaft(&self, p: &Parameter) -> Result<usize, String> {
        self.shafts
            .iter()
            .position(|s| s.name == p.element)
            .ok_or_else(|| unknown(p, self.shafts.iter().map(|s| s.name.as_str())))
    }

    fn find_damper(&self, p: &Parameter) -> Result<usize, String> {
        self.dampers
            .iter()
            .position(|d| d.name == p.element)
            .ok_or_else(|| unknown(p, self.dampers.iter().map(|d| d.name.as_str())))
    }
}

fn set_shaft(s: &mut Shaft, field: &str, value: f64) {
    match field {
        "stiffness" => {
            if let Some(g) = &mut s.geometry {
                g.shear_modulus *= value / s.stiffness;
            }
            s.stiffness = value;
        }
        "damping" => s.damping = value,
        "inertia" => {
            if let Some(g) = &mut s.geometry {
                if s.own_inertia > 0.0 {
                    g.density *= value / s.own_inertia;
                }
            }
            s.own_inertia = value;
        }
        _ => s.loss_factor = value,
    }
}

fn unknown<'a>(p: &Parameter, names: impl Iterator<Item = &'a str>) -> String {
    let names: Vec<&str> = names.collect();
    let list = if names.is_empty() { "none".to_string() } else { names.join(", ") };
    format!("{p}: the model has no {} '{}'; it has: {list}", p.table, p.element)
}

/// How a varied parameter spreads, as factors of its value in the model.
#[derive(Clone, Debug, PartialEq)]
pub enum Spread {
    /// `LOW:HIGH`: bounds (calibration) or a uniform range (studies).
    Range {
        /// Lowest factor.
        low: f64,
        /// Highest factor.
        high: f64,
    },
    /// `N(MEAN, SD)`: a normal distribution of the factor.
    Normal {
        /// Mean factor.
        mean: f64,
        /// Standard deviation of the factor.
        sd: f64,
    },
    /// `a,b,c`: these factors.
    List(Vec<f64>),
}

/// One `--vary NAME=SPEC`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variation {
    /// The field.
    pub parameter: Parameter,
    /// Its factors.
    pub spread: Spread,
}

impl Variation {
    /// Reads `NAME=LOW:HIGH`, `NAME=N(MEAN, SD)` or `NAME=a,b,c` (factors of the model's value).
    ///
    /// # Errors
    /// A message for an unknown name (see [`Parameter::parse`]), factors that are not finite and positive,
    /// a range with LOW >= HIGH, a negative standard deviation.
    pub fn parse(text: &str) -> Result<Variation, String> {
        let (name, spec) = text.split_once('=').ok_or_else(|| {
            format!("'{text}': expected NAME=LOW:HIGH (factors), e.g. shaft.coupling.stiffness=0.7:1.3")
        })?;
        let parameter = Parameter::parse(name)?;
        let spec = spec.trim();
        let number = |s: &str| -> Result<f64, String> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v >= 0.0)
                .ok_or_else(|| format!("'{text}': '{}' is not a factor (a number >= 0)", s.trim()))
        };
        let spread = if let Some(inner) = spec.strip_prefix("N(").and_then(|s| s.strip_suffix(')')) {
            let (m, s) = inner.split_once(',').ok_or_else(|| format!("'{text}': expected N(MEAN, SD)"))?;
            Spread::Normal { mean: number(m)?, sd: number(s)? }
        } else if let Some((l, h)) = spec.split_once(':') {
            let (low, high) = (number(l)?, number(h)?);
            if low >= high {
                return Err(format!("'{text}': LOW must be below HIGH, got {low}:{high}"));
            }
            Spread::Range { low, high }
        } else {
            Spread::List(spec.split(',').map(number).collect::<Result<_, _>>()?)
        };
        Ok(Variation { parameter, spread })
    }
}
