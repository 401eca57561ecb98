//! The Timoshenko beam element and the frame assembly against closed forms (steel: E = 210 GPa,
//! nu = 0.3, rho = 7850 kg/m^3). Tolerances: 0.05 % on frequencies for the meshes used (the consistent
//! element converges as h^2 to h^4; the meshes are chosen so the error is a few 1e-4), 1e-9 on static
//! end-load deflections (the element is exact for them, so only rounding remains).

use holzer::frame::{eigen, static_solve, Beam, BeamSection, DofSpring, Frame};

const E: f64 = 210e9;
const NU: f64 = 0.3;
const RHO: f64 = 7850.0;
const PI: f64 = std::f64::consts::PI;

fn g() -> f64 {
    E / (2.0 * (1.0 + NU))
}

/// A straight beam of `n` elements from the origin along `dir` (length `l`).
fn bar(section: BeamSection, l: f64, n: usize, dir: [f64; 3]) -> Frame {
    let norm = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
    let d = [dir[0] / norm, dir[1] / norm, dir[2] / norm];
    let mut f = Frame::default();
    for i in 0..=n {
        let s = l * i as f64 / n as f64;
        f.node([s * d[0], s * d[1], s * d[2]]);
    }
    // Any direction not parallel to the beam.
    let reference = if d[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    for i in 0..n {
        f.beams.push(Beam { nodes: [i, i + 1], section, offsets: [[0.0; 3]; 2], reference });
    }
    f
}

fn hold(f: &mut Frame, node: usize, k: usize) {
    f.springs.push(DofSpring { dofs: [Some(Frame::dof(node, k)), None], stiffness: 1e18, damping: 0.0 });
}

fn frequencies(f: &Frame) -> Vec<f64> {
    let (vals, _) = eigen(&f.stiffness_matrix(), &f.mass_matrix()).unwrap();
    vals.iter().map(|v| v.max(0.0).sqrt() / (2.0 * PI)).collect()
}

fn close(got: f64, want: f64, rel: f64) {
    assert!((got - want).abs() <= rel * want, "got {got}, want {want} (rel {:.2e})", (got - want).abs() / want);
}

#[test]
fn free_free_skew_bar_has_six_rigid_modes_and_exact_axial_and_torsion() {
    let s = BeamSection::circle(E, g(), RHO, 0.05, 0.0);
    let f = bar(s, 1.0, 40, [1.0, 2.0, 3.0]);
    let hz = frequencies(&f);
    assert!(hz[..6].iter().all(|&h| h < 1e-3 * hz[6]), "six rigid-body modes: {:?}", &hz[..7]);
    assert!(hz[6] > 1.0, "the seventh is elastic: {}", hz[6]);
    let axial = (E / RHO).sqrt() / 2.0;
    let torsion = (g() / RHO).sqrt() / 2.0;
    let nearest = |want: f64| hz.iter().copied().min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs())).unwrap();
    close(nearest(axial), axial, 5e-4);
    close(nearest(torsion), torsion, 5e-4);
}

#[test]
fn cantilever_euler_bernoulli_limit() {
    let s = BeamSection::circle(E, g(), RHO, 0.05, 0.0).euler_bernoulli();
    let l = 2.0;
    let mut f = bar(s, l, 40, [1.0, 0.0, 0.0]);
    for k in 0..6 {
        hold(&mut f, 0, k);
    }
    let hz = frequencies(&f);
    let ei_m = (E * s.iz / (RHO * s.area)).sqrt();
    // Bending is the same in both planes: each frequency appears twice.
    for (i, beta_l) in [1.875_104_07, 4.694_091_13, 7.854_757_44].iter().enumerate() {
        let want = beta_l * beta_l / (2.0 * PI * l * l) * ei_m;
        close(hz[2 * i], want, 5e-4);
        close(hz[2 * i + 1], want, 5e-4);
    }
}

/// Lowest root omega^2 of (kGA k^2 - rho A w^2)(EI k^2 + kGA - rho I w^2) = (kGA k)^2, k = n pi / L.
fn timoshenko_simply_supported(s: &BeamSection, l: f64, n: usize) -> f64 {
    let k = n as f64 * PI / l;
    let kga = s.shear_y * g() * s.area;
    let (a, b) = (RHO * s.area, RHO * s.iz);
    // a b w^4 - (a (EI k^2 + kGA) + b kGA k^2) w^2 + kGA k^2 EI k^2 = 0
    let qa = a * b;
    let qb = -(a * (E * s.iz * k * k + kga) + b * kga * k * k);
    let qc = kga * k * k * E * s.iz * k * k;
    let w2 = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    w2.sqrt() / (2.0 * PI)
}

