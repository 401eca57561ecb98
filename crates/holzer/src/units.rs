//! Physical quantities written with units, converted to SI at the edge.
//!
//! A model file may give a value as a bare number (taken in the SI unit of its quantity) or as a string of a
//! number followed by a unit: `"50 mm"`, `"0.35 kg m^2"`, `"2.5e4 N m/rad"`, `"rad/(N m)"`, `"1200 rpm"`.
//! The unit is parsed into a scale factor and a dimension (exponents of kg, m, s and rad); a unit whose
//! dimension does not match the quantity expected at that place is an error, so `"50 kg"` for a length is
//! rejected rather than silently misread.
//!
//! Grammar of a unit: factors separated by spaces, `*` or `·`; each factor a symbol with an optional exponent
//! (`m^2`, `m2`, `m²`); `/` divides by the *next factor only* (`N m s/rad`, `kg/m^3`); parentheses group
//! (`rad/(N m)`). `rad/N m` therefore means rad·m/N, which no quantity has, and is rejected: write
//! `rad/(N m)`. The angle (`rad`) is kept as a dimension so that a stiffness must say per radian
//! (`N m/rad`, `N m/deg`).

use std::f64::consts::PI;
use std::fmt;

/// rpm to rad/s: multiply a speed in rpm by this (2 pi / 60).
pub const RPM_TO_RAD_S: f64 = 2.0 * PI / 60.0;

/// rad/s to rpm: multiply a speed in rad/s by this (60 / 2 pi).
pub const RAD_S_TO_RPM: f64 = 60.0 / (2.0 * PI);

/// Highest speed holzer accepts, rpm (1e6 rpm: above the fastest turbomachinery by a factor of three); a
/// larger value is a typo or an overflow, and its torques would not be finite.
pub const MAX_SPEED_RPM: f64 = 1e6;

/// Why `rpm` is not a speed holzer accepts (finite, 0 ..= [`MAX_SPEED_RPM`]), or `None` when it is.
pub fn speed_problem(rpm: f64) -> Option<String> {
    if !rpm.is_finite() || rpm < 0.0 {
        Some(format!("a speed must be a finite number >= 0 rpm, got {rpm}"))
    } else if rpm > MAX_SPEED_RPM {
        Some(format!("{} rpm is above the {} rpm that any rotating machine reaches", num(rpm), num(MAX_SPEED_RPM)))
    } else {
        None
    }
}

/// Exponents of kg, m, s, rad and K (a temperature difference).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Dim([i8; 5]);

impl Dim {
    const NONE: Dim = Dim([0, 0, 0, 0, 0]);
    fn mul(self, o: Dim) -> Dim {
        let mut d = self.0;
        for (a, b) in d.iter_mut().zip(o.0) {
            *a += b;
        }
        Dim(d)
    }
    fn pow(self, e: i8) -> Dim {
        Dim(self.0.map(|x| x * e))
    }
}

/// The kind of physical quantity a model field holds; fixes its SI unit and which units are accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// m
    Length,
    /// kg
    Mass,
    /// kg m^2
    Inertia,
    /// N m/rad
    Stiffness,
    /// rad/(N m)
    Compliance,
    /// N m s/rad
    Damping,
    /// N m
    Torque,
    /// rad/s (`rpm` accepted)
    Speed,
    /// Pa (shear or Young's modulus)
    Modulus,
    /// Pa
    Pressure,
    /// kg/m^3
    Density,
    /// s
    Time,
    /// Hz
    Frequency,
    /// rad (`deg` accepted)
    Angle,
    /// rad/s^2 (`rpm/s` accepted)
    AngularAcceleration,
    /// N m s^2/rad^2: the c of a load T = -c w|w|
    QuadraticDrag,
    /// Pa s (dynamic viscosity; `mPa s` accepted)
    Viscosity,
    /// a plain number
    Dimensionless,
    /// N/m (a translational spring: a bearing's radial or axial stiffness)
    LinearStiffness,
    /// N s/m (a translational dashpot)
    LinearDamping,
    /// W (`kW` accepted)
    Power,
    /// A temperature, °C: a bare number is °C, `"80 degC"` or `"353.15 K"` accepted (the one affine
    /// quantity: K is converted with its offset, differences elsewhere are in K)
    Temperature,
    /// W/(m^2 K): a heat transfer coefficient
    HeatTransfer,
    /// m^2
    Area,
    /// m^2/s (`cSt` accepted): a kinematic viscosity
    KinematicViscosity,
    /// N (`kN` accepted)
    Force,
}

