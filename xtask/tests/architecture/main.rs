//! The architecture of `docs/architecture.md`, checked on `cargo metadata`: each crate depends
//! only on what its row of [`ALLOWED`] lists (normal and optional dependencies apart; build
//! dependencies on none), and each crate has at most one integration-test binary
//! (`tests/<name>/main.rs` with modules).
//!
//! Dev-dependencies are free: the stage crates' tests read fixtures through `impulso-io`.

use std::collections::BTreeMap;
use std::process::Command;

use serde_json::Value;

/// What one crate may depend on.
struct Allowed {
    /// Normal (non-optional) dependencies.
    normal: &'static [&'static str],
    /// Optional dependencies (behind a feature).
    optional: &'static [&'static str],
}

/// The binaries and benchmarks, which may depend on every crate.
const ANYTHING: Option<Allowed> = None;

const fn only(
    normal: &'static [&'static str],
    optional: &'static [&'static str],
) -> Option<Allowed> {
    Some(Allowed { normal, optional })
}

/// Every crate of the workspace and what it may depend on: the arrows of
/// `docs/architecture.md` ("Direction of dependencies") and the third-party crates of each.
/// A stage crate never depends on the CLI, on xtask, or on another stage's file formats
/// (`impulso-io`, `impulso-osim`, `impulso-ceinms`), except where a row says why.
const ALLOWED: &[(&str, Option<Allowed>)] = &[
    ("impulso-core", only(&["serde", "thiserror"], &[])),
    (
        "impulso-io",
        only(
            &["csv", "impulso-core", "thiserror"],
            &["c3dio", "proptest"],
        ),
    ),
    (
        "impulso-signal",
        only(&["impulso-core", "rayon", "thiserror"], &[]),
    ),
    (
        "impulso-nmf",
        only(
            &[
                "faer",
                "impulso-core",
                "pulp",
                "rand",
                "rand_chacha",
                "rayon",
                "thiserror",
            ],
            &[],
        ),
    ),
    (
        "impulso-anneal",
        only(&["rand", "rand_chacha", "serde", "thiserror"], &[]),
    ),
    (
        "impulso-primitives",
        only(
            &["impulso-anneal", "impulso-core", "serde", "thiserror"],
            &["serde"],
        ),
    ),
    (
        "impulso-osim",
        only(
            &[
                "impulso-core",
                "nalgebra",
                "roxmltree",
                "serde",
                "thiserror",
            ],
            &[],
        ),
    ),
    (
        "impulso-kinematics",
        only(
            &[
                "faer",
                "impulso-core",
                "rayon",
                "serde",
                "serde_json",
                "thiserror",
            ],
            &["serde"],
        ),
    ),
    (
        "impulso-activation",
        only(&["impulso-core", "thiserror"], &["serde"]),
    ),
    (
        "impulso-hill",
        only(&["impulso-core", "thiserror"], &["serde"]),
    ),
    (
        "impulso-model",
        only(
            &[
                "impulso-activation",
                "impulso-core",
                "impulso-hill",
                "impulso-kinematics",
                // The `.osim` bridge (`subject_from_osim`): the one stage-to-file-format
                // dependency, to become optional behind a feature.
                "impulso-osim",
                "impulso-primitives",
                "rayon",
                "serde",
                "serde_json",
                "thiserror",
            ],
            &["impulso-osim"],
        ),
    ),
    (
        "impulso-calibration",
        only(
            &[
                "impulso-activation",
                "impulso-anneal",
                "impulso-core",
                "impulso-hill",
                "impulso-model",
                "rayon",
                "serde",
                "thiserror",
            ],
            &[],
        ),
    ),
    (
        "impulso-ceinms",
        only(
            &[
                "impulso-activation",
                "impulso-anneal",
                "impulso-calibration",
                "impulso-core",
                "impulso-hill",
                "impulso-io",
                "impulso-model",
                "roxmltree",
                "thiserror",
            ],
            &[],
        ),
    ),
    ("impulso-cli", ANYTHING),
    ("xtask", ANYTHING),
    ("impulso-benches", ANYTHING),
];