#[test]
fn thick_simply_supported_beam_matches_timoshenko_and_differs_from_euler_bernoulli() {
    let (d, l) = (0.2, 1.0); // L/D = 5
    let s = BeamSection::circle(E, g(), RHO, d, 0.0);
    let n = 60;
    let mut f = bar(s, l, n, [1.0, 0.0, 0.0]);
    // Pinned ends in both bending planes; axial and torsion held at one end only.
    for end in [0, n] {
        hold(&mut f, end, 1);
        hold(&mut f, end, 2);
    }
    hold(&mut f, 0, 0);
    hold(&mut f, 0, 3);
    let hz = frequencies(&f);
    for mode in 1..=2 {
        let want = timoshenko_simply_supported(&s, l, mode);
        // Once per bending plane; torsion and axial modes lie between them.
        let hits = hz.iter().filter(|&&h| (h - want).abs() <= 5e-4 * want).count();
        assert_eq!(hits, 2, "mode {mode}: {want} Hz twice in {:?}", &hz[..8]);
        let euler = (mode as f64 * PI / l).powi(2) / (2.0 * PI) * (E * s.iz / (RHO * s.area)).sqrt();
        assert!(want < 0.97 * euler, "shear and rotary inertia lower mode {mode}: {want} vs {euler}");
    }
}

#[test]
fn cantilever_tip_deflection_and_twist_are_exact() {
    for (section, n) in
        [(BeamSection::circle(E, g(), RHO, 0.06, 0.02), 1), (BeamSection::rectangle(E, g(), RHO, 0.03, 0.09), 3)]
    {
        let l = 0.4;
        let mut f = bar(section, l, n, [1.0, 0.0, 0.0]);
        for k in 0..6 {
            hold(&mut f, 0, k);
        }
        let dofs = f.dofs();
        let mut load = faer::Mat::<f64>::zeros(dofs, 3);
        load[(Frame::dof(n, 1), 0)] = 1000.0; // transverse along y
        load[(Frame::dof(n, 2), 1)] = 1000.0; // transverse along z
        load[(Frame::dof(n, 3), 2)] = 100.0; // torque about x
        let x = static_solve(&f.stiffness_matrix(), &load).unwrap();
        let p = 1000.0;
        let gs = g();
        let want_y = p * l.powi(3) / (3.0 * E * section.iz) + p * l / (section.shear_y * gs * section.area);
        let want_z = p * l.powi(3) / (3.0 * E * section.iy) + p * l / (section.shear_z * gs * section.area);
        close(x[(Frame::dof(n, 1), 0)], want_y, 1e-9);
        close(x[(Frame::dof(n, 2), 1)], want_z, 1e-9);
        close(x[(Frame::dof(n, 3), 2)], 100.0 * l / (gs * section.torsion), 1e-9);
    }
}

#[test]
fn rigid_offsets_carry_a_point_load_as_a_lever() {
    // A cantilever whose tip node sits 0.1 m beside the beam's end (a rigid arm): a force along the arm's
    // normal at the node bends the beam by the force and twists it by force x arm.
    let s = BeamSection::circle(E, g(), RHO, 0.05, 0.0);
    let l = 0.5;
    let mut f = Frame::default();
    let a = f.node([0.0, 0.0, 0.0]);
    let b = f.node([l, 0.1, 0.0]);
    f.beams.push(Beam { nodes: [a, b], section: s, offsets: [[0.0; 3], [0.0, -0.1, 0.0]], reference: [0.0, 1.0, 0.0] });
    for k in 0..6 {
        hold(&mut f, a, k);
    }
    let mut load = faer::Mat::<f64>::zeros(f.dofs(), 1);
    load[(Frame::dof(b, 2), 0)] = 500.0; // along z at the arm's tip
    let x = static_solve(&f.stiffness_matrix(), &load).unwrap();
    let twist = 500.0 * 0.1 * l / (g() * s.torsion);
    close(x[(Frame::dof(b, 3), 0)], twist, 1e-9);
    let bend = 500.0 * l.powi(3) / (3.0 * E * s.iy) + 500.0 * l / (s.shear_z * g() * s.area);
    close(x[(Frame::dof(b, 2), 0)], bend + twist * 0.1, 1e-9);
}