impl Quantity {
    fn dim(self) -> Dim {
        match self {
            Quantity::Length => Dim([0, 1, 0, 0, 0]),
            Quantity::Mass => Dim([1, 0, 0, 0, 0]),
            Quantity::Inertia => Dim([1, 2, 0, 0, 0]),
            Quantity::Stiffness => Dim([1, 2, -2, -1, 0]),
            Quantity::Compliance => Dim([-1, -2, 2, 1, 0]),
            Quantity::Damping => Dim([1, 2, -1, -1, 0]),
            Quantity::Torque => Dim([1, 2, -2, 0, 0]),
            Quantity::Speed => Dim([0, 0, -1, 1, 0]),
            Quantity::Modulus | Quantity::Pressure => Dim([1, -1, -2, 0, 0]),
            Quantity::Density => Dim([1, -3, 0, 0, 0]),
            Quantity::Time => Dim([0, 0, 1, 0, 0]),
            Quantity::Frequency => Dim([0, 0, -1, 0, 0]),
            Quantity::Angle => Dim([0, 0, 0, 1, 0]),
            Quantity::AngularAcceleration => Dim([0, 0, -2, 1, 0]),
            Quantity::QuadraticDrag => Dim([1, 2, 0, -2, 0]),
            Quantity::Viscosity => Dim([1, -1, -1, 0, 0]),
            Quantity::Dimensionless => Dim::NONE,
            Quantity::LinearStiffness => Dim([1, 0, -2, 0, 0]),
            Quantity::LinearDamping => Dim([1, 0, -1, 0, 0]),
            Quantity::Power => Dim([1, 2, -3, 0, 0]),
            Quantity::Temperature => Dim([0, 0, 0, 0, 1]),
            Quantity::HeatTransfer => Dim([1, 0, -3, 0, -1]),
            Quantity::Area => Dim([0, 2, 0, 0, 0]),
            Quantity::KinematicViscosity => Dim([0, 2, -1, 0, 0]),
            Quantity::Force => Dim([1, 1, -2, 0, 0]),
        }
    }

