//! Every input in `fuzz/regressions/` (the shipped scenarios and each crash the fuzzer
//! found, minimised) goes through the fuzz target's body without a panic.

#[test]
fn fuzz_regression_corpus_does_not_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("fuzz/regressions exists") {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        eprintln!("{}", path.display());
        asgism_sim::fuzzing::parse_validate_run(&data);
        n += 1;
    }
    assert!(n >= 2, "the regression corpus is empty");
}
