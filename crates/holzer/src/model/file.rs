//! The model file as written: serde structs that keep the source span of every value, so that validation can
//! point at the line and column of what is wrong. Nothing here is checked beyond its TOML type; see
//! [`super::validate`].

use serde::Deserialize;
use toml::Spanned;

/// A value that may be a bare number (SI) or a string with a unit.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum RawValue {
    Number(f64),
    Text(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawModel {
    pub title: Option<Spanned<String>>,
    #[serde(default)]
    pub inertia: Vec<Spanned<RawInertia>>,
    #[serde(default)]
    pub shaft: Vec<Spanned<RawShaft>>,
    #[serde(default)]
    pub gear: Vec<Spanned<RawGear>>,
    #[serde(default)]
    pub material: Vec<Spanned<RawMaterial>>,
    pub analysis: Option<Spanned<RawAnalysis>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInertia {
    pub name: Option<Spanned<String>>,
    pub inertia: Option<Spanned<RawValue>>,
    pub damping: Option<Spanned<RawValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawShaft {
    pub name: Option<Spanned<String>>,
    pub between: Option<Spanned<Vec<Spanned<String>>>>,
    pub stiffness: Option<Spanned<RawValue>>,
    pub compliance: Option<Spanned<RawValue>>,
    pub damping: Option<Spanned<RawValue>>,
    /// Own inertia of a shaft given by stiffness or compliance, kg m^2.
    pub inertia: Option<Spanned<RawValue>>,
    pub material: Option<Spanned<String>>,
    pub shear_modulus: Option<Spanned<RawValue>>,
    pub density: Option<Spanned<RawValue>>,
    pub sections: Option<Spanned<Vec<Spanned<RawSection>>>>,
    pub segments: Option<Spanned<i64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSection {
    pub length: Option<Spanned<RawValue>>,
    pub outer_diameter: Option<Spanned<RawValue>>,
    pub inner_diameter: Option<Spanned<RawValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGear {
    pub name: Option<Spanned<String>>,
    pub between: Option<Spanned<Vec<Spanned<String>>>>,
    pub ratio: Option<Spanned<RawValue>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMaterial {
    pub name: Option<Spanned<String>>,
    pub shear_modulus: Option<Spanned<RawValue>>,
    pub density: Option<Spanned<RawValue>>,
}

/// `orders = [1, 2, 4.5]` or `orders = "0.5:12:0.5"`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum RawOrders {
    List(Vec<f64>),
    Range(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAnalysis {
    pub orders: Option<Spanned<RawOrders>>,
    pub speed_range: Option<Spanned<Vec<Spanned<RawValue>>>>,
    pub reference: Option<Spanned<String>>,
}
