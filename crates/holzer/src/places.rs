//! The place catalogue: every quantity an analysis can report, where (`<quantity>@<place>`), in which unit,
//! and how it is read from the DOF amplitudes. Built once from a [`System`]; the forced response, the time
//! domain, the reconstruction and the command line all take their names from here, so a new element type
//! adds its places in one spot.
//!
//! Names: nodes by name (`angle@flywheel`), shafts, dampers and couplings by name (`twist@coupling`), the
//! k-th element of a shaft split into n > 1 segments as `<shaft>/k`, k = 1..n (`torque@crank/3`), a pair of
//! nodes as `<a>-<b>` (`twist@pulley-flywheel`). Every value is in the own speed frame of its node or element.

use serde::{Serialize, Serializer};

use crate::system::{ElementKind, System};

pub use crate::tree::GROUND;

/// A physical quantity an analysis reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Angle of a node, rad.
    Angle,
    /// Speed of a node, rad/s.
    Speed,
    /// Relative angle of an element's ends (first minus second) or of a node pair, rad.
    Twist,
    /// Torque in an element, N m (positive when the first end leads the second).
    Torque,
    /// Shear stress in the most stressed section of a geometric shaft element, Pa.
    Stress,
    /// Mean power dissipated in a damper, W.
    DamperPower,
    /// Torque of a drive on its node, N m.
    Reaction,
    /// External torque applied to a node (engine, source, load), N m.
    Applied,
}

impl Quantity {
    /// Every quantity.
    pub const ALL: [Quantity; 8] = [
        Quantity::Angle,
        Quantity::Speed,
        Quantity::Twist,
        Quantity::Torque,
        Quantity::Stress,
        Quantity::DamperPower,
        Quantity::Reaction,
        Quantity::Applied,
    ];

    /// The name in `<quantity>@<place>`, JSON and CSV: `angle`, `speed`, `twist`, `torque`, `stress`,
    /// `damper_power`, `reaction`, `applied`.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Angle => "angle",
            Quantity::Speed => "speed",
            Quantity::Twist => "twist",
            Quantity::Torque => "torque",
            Quantity::Stress => "stress",
            Quantity::DamperPower => "damper_power",
            Quantity::Reaction => "reaction",
            Quantity::Applied => "applied",
        }
    }

    /// The SI unit of its values.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Angle | Quantity::Twist => "rad",
            Quantity::Speed => "rad/s",
            Quantity::Torque | Quantity::Reaction | Quantity::Applied => "N m",
            Quantity::Stress => "Pa",
            Quantity::DamperPower => "W",
        }
    }

    /// The quantity called `name` (as [`Quantity::name`] prints it).
    pub fn parse(name: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.name() == name)
    }
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Quantity {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// How a place's value follows from the DOF coordinates (reference frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Read {
    /// Node `node` (index into [`System::nodes`]) on DOF `dof`: angle `n x[dof]`, speed `n v[dof]`, or the applied
    /// torque `f[dof] / n`, with `ratio` = n.
    Node {
        /// The node.
        node: usize,
        /// Its DOF.
        dof: usize,
        /// Its speed ratio to the reference.
        ratio: f64,
    },
    /// The relative angle `ratio (x[a] - x[b])` of two DOFs, either of which may be `GROUND`.
    Span {
        /// DOF at the first end.
        a: usize,
        /// DOF at the second end.
        b: usize,
        /// Speed ratio of the frame the twist is read in.
        ratio: f64,
    },
    /// The torque carried by spring `spring` of [`System::springs`] (its ends, stiffness and damping are
    /// there), times `scale`: 1 for torque and damper power, the section factor 16 d_o / (pi (d_o^4 - d_i^4))
    /// (1/m^3) for stress.
    Spring {
        /// Index into [`System::springs`].
        spring: usize,
        /// Factor on the torque.
        scale: f64,
    },
}

/// One named place of one quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    /// What is read.
    pub quantity: Quantity,
    /// Where, as written after the `@`.
    pub at: String,
    /// How.
    pub read: Read,
}

/// Every place of a system, in a fixed order: per node its angle and speed; per spring element (shafts,
/// dampers, couplings, in the element table's order) its twist, then per segment its torque (and stress for
/// a geometric shaft), then a damper's power; then the applied torque at every model inertia.
#[derive(Clone, Debug, PartialEq)]
pub struct Places {
    places: Vec<Place>,
}

