//! The architecture of `docs/architecture.md`, checked on `cargo metadata`: each crate depends
//! only on what its row of [`ALLOWED`] lists (normal and optional dependencies apart; build
//! dependencies on none), turns on none of its optional dependencies by default (so a user of
//! `Model::step` compiles no XML parser), turns on no serde feature of a dependency unless it
//! serialises itself, through serde or serde_json (so a user of a stage crate compiles no
//! serde), and each crate has at most one integration-test binary (`tests/<name>/main.rs` with
//! modules).
//!
//! Dev-dependencies are free: the stage crates' tests read fixtures through `impulso-io`.

use std::process::Command;

use serde_json::{Value, json};

/// Every crate of the workspace and what it may depend on, one row each: `crate: normal
/// dependencies | optional dependencies`, or `crate: *` for the binaries and benchmarks, which
/// may depend on every crate. The arrows of `docs/architecture.md` ("Direction of
/// dependencies") and each crate's third-party crates: a stage crate never depends on the CLI,
/// on xtask, or on another stage's file formats (`impulso-io`, `impulso-osim`,
/// `impulso-ceinms`). The one exception: `impulso-osim` in `impulso-model` is the `.osim`
/// bridge (`subject_from_osim`), an optional dependency behind its `osim` feature. The optional
/// `serde` of `impulso-core` and the stage crates is their serde feature.
const ALLOWED: &str = "
impulso-core: thiserror | serde
impulso-io: csv impulso-core thiserror | c3dio proptest
impulso-signal: impulso-core rayon thiserror
impulso-nmf: faer impulso-core pulp rand rand_chacha rayon thiserror
impulso-anneal: rand rand_chacha serde thiserror
impulso-primitives: impulso-anneal impulso-core thiserror | serde
impulso-osim: impulso-core nalgebra roxmltree serde thiserror
impulso-kinematics: faer impulso-core pulp rayon thiserror | serde serde_json
impulso-activation: impulso-core thiserror | serde
impulso-hill: impulso-core pulp thiserror | serde
impulso-model: impulso-activation impulso-core impulso-hill impulso-kinematics \
    impulso-primitives rayon serde serde_json thiserror | impulso-osim
impulso-calibration: impulso-activation impulso-anneal impulso-core impulso-hill impulso-model \
    rayon serde thiserror
impulso-ceinms: impulso-activation impulso-anneal impulso-calibration impulso-core impulso-hill \
    impulso-io impulso-model roxmltree thiserror
impulso-py: impulso-calibration impulso-ceinms impulso-core impulso-io impulso-kinematics impulso-model \
    impulso-nmf impulso-osim impulso-primitives impulso-signal numpy pyo3 serde_json
impulso-cli: *
xtask: *
impulso-benches: *
";

/// The row of `name`: `None` when the crate has none, `Some(None)` for `*`, else its normal
/// and its optional dependencies.
fn row(name: &str) -> Option<Option<(Vec<&'static str>, Vec<&'static str>)>> {
    let (_, deps) = ALLOWED
        .lines()
        .filter_map(|line| line.split_once(':'))
        .find(|(crate_name, _)| crate_name.trim() == name)?;
    if deps.trim() == "*" {
        return Some(None);
    }
    let (normal, optional) = deps.split_once('|').unwrap_or((deps, ""));
    Some(Some((
        normal.split_whitespace().collect(),
        optional.split_whitespace().collect(),
    )))
}

fn list(value: &Value) -> &[Value] {
    value.as_array().map_or(&[], Vec::as_slice)
}

/// Every rule the packages of `metadata` (the JSON of `cargo metadata --format-version 1
/// --no-deps`) break, one line each.
fn violations(metadata: &Value) -> Vec<String> {
    let mut out = Vec::new();
    if list(&metadata["packages"]).is_empty() {
        out.push("cargo metadata lists no package".to_string());
    }
    for package in list(&metadata["packages"]) {
        let name = package["name"].as_str().unwrap_or("?");
        let tests: Vec<&str> = list(&package["targets"])
            .iter()
            .filter(|t| list(&t["kind"]).iter().any(|k| k == "test"))
            .filter_map(|t| t["name"].as_str())
            .collect();
        if tests.len() > 1 {
            out.push(format!(
                "{name} has {} integration-test binaries ({}): one per crate, \
                 tests/<name>/main.rs with modules",
                tests.len(),
                tests.join(", ")
            ));
        }
        let Some(allowed) = row(name) else {
            out.push(format!(
                "{name} has no row in the table of allowed dependencies"
            ));
            continue;
        };
        let Some((normal, optional)) = allowed else {
            continue;
        };
        for dep in enabled_by_default(package) {
            out.push(format!(
                "{name} turns on its optional {dep} by default: an optional dependency (the \
                 `.osim` bridge, serde) stays off unless a user asks for its feature"
            ));
        }
        for dep in list(&package["dependencies"]) {
            let dep_name = dep["name"].as_str().unwrap_or("?");
            let (kind, allowed) = match (dep["kind"].as_str(), dep["optional"].as_bool()) {
                (Some("dev"), _) => continue,
                (Some(other), _) => (other, &[][..]),
                (None, Some(true)) => ("optional", &optional[..]),
                (None, _) => ("normal", &normal[..]),
            };
            if !allowed.contains(&dep_name) {
                out.push(format!(
                    "{name} depends on {dep_name} ({kind}), which its row does not allow"
                ));
            }
            let serde_on = list(&dep["features"]).iter().any(|f| f == "serde");
            let serialises = normal.iter().any(|d| *d == "serde" || *d == "serde_json");
            if kind == "normal" && serde_on && !serialises {
                out.push(format!(
                    "{name} turns on the serde feature of {dep_name} always: serde stays off \
                     unless a user asks for it (turn it on from {name}'s own serde feature)"
                ));
            }
        }
    }
    out
}

