//! `[crankshaft]`: the crankshaft from its geometry, as a spatial frame of Timoshenko beams
//! ([`Crankshaft::frame`]) and as the torsional chain it implies ([`chain`]).
//!
//! The frame (after `../shared/notes/cranktrain.md` section 1.2; Okamura et al. 1995 and Lei et al. 2006
//! use the same jointed-beam idealisation): x is the crank axis, from the front (nose) to the rear
//! (flange). Each main journal is a beam on the axis, each crank pin a beam parallel to it at the throw
//! radius, and each web a radial beam of rectangular section (thickness along x, width tangential) at the
//! web's mid-plane, from the axis to the pin. Journal and pin beams run from web mid-plane to web
//! mid-plane, so a throw's pitch is journal length + pin length + two web thicknesses.
//!
//! **Rigid zones.** Where a web meets a journal or a pin, the material is far stiffer than a slender beam:
//! the web's elastic part starts `rigid_zone x D_j / 2` from the axis and ends `rigid_zone x D_p / 2`
//! before the pin axis, joined to the journal and pin nodes by rigid links (the rigid end zones of frame
//! analysis, e.g. the "end offsets" of beam-column joints with a rigid-zone factor of 0 .. 1). The
//! factor is the knob to calibrate against an FE or a measured throw stiffness. The default 0.5 gives,
//! for the notes' section 1.3 throw, 0.754 MN m/rad with every journal on its bearing (0.678 free, where
//! the notes' independent frame gives 0.678), beside Carter's 0.745 and Ker Wilson's 0.636: the
//! formulas themselves spread by 20 %, so no default is better than a calibration.
//!
//! Main bearings are linear radial springs at the journal centres, the thrust bearing an axial spring at
//! one journal; the hydrodynamic bearings of [`crate::model::bearing`] replace them in the time domain.

mod attach;
pub mod chain;
mod input;

pub(in crate::model) use attach::{crank_and_chain, unused_bodies};
pub(in crate::model) use input::crankshaft;
pub(crate) use input::RawCrankshaft;

use crate::frame::{Beam, BeamSection, DofSpring, Frame};
use crate::model::material::Elastic;

/// Geometry of one throw: its crank pin and its two webs, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Throw {
    /// Pin diameter D_p, m.
    pub pin_diameter: f64,
    /// Pin bore d_p, m (0 for solid).
    pub pin_bore: f64,
    /// Pin length l_p between the webs, m.
    pub pin_length: f64,
    /// Web thickness h (along the axis), m.
    pub web_thickness: f64,
    /// Web width w (tangential), m.
    pub web_width: f64,
    /// Throw (crank) radius R, m.
    pub radius: f64,
    /// Angle of the pin in the crank frame, rad (the direction of throw 1 at 0 is the +y axis, positive
    /// in the direction of rotation, about +x).
    pub angle: f64,
}

/// A counterweight: a point mass on a web.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Counterweight {
    /// The web, from 0: web 2k is throw k's front web, 2k + 1 its rear web.
    pub web: usize,
    /// Mass, kg.
    pub mass: f64,
    /// Radius of its centre of gravity, m.
    pub radius: f64,
    /// Angle of its centre of gravity in the crank frame, rad.
    pub angle: f64,
}

/// Mass properties of a body bolted to the crank's front or rear: the rocking and lateral motion the
/// frame gives it (its polar inertia is the `[[inertia]]`'s own).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Attachment {
    /// Mass, kg.
    pub mass: f64,
    /// Mass moment about a diameter, kg m^2.
    pub tilt_inertia: f64,
}

/// A crankshaft from geometry, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Crankshaft {
    /// Name; its nodes are `<name>:journal<k>` and `<name>:pin<k>` (k from 1).
    pub name: String,
    /// Material.
    pub material: Elastic,
    /// Main journal diameter D_j, m.
    pub journal_diameter: f64,
    /// Main journal bore d_j, m (0 for solid).
    pub journal_bore: f64,
    /// Main journal length l_j, m (each journal, the end ones included).
    pub journal_length: f64,
    /// The throws, front to rear.
    pub throws: Vec<Throw>,
    /// Counterweights.
    pub counterweights: Vec<Counterweight>,
    /// The `[[inertia]]` bolted to the nose (index into `Model::inertias`).
    pub front: usize,
    /// The `[[inertia]]` bolted to the flange.
    pub rear: usize,
    /// Lateral mass and rocking inertia of the front and rear bodies.
    pub attachments: [Attachment; 2],
    /// Beam elements per part (half journal, web, half pin).
    pub elements_per_part: usize,
    /// Rigid-zone factor of the webs, 0 .. 1 (see the module documentation).
    pub rigid_zone: f64,
    /// Radial stiffness of each main bearing, N/m.
    pub bearing_stiffness: f64,
    /// Radial damping of each main bearing, N s/m.
    pub bearing_damping: f64,
    /// The journal with the thrust bearing, from 0.
    pub thrust_journal: usize,
    /// Axial stiffness of the thrust bearing, N/m.
    pub thrust_stiffness: f64,
    /// Axial damping of the thrust bearing, N s/m.
    pub thrust_damping: f64,
    /// Hysteretic loss factor of the crank's material (the chain's shafts get it).
    pub loss_factor: f64,
    /// Name of the main bearing at each journal: the `[[main_bearing]]` there, else `mb<k>`.
    pub bearing_names: Vec<String>,
    /// Where it is written in the model file.
    pub span: Option<std::ops::Range<usize>>,
}