    /// Name of the quantity, for messages ("a length").
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Length => "a length",
            Quantity::Mass => "a mass",
            Quantity::Inertia => "a mass moment of inertia",
            Quantity::Stiffness => "a torsional stiffness",
            Quantity::Compliance => "a torsional compliance",
            Quantity::Damping => "a torsional damping coefficient",
            Quantity::Torque => "a torque",
            Quantity::Speed => "a rotational speed",
            Quantity::Modulus => "a modulus",
            Quantity::Pressure => "a pressure",
            Quantity::Density => "a density",
            Quantity::Time => "a time",
            Quantity::Frequency => "a frequency",
            Quantity::Angle => "an angle",
            Quantity::AngularAcceleration => "an angular acceleration",
            Quantity::QuadraticDrag => "a quadratic drag coefficient",
            Quantity::Viscosity => "a dynamic viscosity",
            Quantity::Dimensionless => "a plain number",
            Quantity::LinearStiffness => "a translational stiffness",
            Quantity::LinearDamping => "a translational damping coefficient",
            Quantity::Power => "a power",
            Quantity::Temperature => "a temperature",
            Quantity::HeatTransfer => "a heat transfer coefficient",
            Quantity::Area => "an area",
            Quantity::KinematicViscosity => "a kinematic viscosity",
            Quantity::Force => "a force",
        }
    }

    /// The SI unit a bare number is taken in.
    pub fn si_unit(self) -> &'static str {
        match self {
            Quantity::Length => "m",
            Quantity::Mass => "kg",
            Quantity::Inertia => "kg m^2",
            Quantity::Stiffness => "N m/rad",
            Quantity::Compliance => "rad/(N m)",
            Quantity::Damping => "N m s/rad",
            Quantity::Torque => "N m",
            Quantity::Speed => "rad/s",
            Quantity::Modulus | Quantity::Pressure => "Pa",
            Quantity::Density => "kg/m^3",
            Quantity::Time => "s",
            Quantity::Frequency => "Hz",
            Quantity::Angle => "rad",
            Quantity::AngularAcceleration => "rad/s^2",
            Quantity::QuadraticDrag => "N m s^2/rad^2",
            Quantity::Viscosity => "Pa s",
            Quantity::Dimensionless => "",
            Quantity::LinearStiffness => "N/m",
            Quantity::LinearDamping => "N s/m",
            Quantity::Power => "W",
            Quantity::Temperature => "degC",
            Quantity::HeatTransfer => "W/(m^2 K)",
            Quantity::Area => "m^2",
            Quantity::KinematicViscosity => "m^2/s",
            Quantity::Force => "N",
        }
    }

    /// Examples of accepted units, for messages.
    pub fn examples(self) -> &'static str {
        match self {
            Quantity::Length => "\"50 mm\", \"0.5 m\", \"2 in\"",
            Quantity::Mass => "\"1.9 kg\", \"450 g\"",
            Quantity::Inertia => "\"0.35 kg m^2\", \"120 kg cm^2\"",
            Quantity::Stiffness => "\"2.5e4 N m/rad\", \"25 kN m/rad\", \"400 N m/deg\"",
            Quantity::Compliance => "\"4e-5 rad/(N m)\", \"0.04 rad/(kN m)\"",
            Quantity::Damping => "\"10 N m s/rad\"",
            Quantity::Torque => "\"270 N m\", \"1.2 kN m\"",
            Quantity::Speed => "\"1200 rpm\", \"125.7 rad/s\"",
            Quantity::Modulus => "\"80 GPa\", \"8e4 N/mm^2\"",
            Quantity::Pressure => "\"1 bar\", \"12 MPa\"",
            Quantity::Density => "\"7850 kg/m^3\", \"7.85 g/cm^3\"",
            Quantity::Time => "\"3 us\", \"10 ms\"",
            Quantity::Frequency => "\"50 Hz\"",
            Quantity::Angle => "\"90 deg\", \"1.57 rad\"",
            Quantity::AngularAcceleration => "\"100 rpm/s\", \"10 rad/s^2\"",
            Quantity::QuadraticDrag => "\"0.002 N m s^2/rad^2\"",
            Quantity::Viscosity => "\"0.01 Pa s\", \"10 mPa s\"",
            Quantity::Dimensionless => "\"3.2\"",
            Quantity::LinearStiffness => "\"1e9 N/m\", \"500 kN/mm\"",
            Quantity::LinearDamping => "\"2000 N s/m\"",
            Quantity::Power => "\"620 W\", \"0.62 kW\"",
            Quantity::Temperature => "\"80 degC\", \"353.15 K\" (a bare number is degC)",
            Quantity::HeatTransfer => "\"60 W/(m^2 K)\"",
            Quantity::Area => "\"0.05 m^2\", \"500 cm^2\"",
            Quantity::KinematicViscosity => "\"60000 cSt\", \"0.06 m^2/s\"",
            Quantity::Force => "\"2.4 kN\", \"350 N\"",
        }
    }
}

/// Why a value with a unit could not be read.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitError {
    /// No number at the start of the string.
    NoNumber(String),
    /// A symbol that is not a known unit.
    UnknownUnit(String),
    /// The unit expression does not parse.
    Malformed(String),
    /// A unit of another kind of quantity.
    WrongKind { unit: String, expected: Quantity },
    /// A string with a number but no unit, for a quantity that has one.
    MissingUnit { expected: Quantity },
    /// NaN or infinite.
    NotFinite,
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitError::NoNumber(s) => write!(f, "'{s}' does not start with a number"),
            UnitError::UnknownUnit(u) => write!(f, "unknown unit '{u}'"),
            UnitError::Malformed(s) => write!(f, "cannot read the unit '{s}'"),
            UnitError::WrongKind { unit, expected } => {
                write!(f, "'{unit}' is not a unit of {}; expected e.g. {}", expected.name(), expected.examples())
            }
            UnitError::MissingUnit { expected } => write!(
                f,
                "a string needs a unit of {} (e.g. {}); or give a bare number in {}",
                expected.name(),
                expected.examples(),
                expected.si_unit()
            ),
            UnitError::NotFinite => write!(f, "the value is not a finite number"),
        }
    }
}

impl std::error::Error for UnitError {}

