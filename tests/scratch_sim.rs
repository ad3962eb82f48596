use impactless::simulation::{simulate, Scenario, Setup};
use impactless::feedback::tables;
use impactless::walk::WalkPlan;
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use std::hint::black_box;
#[test]
fn scratch() {
    let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let n = 20000;
    let t0 = std::time::Instant::now();
    for i in 0..n { black_box(tables(&plan, 1, &(0.1 * (i as f64) / n as f64)).unwrap()); }
    eprintln!("tables {:?}", t0.elapsed() / n);
    for h in ["0.005", "0.0025"] {
            let setup = Setup { perturbation: Scenario::Nominal.perturbation(), step: h.parse().unwrap(), ..Setup::default() };
            let t0 = std::time::Instant::now();
            let o = simulate::<f64>(&setup, &mut |_r| ()).unwrap();
            eprintln!("h={h} {:?} {:.3e}", t0.elapsed(), o.max_y_error);
    }
}