/// Frame DOFs are 6 per node; these name them.
pub const AXIAL: usize = 0;
/// Rotation about the crank axis.
pub const TWIST: usize = 3;

/// Which torsional-chain point a frame node's mass lumps to: 0 front, 2j + 1 journal j, 2k + 2 pin k,
/// 2n + 2 rear (n throws).
pub type ChainPoint = usize;

/// The frame of a crankshaft with the indices that name its parts.
#[derive(Clone, Debug)]
pub struct CrankFrame {
    /// The frame (bearings and thrust included as springs to the ground).
    pub frame: Frame,
    /// Frame node at the nose (front body).
    pub front: usize,
    /// Frame node at the flange (rear body).
    pub rear: usize,
    /// Journal centre nodes, front to rear (n + 1).
    pub journals: Vec<usize>,
    /// Pin centre nodes (n).
    pub pins: Vec<usize>,
    /// Chain point of each frame node (front and rear nodes lump to the end journals: the bodies there
    /// are the user's inertias).
    pub lump: Vec<ChainPoint>,
    /// Chain segment of each beam: segment s joins chain points s and s + 1.
    pub segment: Vec<usize>,
}

impl Crankshaft {
    /// Number of throws.
    pub fn throw_count(&self) -> usize {
        self.throws.len()
    }

    /// Names of the torsional-chain points: front body, journal 1, pin 1, journal 2, ..., rear body.
    pub fn point_names(&self, front: &str, rear: &str) -> Vec<String> {
        let mut out = vec![front.to_string()];
        for k in 0..self.throws.len() {
            out.push(self.journal_name(k));
            out.push(self.pin_name(k));
        }
        out.push(self.journal_name(self.throws.len()));
        out.push(rear.to_string());
        out
    }

    /// `<name>:journal<k+1>`.
    pub fn journal_name(&self, k: usize) -> String {
        format!("{}:journal{}", self.name, k + 1)
    }

    /// `<name>:pin<k+1>`.
    pub fn pin_name(&self, k: usize) -> String {
        format!("{}:pin{}", self.name, k + 1)
    }

    /// Names of the chain's shafts, segment by segment: `<name>:front`, `<name>:throw<k>a` (journal k to
    /// pin k), `<name>:throw<k>b` (pin k to journal k + 1), `<name>:rear`.
    pub fn segment_names(&self) -> Vec<String> {
        let mut out = vec![format!("{}:front", self.name)];
        for k in 1..=self.throws.len() {
            out.push(format!("{}:throw{k}a", self.name));
            out.push(format!("{}:throw{k}b", self.name));
        }
        out.push(format!("{}:rear", self.name));
        out
    }

    fn journal_section(&self) -> BeamSection {
        let m = self.material;
        BeamSection::circle(m.youngs_modulus, m.shear_modulus, m.density, self.journal_diameter, self.journal_bore)
    }