/// The optional dependencies of `package` that its `default` feature turns on, through any
/// chain of its features (`dep:x`, `x/feature`, or a feature named after the dependency).
fn enabled_by_default(package: &Value) -> Vec<String> {
    let features = &package["features"];
    let optional: Vec<&str> = list(&package["dependencies"])
        .iter()
        .filter(|d| d["optional"].as_bool() == Some(true))
        .filter_map(|d| d["name"].as_str())
        .collect();
    let mut found = Vec::new();
    let mut todo = vec!["default".to_string()];
    let mut seen = Vec::new();
    while let Some(feature) = todo.pop() {
        if seen.contains(&feature) {
            continue;
        }
        for entry in list(&features[feature.as_str()])
            .iter()
            .filter_map(Value::as_str)
        {
            let target = entry.strip_prefix("dep:").unwrap_or(entry);
            let target = target
                .split('/')
                .next()
                .unwrap_or(target)
                .trim_end_matches('?');
            if features.get(entry).is_some() {
                todo.push(entry.to_string());
            } else if optional.contains(&target) && !found.iter().any(|f| f == target) {
                found.push(target.to_string());
            }
        }
        seen.push(feature);
    }
    found
}

fn workspace_metadata() -> Value {
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml");
    let output = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .args(["--manifest-path", manifest])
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
    let metadata = workspace_metadata();
    let found = violations(&metadata);
    assert!(
        found.is_empty(),
        "docs/architecture.md broken:\n{}",
        found.join("\n")
    );
    // And no row is left for a crate the workspace no longer has.
    let names: Vec<&str> = list(&metadata["packages"])
        .iter()
        .filter_map(|p| p["name"].as_str())
        .collect();
    for line in ALLOWED.lines().filter_map(|l| l.split_once(':')) {
        assert!(
            names.contains(&line.0),
            "{} has a row but is not in the workspace",
            line.0
        );
    }
}

/// The checker on a hand-made workspace: a stage crate reading another stage's files, an
/// optional dependency its row does not list, a build dependency, a second test binary, an
/// optional dependency turned on by default, a dependency's serde turned on always and a crate
/// without a row are each reported;
/// dev-dependencies and the binaries' are not.
#[test]
fn forbidden_dependencies_and_a_second_test_binary_are_reported() {
    let dep = |name: &str, kind: Value, optional: bool| json!({"name": name, "kind": kind, "optional": optional});
    let test = |name: &str| json!({"name": name, "kind": ["test"]});
    let metadata = json!({"packages": [
        {"name": "impulso-hill", "targets": [test("integration"), test("extra")], "dependencies": [
            json!({"name": "impulso-core", "kind": null, "optional": false, "features": ["serde"]}),
            dep("impulso-io", Value::Null, false),
            dep("impulso-io", "dev".into(), false),
            dep("serde", Value::Null, true),
            dep("roxmltree", Value::Null, true),
            dep("cc", "build".into(), false),
        ]},
        {"name": "impulso-model", "targets": [test("model")], "dependencies": [
            dep("impulso-osim", Value::Null, true),
            dep("impulso-io", Value::Null, false),
        ], "features": {"default": ["osim"], "osim": ["dep:impulso-osim"]}},
        {"name": "impulso-cli", "targets": [], "dependencies": [
            dep("impulso-io", Value::Null, false),
        ]},
        {"name": "impulso-new", "targets": [], "dependencies": []},
    ]});
    assert_eq!(
        violations(&metadata),
        [
            "impulso-hill has 2 integration-test binaries (integration, extra): one per crate, \
             tests/<name>/main.rs with modules",
            "impulso-hill turns on the serde feature of impulso-core always: serde stays off \
             unless a user asks for it (turn it on from impulso-hill's own serde feature)",
            "impulso-hill depends on impulso-io (normal), which its row does not allow",
            "impulso-hill depends on roxmltree (optional), which its row does not allow",
            "impulso-hill depends on cc (build), which its row does not allow",
            "impulso-model turns on its optional impulso-osim by default: an optional \
             dependency (the `.osim` bridge, serde) stays off unless a user asks for its feature",
            "impulso-model depends on impulso-io (normal), which its row does not allow",
            "impulso-new has no row in the table of allowed dependencies",
        ]
    );
}
