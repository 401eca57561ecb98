//! Design studies (`holzer::variants`): rows equal separate runs of the same variants, the same for any
//! number of threads, Latin hypercube strata, shards, and failing variants reported per row.

use holzer::model::parameter::Variation;
use holzer::variants::{design_study, factors, DesignOptions, Sampling};
use holzer::Study;

fn cold_test_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/cold-test.toml")).unwrap()
}

fn options(vary: &[&str], samples: usize, sampling: Sampling) -> DesignOptions {
    let mut o = DesignOptions::default();
    o.variations = vary.iter().map(|v| Variation::parse(v).unwrap()).collect();
    o.samples = samples;
    o.sampling = sampling;
    o.seed = 7;
    o
}

#[test]
fn rows_equal_separate_runs_of_the_same_variants() {
    // 100 Latin-hypercube variants of the cold test (clutch and main coupling stiffness): each row's
    // frequencies and critical speeds equal a separate study of the model file with those values written
    // into it (the file's path: text, units, parse), bit for bit.
    let text = cold_test_text();
    let base = Study::from_toml(&text, "cold-test").unwrap();
    let o = options(
        &["shaft.clutch.stiffness=0.85:1.15", "shaft.main_coupling.stiffness=0.8:1.2"],
        100,
        Sampling::LatinHypercube,
    );
    let s = design_study(&base, &o, &|| {}).unwrap();
    assert_eq!(s.rows.len(), 100);
    for r in &s.rows {
        let variant = text
            .replace("stiffness = \"1.4e5 N m/rad\"", &format!("stiffness = \"{} N m/rad\"", r.values[0]))
            .replace("stiffness = \"2.2e5 N m/rad\"", &format!("stiffness = \"{} N m/rad\"", r.values[1]));
        let alone = Study::from_toml(&variant, "variant").unwrap();
        let modes = alone.modes(&holzer::modal::ModalOptions::default().skip_damped(true)).unwrap();
        let f: Vec<f64> = modes.modes.iter().map(|m| m.frequency_hz).collect();
        assert_eq!(f, r.modes_hz, "variant {}", r.variant);
        let c = alone.campbell(&holzer::campbell::CampbellOptions::default()).unwrap();
        assert_eq!(c.critical_speeds, r.critical_speeds, "variant {}", r.variant);
    }
}

#[test]
fn one_and_two_threads_give_the_same_rows_and_shards_concatenate() {
    let base = Study::from_toml(&cold_test_text(), "cold-test").unwrap();
    let mut o =
        options(&["shaft.clutch.stiffness=N(1, 0.1)", "inertia.flywheel.inertia=0.9,1.1"], 12, Sampling::MonteCarlo);
    o.peaks = vec![("twist".into(), "crank_nose".into())];
    o.forced = holzer::forced::ForcedOptions::default().speeds_rpm(500.0, 3000.0, 100.0);
    let run = |threads: usize, o: &DesignOptions| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| design_study(&base, o, &|| {}).unwrap())
    };
    let (one, two) = (run(1, &o), run(2, &o));
    assert_eq!(one, two);
    assert!(one.rows.iter().all(|r| r.peaks.len() == 1 && r.peaks[0].0 > 0.0));
    let mut joined = Vec::new();
    for k in 1..=3 {
        let mut shard = o.clone();
        shard.shard = Some((k, 3));
        joined.extend(run(2, &shard).rows);
    }
    assert_eq!(joined, one.rows);
}

#[test]
fn latin_hypercube_puts_one_variant_in_each_stratum() {
    // Each parameter's factors fall one per stratum of its range; a list is drawn from its values; a
    // normal spread's sample mean and spread are those asked for (to the LHS's own accuracy, 2 %).
    let v: Vec<Variation> = ["shaft.a.stiffness=0.5:1.5", "shaft.b.stiffness=N(1, 0.1)", "shaft.c.stiffness=0.9,1.1"]
        .iter()
        .map(|s| Variation::parse(s).unwrap())
        .collect();
    let f = factors(&v, 200, Sampling::LatinHypercube, 3).unwrap();
    let mut strata = vec![0; 200];
    for row in &f {
        strata[((row[0] - 0.5) * 200.0) as usize] += 1;
        assert!(row[2] == 0.9 || row[2] == 1.1);
    }
    assert!(strata.iter().all(|&n| n == 1));
    let mean = f.iter().map(|r| r[1]).sum::<f64>() / 200.0;
    let sd = (f.iter().map(|r| (r[1] - mean).powi(2)).sum::<f64>() / 199.0).sqrt();
    assert!((mean - 1.0).abs() < 0.002 && (sd / 0.1 - 1.0).abs() < 0.02, "{mean} {sd}");
    // A grid of 4 levels x 2 values: 8 variants, every combination.
    let g = factors(&[v[0].clone(), v[2].clone()], 4, Sampling::Grid, 0).unwrap();
    assert_eq!(g.len(), 8);
    assert_eq!(g[0], vec![0.5, 0.9]);
    assert_eq!(g[7], vec![1.5, 1.1]);
}

#[test]
fn invalid_variants_report_their_error_and_bad_requests_are_refused() {
    // A normal spread wide enough to make some stiffnesses negative: those rows hold the error, the
    // others their results.
    let base = Study::from_toml(&cold_test_text(), "cold-test").unwrap();
    let o = options(&["shaft.clutch.stiffness=N(1, 1)"], 40, Sampling::MonteCarlo);
    let s = design_study(&base, &o, &|| {}).unwrap();
    let failed: Vec<_> = s.rows.iter().filter(|r| r.error.is_some()).collect();
    assert!(!failed.is_empty() && failed.len() < 40, "{}", failed.len());
    for r in &failed {
        assert!(r.values[0] <= 0.0 && r.error.as_ref().unwrap().contains("shaft.clutch.stiffness"), "{r:?}");
        assert!(r.modes_hz.is_empty());
    }
    let err = |o: &DesignOptions| design_study(&base, o, &|| {}).unwrap_err().to_string();
    let mut bad = options(&["shaft.clutch.stiffness=0.9:1.1"], 4, Sampling::Grid);
    bad.shard = Some((3, 2));
    assert!(err(&bad).contains("--shard 3/2"));
    assert!(err(&options(&["shaft.clutch.stiffness=0.9:1.1"], 0, Sampling::Grid)).contains("--samples 0"));
    assert!(err(&options(&["shaft.nope.stiffness=0.9:1.1"], 3, Sampling::Grid)).contains("no shaft 'nope'"));
    assert!(err(&options(&["shaft.clutch.stiffness=N(1, 0.1)"], 3, Sampling::Grid)).contains("grid needs ranges"));
}