/// Scale to SI and dimension of one unit symbol. Prefixes are listed, not derived, so that `min`, `Nm` and
/// `nm` cannot be confused.
fn symbol(s: &str) -> Option<(f64, Dim)> {
    const KG: Dim = Dim([1, 0, 0, 0, 0]);
    const M: Dim = Dim([0, 1, 0, 0, 0]);
    const S: Dim = Dim([0, 0, 1, 0, 0]);
    const RAD: Dim = Dim([0, 0, 0, 1, 0]);
    const N: Dim = Dim([1, 1, -2, 0, 0]);
    const NM: Dim = Dim([1, 2, -2, 0, 0]);
    const PA: Dim = Dim([1, -1, -2, 0, 0]);
    const HZ: Dim = Dim([0, 0, -1, 0, 0]);
    const W: Dim = Dim([1, 2, -3, 0, 0]);
    const K: Dim = Dim([0, 0, 0, 0, 1]);
    const CST: Dim = Dim([0, 2, -1, 0, 0]);
    let r = match s {
        "kg" => (1.0, KG),
        "g" => (1e-3, KG),
        "t" => (1e3, KG),
        "m" => (1.0, M),
        "km" => (1e3, M),
        "dm" => (0.1, M),
        "cm" => (1e-2, M),
        "mm" => (1e-3, M),
        "um" | "µm" | "μm" => (1e-6, M),
        "in" => (0.0254, M),
        "ft" => (0.3048, M),
        "s" => (1.0, S),
        "ms" => (1e-3, S),
        "us" | "µs" | "μs" => (1e-6, S),
        "ns" => (1e-9, S),
        "min" => (60.0, S),
        "h" => (3600.0, S),
        "rad" => (1.0, RAD),
        "mrad" => (1e-3, RAD),
        "urad" | "µrad" | "μrad" => (1e-6, RAD),
        "deg" | "°" => (PI / 180.0, RAD),
        "rev" => (2.0 * PI, RAD),
        "rpm" => (2.0 * PI / 60.0, RAD.mul(S.pow(-1))),
        "N" => (1.0, N),
        "daN" => (10.0, N),
        "kN" => (1e3, N),
        "MN" => (1e6, N),
        "Nm" => (1.0, NM),
        "kNm" => (1e3, NM),
        "MNm" => (1e6, NM),
        "Nmm" => (1e-3, NM),
        "Nms" => (1.0, NM.mul(S)),
        "J" => (1.0, NM),
        "kJ" => (1e3, NM),
        "W" => (1.0, W),
        "kW" => (1e3, W),
        "MW" => (1e6, W),
        "Pa" => (1.0, PA),
        "kPa" => (1e3, PA),
        "MPa" => (1e6, PA),
        "GPa" => (1e9, PA),
        "mPa" => (1e-3, PA),
        "cP" => (1e-3, PA.mul(S)),
        "bar" => (1e5, PA),
        "mbar" => (1e2, PA),
        "Hz" => (1.0, HZ),
        "kHz" => (1e3, HZ),
        "K" => (1.0, K),
        "degC" | "°C" => (1.0, K),
        "cSt" => (1e-6, CST),
        "St" => (1e-4, CST),
        _ => return None,
    };
    Some(r)
}

struct UnitParser<'a> {
    chars: Vec<char>,
    pos: usize,
    text: &'a str,
}

impl UnitParser<'_> {
    fn skip_ws(&mut self) {
        while self.pos < self.chars.len() && self.chars[self.pos].is_whitespace() {
            self.pos += 1;
        }
    }
    fn peek(&self) -> Option<char> {
        self.chars.get(self.pos).copied()
    }
    fn malformed(&self) -> UnitError {
        UnitError::Malformed(self.text.to_string())
    }

    /// product := factor ((sep | '/') factor)*
    fn product(&mut self) -> Result<(f64, Dim), UnitError> {
        let (mut scale, mut dim) = self.factor()?;
        loop {
            self.skip_ws();
            match self.peek() {
                None | Some(')') => return Ok((scale, dim)),
                Some('/') => {
                    self.pos += 1;
                    self.skip_ws();
                    let (s, d) = self.factor()?;
                    scale /= s;
                    dim = dim.mul(d.pow(-1));
                }
                Some('*') | Some('·') => {
                    self.pos += 1;
                    self.skip_ws();
                    let (s, d) = self.factor()?;
                    scale *= s;
                    dim = dim.mul(d);
                }
                Some(_) => {
                    let (s, d) = self.factor()?;
                    scale *= s;
                    dim = dim.mul(d);
                }
            }
        }
    }

    /// factor := (symbol | '(' product ')') exponent?
    fn factor(&mut self) -> Result<(f64, Dim), UnitError> {
        self.skip_ws();
        let (scale, dim) = if self.peek() == Some('(') {
            self.pos += 1;
            let r = self.product()?;
            self.skip_ws();
            if self.peek() != Some(')') {
                return Err(self.malformed());
            }
            self.pos += 1;
            r
        } else {
            let start = self.pos;
            while let Some(c) = self.peek() {
                if c.is_alphabetic() || c == 'µ' || c == '°' {
                    self.pos += 1;
                } else {
                    break;
                }
            }
            if start == self.pos {
                return Err(self.malformed());
            }
            let sym: String = self.chars[start..self.pos].iter().collect();
            symbol(&sym).ok_or(UnitError::UnknownUnit(sym))?
        };
        let e = self.exponent()?;
        Ok((scale.powi(e as i32), dim.pow(e)))
    }

    fn exponent(&mut self) -> Result<i8, UnitError> {
        match self.peek() {
            Some('²') => {
                self.pos += 1;
                Ok(2)
            }
            Some('³') => {
                self.pos += 1;
                Ok(3)
            }
            Some('^') => {
                self.pos += 1;
                self.integer().ok_or_else(|| self.malformed())
            }
            Some(c) if c.is_ascii_digit() || c == '-' => self.integer().ok_or_else(|| self.malformed()),
            _ => Ok(1),
        }
    }

    fn integer(&mut self) -> Option<i8> {
        let start = self.pos;
        if self.peek() == Some('-') {
            self.pos += 1;
        }
        while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
            self.pos += 1;
        }
        let s: String = self.chars[start..self.pos].iter().collect();
        s.parse().ok()
    }
}