    /// The spatial frame, without the bodies at the ends (their lateral mass and rocking are added by
    /// [`CrankFrame::attach`]) and without con-rod masses.
    pub fn frame(&self) -> CrankFrame {
        let mut b =
            Builder { f: Frame::default(), lump: Vec::new(), segment: Vec::new(), e: self.elements_per_part.max(1) };
        let (lj, n) = (self.journal_length, self.throws.len());
        let journal = self.journal_section();
        let front = b.node([0.0; 3], 1);
        let mut journals = Vec::new();
        let mut pins = Vec::new();
        let mut web_axes = Vec::new();
        let centre = b.node([lj / 2.0, 0.0, 0.0], 1);
        b.line(front, centre, journal, 0, 1);
        journals.push(centre);
        let mut x = lj / 2.0;
        let mut last = centre;
        for (k, t) in self.throws.iter().enumerate() {
            let m = self.material;
            let pin = BeamSection::circle(m.youngs_modulus, m.shear_modulus, m.density, t.pin_diameter, t.pin_bore);
            // Webs: depth along the axis (local y, the x-y plane holds the axis) and width tangential.
            let web =
                BeamSection::rectangle(m.youngs_modulus, m.shear_modulus, m.density, t.web_thickness, t.web_width);
            let (jp, pp) = (2 * k + 1, 2 * k + 2);
            let er = [0.0, t.angle.cos(), t.angle.sin()];
            let at = |x: f64, r: f64| [x, r * er[1], r * er[2]];
            let xa = x + lj / 2.0 + t.web_thickness / 2.0;
            let xb = xa + t.web_thickness + t.pin_length;
            let wa = b.node(at(xa, 0.0), jp);
            web_axes.push(wa);
            b.line(last, wa, journal, 2 * k + 1, jp);
            let pa = b.node(at(xa, t.radius), pp);
            b.web(
                wa,
                pa,
                web,
                er,
                self.rigid_zone * self.journal_diameter / 2.0,
                self.rigid_zone * t.pin_diameter / 2.0,
                2 * k + 1,
                pp,
            );
            let pc = b.node(at((xa + xb) / 2.0, t.radius), pp);
            b.line(pa, pc, pin, 2 * k + 1, pp);
            pins.push(pc);
            let pb = b.node(at(xb, t.radius), pp);
            b.line(pc, pb, pin, 2 * k + 2, pp);
            let wb = b.node(at(xb, 0.0), jp + 2);
            web_axes.push(wb);
            b.web(
                wb,
                pb,
                web,
                er,
                self.rigid_zone * self.journal_diameter / 2.0,
                self.rigid_zone * t.pin_diameter / 2.0,
                2 * k + 2,
                pp,
            );
            x = xb + t.web_thickness / 2.0 + lj / 2.0;
            let jc = b.node([x, 0.0, 0.0], jp + 2);
            b.line(wb, jc, journal, 2 * k + 2, jp + 2);
            journals.push(jc);
            last = jc;
        }
        let rear = b.node([x + lj / 2.0, 0.0, 0.0], 2 * n + 1);
        b.line(last, rear, journal, 2 * n + 1, 2 * n + 1);
        for cw in &self.counterweights {
            let node = web_axes[cw.web];
            let offset = [0.0, cw.radius * cw.angle.cos(), cw.radius * cw.angle.sin()];
            b.f.point_mass(node, cw.mass, [0.0; 3], offset);
        }
        let mut frame = b.f;
        for (j, &node) in journals.iter().enumerate() {
            for d in [1, 2] {
                frame.springs.push(DofSpring {
                    dofs: [Some(Frame::dof(node, d)), None],
                    stiffness: self.bearing_stiffness,
                    damping: self.bearing_damping,
                });
            }
            if j == self.thrust_journal {
                frame.springs.push(DofSpring {
                    dofs: [Some(Frame::dof(node, AXIAL)), None],
                    stiffness: self.thrust_stiffness,
                    damping: self.thrust_damping,
                });
            }
        }
        CrankFrame { frame, front, rear, journals, pins, lump: b.lump, segment: b.segment }
    }
}

/// Warnings where a cylinder's firing angle does not put it at TDC when its throw points at it: throw k at
/// angle a (in the direction of rotation, from throw 1) points at a cylinder of bank offset d at crank
/// angle d - a, so the cylinder's firing angle must be that modulo one revolution. A mismatch is most
/// often `throw_angles` written against the direction of rotation; the pin forces would then push the
/// webs at the wrong times.
pub(crate) fn timing_warnings(
    c: &Crankshaft,
    e: &crate::model::engine::Engine,
    pin_node: &dyn Fn(usize) -> Option<usize>,
) -> Vec<crate::error::Diagnostic> {
    let tau = 2.0 * std::f64::consts::PI;
    let offsets = e.bank_offsets();
    let mut out = Vec::new();
    for (j, &node) in e.spec().cylinders.iter().enumerate() {
        let Some(k) = (0..c.throw_count()).find(|&k| pin_node(k) == Some(node)) else { continue };
        let tdc = offsets[j] - c.throws[k].angle;
        let miss = (e.spec().firing_angles[j] - tdc).rem_euclid(tau);
        let miss = miss.min(tau - miss);
        if miss > 1e-3 {
            out.push(
                crate::error::Diagnostic::new(
                    "[crankshaft]",
                    "throw_angles",
                    format!(
                        "cylinder {} fires at {:.1} deg but its throw {} (at {:.1} deg) points at it at {:.1} deg (mod 360): \
                         throw_angles go in the direction of rotation, from throw 1",
                        j + 1,
                        e.spec().firing_angles[j].to_degrees(),
                        k + 1,
                        c.throws[k].angle.to_degrees(),
                        tdc.rem_euclid(tau).to_degrees()
                    ),
                )
                .at(c.span.clone()),
            );
        }
    }
    out
}