impl Places {
    /// The catalogue of `system`. Cost: O(nodes + springs + sections).
    pub fn new(system: &System) -> Places {
        let mut places = Vec::new();
        for (i, n) in system.nodes.iter().enumerate() {
            let read = Read::Node { node: i, dof: n.dof, ratio: n.ratio };
            places.push(Place { quantity: Quantity::Angle, at: n.name.clone(), read });
            places.push(Place { quantity: Quantity::Speed, at: n.name.clone(), read });
        }
        let dof = |node: Option<usize>| node.map_or(GROUND, |i| system.nodes[i].dof);
        for e in system.elements.iter().filter(|e| e.is_spring() && !e.springs.is_empty()) {
            let (first, last) = (&system.springs[e.springs.start], &system.springs[e.springs.end - 1]);
            let read = Read::Span { a: dof(first.nodes[0]), b: dof(last.nodes[1]), ratio: first.ratio };
            places.push(Place { quantity: Quantity::Twist, at: e.name.clone(), read });
            let split = e.springs.len() > 1;
            for spring in e.springs.clone() {
                let segment = system.springs[spring].segment;
                let at = if split { segment_name(&e.name, segment + 1) } else { e.name.clone() };
                let read = Read::Spring { spring, scale: 1.0 };
                places.push(Place { quantity: Quantity::Torque, at: at.clone(), read });
                if let ElementKind::Shaft(shaft) = &e.kind {
                    if let Some(scale) = stress_factor(shaft, segment) {
                        places.push(Place { quantity: Quantity::Stress, at, read: Read::Spring { spring, scale } });
                    }
                }
            }
            if let ElementKind::Damper(_) = e.kind {
                let read = Read::Spring { spring: e.springs.start, scale: 1.0 };
                places.push(Place { quantity: Quantity::DamperPower, at: e.name.clone(), read });
            }
        }
        for (i, n) in system.nodes.iter().enumerate().filter(|(_, n)| n.inertia_index.is_some()) {
            let read = Read::Node { node: i, dof: n.dof, ratio: n.ratio };
            places.push(Place { quantity: Quantity::Applied, at: n.name.clone(), read });
        }
        Places { places }
    }

    /// Every place, in the catalogue's order.
    pub fn iter(&self) -> std::slice::Iter<'_, Place> {
        self.places.iter()
    }

    /// The places of the quantities in `quantities`, in the catalogue's order.
    pub fn of<'a>(&'a self, quantities: &'a [Quantity]) -> impl Iterator<Item = &'a Place> + 'a {
        self.places.iter().filter(move |p| quantities.contains(&p.quantity))
    }

    /// The place of `quantity` at `at`.
    pub fn find(&self, quantity: Quantity, at: &str) -> Option<&Place> {
        self.places.iter().find(|p| p.quantity == quantity && p.at == at)
    }
}

/// `<element>/k`: the k-th (from 1) element of a split shaft.
pub fn segment_name(element: &str, k: usize) -> String {
    format!("{element}/{k}")
}

/// Splits `<name>/<k>` into the name and the text after the last `/`; `None` without a `/`.
pub fn split_segment(text: &str) -> Option<(&str, &str)> {
    text.rsplit_once('/')
}

/// Splits `<quantity>@<place>` into its trimmed parts; `None` without an `@`.
pub fn split_name(text: &str) -> Option<(&str, &str)> {
    text.split_once('@').map(|(q, p)| (q.trim(), p.trim()))
}

/// `<quantity>@<place>`.
pub fn place_name(quantity: Quantity, at: &str) -> String {
    format!("{}@{at}", quantity.name())
}

/// Stress per unit torque in the most stressed section of segment `segment` of a geometric shaft,
/// 16 d_o / (pi (d_o^4 - d_i^4)), 1/m^3; `None` without geometry.
fn stress_factor(shaft: &crate::model::Shaft, segment: usize) -> Option<f64> {
    let g = shaft.geometry.as_ref()?;
    let n = shaft.segments.max(1);
    let l = g.length();
    let (x0, x1) = (l * segment as f64 / n as f64, l * (segment + 1) as f64 / n as f64);
    let mut start = 0.0;
    let mut factor: f64 = 0.0;
    for sec in &g.sections {
        let end = start + sec.length;
        if end.min(x1) - start.max(x0) > 0.0 {
            let d4 = sec.outer_diameter.powi(4) - sec.inner_diameter.powi(4);
            factor = factor.max(16.0 * sec.outer_diameter / (std::f64::consts::PI * d4));
        }
        start = end;
    }
    Some(factor)
}
