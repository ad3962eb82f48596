use impactless::simulation::{simulate, write_markdown, Scenario, Setup};

#[test]
fn scratch_scenarios() {
    for sc in Scenario::ALL {
        for fb in [true, false] {
            let setup = Setup { perturbation: sc.perturbation(), feedback: fb, ..Setup::default() };
            let mut n = 0;
            let t0 = std::time::Instant::now();
            let o = simulate::<f64>(&setup, &mut |_r| n += 1).unwrap();
            let mut s = Vec::new();
            write_markdown(&mut s, &format!("{} fb={fb} rows={n} {:?}", sc.name(), t0.elapsed()), &o).unwrap();
            eprintln!("{}", String::from_utf8(s).unwrap());
        }
    }
}
