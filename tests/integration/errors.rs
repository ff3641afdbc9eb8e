//! The error kinds a caller tells apart (each variant of `ethical_layer::Error`), produced by the
//! modules that raise them: a held lock, a refused output, a limit, a bad setting, flag or data
//! file. (These tests lived in `error.rs`'s unit tests, which made the lowest module import the
//! highest; see ARCHITECTURE.md. An unknown rule set is tested in `verify`'s, which is private.)

use ethical_layer::Error;
use ethical_layer::error::EXIT_BAD_INPUT;
use ethical_layer::output::atomic::{Lock, check_out_file};

#[test]
fn a_held_lock_a_refused_output_and_a_limit_are_told_apart() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("sweep.csv");
    let _held = Lock::take(&dest).unwrap();
    match Lock::take(&dest) {
        Err(e @ Error::Locked { pid, .. }) => {
            assert_eq!(pid, Some(std::process::id()));
            assert!(
                e.to_string()
                    .contains(&format!("process {} is writing it", std::process::id()))
            );
            assert_eq!(e.exit_code(), EXIT_BAD_INPUT);
        }
        other => panic!("expected Locked, got {other:?}"),
    }
    match check_out_file(dir.path(), b"x") {
        Err(Error::Refused { path, why }) => {
            assert_eq!(path, dir.path());
            assert!(why.starts_with("is a folder"), "{why}");
        }
        other => panic!("expected Refused, got {other:?}"),
    }
    let huge = ethical_layer::scenario::keys::Axis::parse("layer.beta=1:1000:1").unwrap();
    match ethical_layer::sweep::grid::check_size(&[huge.clone(), huge.clone(), huge], 1) {
        Err(Error::Limit { asked, limit, .. }) => {
            assert_eq!(
                (asked, limit),
                (
                    1_000_000_000,
                    ethical_layer::scenario::limits::MAX_SWEEP_CELLS
                )
            );
        }
        other => panic!("expected Limit, got {other:?}"),
    }
}

#[test]
fn a_bad_setting_a_bad_flag_and_a_bad_sweep_file_are_told_apart() {
    match ethical_layer::scenario::overrides::Setting::parse("layer.beta=1,2") {
        Err(Error::Setting { key, message }) => {
            assert_eq!(key, "layer.beta");
            assert!(message.contains("one value per key"), "{message}");
        }
        other => panic!("expected Setting, got {other:?}"),
    }
    match ethical_layer::scenario::keys::Axis::parse("layer.beta") {
        Err(Error::Setting { key, .. }) => assert_eq!(key, "layer.beta"),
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