fn parse_unit(text: &str) -> Result<(f64, Dim), UnitError> {
    let mut p = UnitParser { chars: text.chars().collect(), pos: 0, text };
    let r = p.product()?;
    p.skip_ws();
    if p.pos != p.chars.len() {
        return Err(p.malformed());
    }
    Ok(r)
}

/// Split `"50 mm"` into the number and the rest.
fn split_number(text: &str) -> Result<(f64, &str), UnitError> {
    let t = text.trim();
    let bytes = t.as_bytes();
    let mut end = 0;
    let mut seen_digit = false;
    if end < bytes.len() && (bytes[end] == b'+' || bytes[end] == b'-') {
        end += 1;
    }
    while end < bytes.len() && (bytes[end].is_ascii_digit() || bytes[end] == b'.' || bytes[end] == b'_') {
        seen_digit |= bytes[end].is_ascii_digit();
        end += 1;
    }
    if !seen_digit {
        return Err(UnitError::NoNumber(text.to_string()));
    }
    // An exponent only if digits follow the 'e', so that "5 e" or "3 ex" are not misread.
    if end < bytes.len() && (bytes[end] == b'e' || bytes[end] == b'E') {
        let mut k = end + 1;
        if k < bytes.len() && (bytes[k] == b'+' || bytes[k] == b'-') {
            k += 1;
        }
        if k < bytes.len() && bytes[k].is_ascii_digit() {
            while k < bytes.len() && bytes[k].is_ascii_digit() {
                k += 1;
            }
            end = k;
        }
    }
    let num: String = t[..end].chars().filter(|&c| c != '_').collect();
    let v: f64 = num.parse().map_err(|_| UnitError::NoNumber(text.to_string()))?;
    Ok((v, t[end..].trim()))
}

