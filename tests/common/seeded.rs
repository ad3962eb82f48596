//! A proptest runner with a fixed seed and no failure files: the same cases on every run, so
//! a failure reproduces and CI never writes into the tree. Included by the test files that do
//! not need the rest of `tests/common` (`#[path = "common/seeded.rs"] mod seeded;`).

use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// `cases` cases from the fixed seed.
pub fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    )
}
