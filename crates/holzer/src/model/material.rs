//! Named materials for geometric shafts. Values are typical room-temperature handbook values; give
//! `shear_modulus` and `density` (or a `[[material]]` entry) where a design needs its own.

/// Shear modulus and density of a shaft material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Density, kg/m^3.
    pub density: f64,
}

/// The built-in materials: (name, shear modulus Pa, density kg/m^3).
pub const BUILT_IN: &[(&str, f64, f64)] = &[
    ("steel", 80.0e9, 7850.0),
    ("stainless_steel", 77.0e9, 7900.0),
    ("cast_iron", 41.0e9, 7200.0),
    ("ductile_iron", 65.0e9, 7100.0),
    ("aluminium", 26.0e9, 2700.0),
    ("aluminum", 26.0e9, 2700.0),
    ("titanium", 44.0e9, 4430.0),
    ("bronze", 44.0e9, 8800.0),
];

/// The built-in material called `name`.
pub fn built_in(name: &str) -> Option<Material> {
    BUILT_IN.iter().find(|(n, _, _)| *n == name).map(|&(_, g, rho)| Material { shear_modulus: g, density: rho })
}