/// Converts a string such as `"50 mm"` to the SI value of `expected` (here 0.05).
///
/// # Errors
/// [`UnitError`] when the string has no number, an unknown or malformed unit, a unit of another kind, or
/// no unit where the quantity has one.
///
/// ```
/// use holzer::units::{parse_quantity, Quantity};
/// assert_eq!(parse_quantity("50 mm", Quantity::Length).unwrap(), 0.05);
/// assert!((parse_quantity("1200 rpm", Quantity::Speed).unwrap() - 125.66370614359172).abs() < 1e-12);
/// assert!(parse_quantity("50 kg", Quantity::Length).is_err());
/// ```
pub fn parse_quantity(text: &str, expected: Quantity) -> Result<f64, UnitError> {
    let (value, unit) = split_number(text)?;
    let si = if expected == Quantity::Temperature {
        // The one affine unit: degC as written, K shifted; a bare number is degC (as in every catalogue).
        match unit {
            "" | "degC" | "°C" => value,
            "K" => value - 273.15,
            _ => return Err(UnitError::WrongKind { unit: unit.to_string(), expected }),
        }
    } else if unit.is_empty() {
        if expected.dim() != Dim::NONE {
            return Err(UnitError::MissingUnit { expected });
        }
        value
    } else {
        let (scale, dim) = parse_unit(unit)?;
        if dim != expected.dim() {
            return Err(UnitError::WrongKind { unit: unit.to_string(), expected });
        }
        value * scale
    };
    if !si.is_finite() {
        return Err(UnitError::NotFinite);
    }
    Ok(si)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn converts_the_units_of_the_contract() {
        let cases = [
            ("50 mm", Quantity::Length, 0.05),
            ("0.5 m", Quantity::Length, 0.5),
            ("80 GPa", Quantity::Modulus, 80e9),
            ("0.35 kg m^2", Quantity::Inertia, 0.35),
            ("2.5e4 N m/rad", Quantity::Stiffness, 2.5e4),
            ("1200 rpm", Quantity::Speed, 1200.0 * 2.0 * PI / 60.0),
            ("8000 kg/m^3", Quantity::Density, 8000.0),
            ("4e-5 rad/(N m)", Quantity::Compliance, 4e-5),
            ("4e-5 rad/Nm", Quantity::Compliance, 4e-5),
            ("10 N m s/rad", Quantity::Damping, 10.0),
            ("10 Nms/rad", Quantity::Damping, 10.0),
            ("120 kg cm^2", Quantity::Inertia, 0.012),
            ("1 kg mm²", Quantity::Inertia, 1e-6),
            ("8e4 N/mm^2", Quantity::Modulus, 8e10),
            ("7.85 g/cm^3", Quantity::Density, 7850.0),
            ("3 us", Quantity::Time, 3e-6),
            ("25 kN m/rad", Quantity::Stiffness, 25e3),
            ("1 N m/deg", Quantity::Stiffness, 180.0 / PI),
            ("3.2", Quantity::Dimensionless, 3.2),
            ("-1.5e-3 m", Quantity::Length, -1.5e-3),
            ("1 kg*m^2", Quantity::Inertia, 1.0),
            ("0.62 kW", Quantity::Power, 620.0),
            ("60 W/(m^2 K)", Quantity::HeatTransfer, 60.0),
            ("500 cm^2", Quantity::Area, 0.05),
            ("60000 cSt", Quantity::KinematicViscosity, 0.06),
            ("2.4 kN", Quantity::Force, 2400.0),
            ("80 degC", Quantity::Temperature, 80.0),
            ("80 °C", Quantity::Temperature, 80.0),
            ("80", Quantity::Temperature, 80.0),
            ("353.15 K", Quantity::Temperature, 80.0),
        ];
        for (text, q, want) in cases {
            let got = parse_quantity(text, q).unwrap_or_else(|e| panic!("{text}: {e}"));
            assert_relative_eq!(got, want, max_relative = 1e-14);
        }
    }

    #[test]
    fn rejects_wrong_unknown_and_missing_units() {
        assert!(matches!(parse_quantity("50 kg", Quantity::Length), Err(UnitError::WrongKind { .. })));
        assert!(matches!(parse_quantity("50 furlong", Quantity::Length), Err(UnitError::UnknownUnit(_))));
        assert!(matches!(parse_quantity("50", Quantity::Length), Err(UnitError::MissingUnit { .. })));
        assert!(matches!(parse_quantity("mm", Quantity::Length), Err(UnitError::NoNumber(_))));
        // Stiffness must be per angle; `N m` alone is a torque.
        assert!(matches!(parse_quantity("100 N m", Quantity::Stiffness), Err(UnitError::WrongKind { .. })));
        // `/` binds to the next factor only: `rad/N m` is rad m / N, not a compliance.
        assert!(parse_quantity("1 rad/N m", Quantity::Compliance).is_err());
        assert!(matches!(parse_quantity("1e999 m", Quantity::Length), Err(UnitError::NotFinite)));
        assert!(parse_quantity("1 (m", Quantity::Length).is_err());
        // A temperature is degC or K, nothing else; K alone is not a plain number.
        assert!(parse_quantity("80 degF", Quantity::Temperature).is_err());
        assert!(parse_quantity("80 W", Quantity::Temperature).is_err());
        assert!(parse_quantity("3 K", Quantity::Dimensionless).is_err());
        assert!(matches!(parse_quantity("60 W/m^2", Quantity::HeatTransfer), Err(UnitError::WrongKind { .. })));
    }
}

/// Shortest readable form of a number for messages: `0.001`, `12.5`, `1.000e12`.
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) {
        format!("{x:.3e}")
    } else {
        let s = format!("{x:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}