/// Every rule the packages of `metadata` (the JSON of `cargo metadata --format-version 1
/// --no-deps`) break, one line each.
fn violations(metadata: &Value) -> Vec<String> {
    let table: BTreeMap<&str, &Option<Allowed>> = ALLOWED
        .iter()
        .map(|(name, allowed)| (*name, allowed))
        .collect();
    let mut out = Vec::new();
    let packages = metadata["packages"]
        .as_array()
        .map_or(&[][..], Vec::as_slice);
    if packages.is_empty() {
        out.push("cargo metadata lists no package".to_string());
    }
    for package in packages {
        let name = package["name"].as_str().unwrap_or("?");
        let tests: Vec<&str> = package["targets"]
            .as_array()
            .map_or(&[][..], Vec::as_slice)
            .iter()
            .filter(|t| {
                t["kind"]
                    .as_array()
                    .is_some_and(|k| k.iter().any(|k| k == "test"))
            })
            .filter_map(|t| t["name"].as_str())
            .collect();
        if tests.len() > 1 {
            out.push(format!(
                "{name} has {} integration-test binaries ({}): one per crate, tests/<name>/main.rs \
                 with modules",
                tests.len(),
                tests.join(", ")
            ));
        }
        let Some(allowed) = table.get(name) else {
            out.push(format!(
                "{name} is not in the table of allowed dependencies"
            ));
            continue;
        };
        let Some(allowed) = allowed else { continue };
        for dep in package["dependencies"]
            .as_array()
            .map_or(&[][..], Vec::as_slice)
        {
            let dep_name = dep["name"].as_str().unwrap_or("?");
            let optional = dep["optional"].as_bool().unwrap_or(false);
            let (kind, list) = match dep["kind"].as_str() {
                Some("dev") => continue,
                Some(other) => (other, &[][..]),
                None if optional => ("optional", allowed.optional),
                None => ("normal", allowed.normal),
            };
            if !list.contains(&dep_name) {
                out.push(format!(
                    "{name} depends on {dep_name} ({kind}), which its row does not allow"
                ));
            }
        }
    }
    out
}

fn workspace_metadata() -> Value {
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml");
    let output = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--manifest-path",
            manifest,
        ])
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("cargo metadata prints JSON")
}

#[test]
fn every_crate_keeps_its_dependencies_and_one_test_binary() {
    let found = violations(&workspace_metadata());
    assert!(
        found.is_empty(),
        "docs/architecture.md broken:\n{}",
        found.join("\n")
    );
}

#[test]
fn every_crate_of_the_workspace_has_a_row() {
    let metadata = workspace_metadata();
    let names: Vec<&str> = metadata["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .filter_map(|p| p["name"].as_str())
        .collect();
    for (name, _) in ALLOWED {
        assert!(
            names.contains(name),
            "{name} is in the table but not in the workspace"
        );
    }
}

/// The checker on a hand-made workspace: a stage crate reading another stage's files, a
/// build dependency, a second test binary and an unknown crate are each reported.
#[test]
fn forbidden_dependencies_and_a_second_test_binary_are_reported() {
    let dep = |name: &str, kind: Value, optional: bool| serde_json::json!({"name": name, "kind": kind, "optional": optional});
    let test = |name: &str| serde_json::json!({"name": name, "kind": ["test"]});
    let metadata = serde_json::json!({"packages": [
        {"name": "impulso-hill", "targets": [test("integration"), test("extra")], "dependencies": [
            dep("impulso-core", Value::Null, false),
            dep("impulso-io", Value::Null, false),
            dep("impulso-io", "dev".into(), false),
            dep("serde", Value::Null, true),
            dep("roxmltree", Value::Null, true),
            dep("cc", "build".into(), false),
        ]},
        {"name": "impulso-model", "targets": [test("model")], "dependencies": [
            dep("impulso-osim", Value::Null, true),
            dep("impulso-io", Value::Null, false),
        ]},
        {"name": "impulso-cli", "targets": [], "dependencies": [dep("impulso-io", Value::Null, false)]},
        {"name": "impulso-new", "targets": [], "dependencies": []},
    ]});
    assert_eq!(
        violations(&metadata),
        [
            "impulso-hill has 2 integration-test binaries (integration, extra): one per crate, \
             tests/<name>/main.rs with modules",
            "impulso-hill depends on impulso-io (normal), which its row does not allow",
            "impulso-hill depends on roxmltree (optional), which its row does not allow",
            "impulso-hill depends on cc (build), which its row does not allow",
            "impulso-model depends on impulso-io (normal), which its row does not allow",
            "impulso-new is not in the table of allowed dependencies",
        ]
    );
}