impl CrankFrame {
    /// Adds the end bodies: polar inertias `polar` (kg m^2, front and rear) on the twist DOF and the
    /// attachments' mass and rocking inertia.
    pub fn attach(&mut self, polar: [f64; 2], attachments: [Attachment; 2]) {
        for (i, node) in [self.front, self.rear].into_iter().enumerate() {
            let a = attachments[i];
            self.frame.point_mass(node, a.mass, [polar[i], a.tilt_inertia, a.tilt_inertia], [0.0; 3]);
        }
    }

    /// Adds a con-rod's equivalent mass `m` (kg) at each pin, the same in every direction.
    pub fn rod_masses(&mut self, m: f64) {
        for &p in &self.pins.clone() {
            self.frame.point_mass(p, m, [0.0; 3], [0.0; 3]);
        }
    }

    /// The rotation of each frame node about the crank axis that a unit rigid rotation gives: the frame
    /// vector u = e_x x p, theta = e_x.
    pub fn rigid_rotation(&self) -> Vec<f64> {
        let mut r = vec![0.0; self.frame.dofs()];
        for (i, p) in self.frame.positions.iter().enumerate() {
            r[6 * i + 1] = -p[2];
            r[6 * i + 2] = p[1];
            r[6 * i + TWIST] = 1.0;
        }
        r
    }

    /// The angle about the axis of node `node` from frame displacements `x`: theta_x for a node on the
    /// axis, the tangential displacement over the radius for a pin (work-conjugate to a tangential force
    /// times the radius).
    pub fn angle(&self, x: &[f64], node: usize) -> f64 {
        let p = self.frame.positions[node];
        let r2 = p[1] * p[1] + p[2] * p[2];
        if r2 == 0.0 {
            x[6 * node + TWIST]
        } else {
            (p[1] * x[6 * node + 2] - p[2] * x[6 * node + 1]) / r2
        }
    }
}

struct Builder {
    f: Frame,
    lump: Vec<ChainPoint>,
    segment: Vec<usize>,
    e: usize,
}

impl Builder {
    fn node(&mut self, p: [f64; 3], lump: ChainPoint) -> usize {
        self.lump.push(lump);
        self.f.node(p)
    }

    /// A beam along the axis direction from node a to node b, split into `e` elements; new interior
    /// nodes lump to `lump`.
    fn line(&mut self, a: usize, b: usize, s: BeamSection, segment: usize, lump: ChainPoint) {
        let (pa, pb) = (self.f.positions[a], self.f.positions[b]);
        let mut prev = a;
        for i in 1..=self.e {
            let next = if i == self.e {
                b
            } else {
                let t = i as f64 / self.e as f64;
                self.node([pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1]), pa[2] + t * (pb[2] - pa[2])], lump)
            };
            self.f.beams.push(Beam {
                nodes: [prev, next],
                section: s,
                offsets: [[0.0; 3]; 2],
                reference: [0.0, 1.0, 0.0],
            });
            self.segment.push(segment);
            prev = next;
        }
    }

    /// A web from its axis node to its pin node, elastic between the rigid zones `ra` (from the axis) and
    /// `rb` (before the pin axis); interior nodes lump to the pin.
    #[allow(clippy::too_many_arguments)]
    fn web(
        &mut self,
        axis: usize,
        pin: usize,
        s: BeamSection,
        er: [f64; 3],
        ra: f64,
        rb: f64,
        segment: usize,
        lump: ChainPoint,
    ) {
        let (pa, pp) = (self.f.positions[axis], self.f.positions[pin]);
        let radius = ((pp[1] - pa[1]).powi(2) + (pp[2] - pa[2]).powi(2)).sqrt();
        let flexible = radius - ra - rb;
        let mut prev = axis;
        for i in 1..=self.e {
            let next = if i == self.e {
                pin
            } else {
                let r = ra + flexible * i as f64 / self.e as f64;
                self.node([pa[0], pa[1] + r * er[1], pa[2] + r * er[2]], lump)
            };
            let start = if prev == axis { [0.0, ra * er[1], ra * er[2]] } else { [0.0; 3] };
            let end = if next == pin { [0.0, -rb * er[1], -rb * er[2]] } else { [0.0; 3] };
            // The x-y plane of the web holds the crank axis: local y is axial, the web's thickness.
            self.f.beams.push(Beam {
                nodes: [prev, next],
                section: s,
                offsets: [start, end],
                reference: [1.0, 0.0, 0.0],
            });
            self.segment.push(segment);
            prev = next;
        }
    }
}
