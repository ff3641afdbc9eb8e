//! The error kinds a caller tells apart (each variant of `ethical_layer::Error`), produced by the
//! public functions that raise them: a bad setting, flag or data file. (These tests lived in
//! `error.rs`'s unit tests, which made the lowest module import the highest; see ARCHITECTURE.md.
//! The kinds raised by private modules are tested in their own unit tests: a held lock
//! (`output::atomic::lock`), a refused output (`output::atomic::file`), a grid over the cell
//! limit (`sweep::grid`), a sweep axis without values (`scenario::keys`), an unknown rule set
//! (`verify`).)

use ethical_layer::Error;
use ethical_layer::error::EXIT_BAD_INPUT;

#[test]
fn a_bad_setting_a_bad_flag_and_a_bad_sweep_file_are_told_apart() {
    match ethical_layer::scenario::overrides::Setting::parse("layer.beta=1,2") {
        Err(Error::Setting { key, message }) => {
            assert_eq!(key, "layer.beta");
            assert!(message.contains("one value per key"), "{message}");
        }
        other => panic!("expected Setting, got {other:?}"),
    }
    match ethical_layer::sweep::parse_shard("4/4") {
        Err(Error::Flag { flag, message }) => {
            assert_eq!(flag, "--shard");
            assert!(message.contains("0 <= K < N"), "{message}");
        }
        other => panic!("expected Flag, got {other:?}"),
    }
    let dir = tempfile::tempdir().unwrap();
    let shard = dir.path().join("empty.csv");
    std::fs::write(&shard, "").unwrap();
    match ethical_layer::sweep::merge(std::slice::from_ref(&shard), &dir.path().join("all.csv")) {
        Err(Error::Data { path, .. }) => assert_eq!(path, shard),
        other => panic!("expected Data, got {other:?}"),
    }
    match (ethical_layer::check::CheckOptions {
        confidence: 1.0,
        ..Default::default()
    })
    .validate()
    {
        Err(
            e @ Error::Flag {
                flag: "--confidence",
                ..
            },
        ) => {
            assert_eq!(e.exit_code(), EXIT_BAD_INPUT)
        }
        other => panic!("expected Flag, got {other:?}"),
    }
}
