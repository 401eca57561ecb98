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

/// The elastic constants a beam needs: E, G and density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Density, kg/m^3.
    pub density: f64,
}

impl Elastic {
    /// Poisson's ratio E / (2 G) - 1.
    pub fn poisson_ratio(&self) -> f64 {
        self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0
    }
}

/// Young's modulus of the built-in materials, Pa: room-temperature handbook values (steel 210 GPa for
/// forged crankshaft steels such as 42CrMo4; grey cast iron 100 GPa; ductile iron 169 GPa; aluminium
/// 70 GPa; titanium 114 GPa; bronze 110 GPa; stainless 193 GPa). Each gives a Poisson's ratio
/// E / 2G - 1 between 0.22 (grey iron) and 0.35 (aluminium) with the shear moduli of [`BUILT_IN`].
pub const BUILT_IN_YOUNGS: &[(&str, f64)] = &[
    ("steel", 210.0e9),
    ("stainless_steel", 193.0e9),
    ("cast_iron", 100.0e9),
    ("ductile_iron", 169.0e9),
    ("aluminium", 70.0e9),
    ("aluminum", 70.0e9),
    ("titanium", 114.0e9),
    ("bronze", 110.0e9),
];

/// The built-in material called `name` with its Young's modulus.
pub fn built_in_elastic(name: &str) -> Option<Elastic> {
    let m = built_in(name)?;
    let e = BUILT_IN_YOUNGS.iter().find(|(n, _)| *n == name)?.1;
    Some(Elastic { youngs_modulus: e, shear_modulus: m.shear_modulus, density: m.density })
}
