//! The CPU world and the reference path tracer build without a GPU stack:
//! neither pulls in wgpu (or pollster, or naga) through its normal dependencies.

fn normal_dependencies(package: &str) -> String {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args(["tree", "--offline", "--locked", "-e", "normal", "--prefix", "none", "-p", package])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run cargo tree");
    assert!(out.status.success(), "cargo tree -p {package}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn world_and_reference_do_not_depend_on_wgpu() {
    for package in ["undersea-world", "undersea-reference"] {
        let tree = normal_dependencies(package);
        assert!(tree.lines().any(|l| l.starts_with(package)), "{package} missing from its own tree:\n{tree}");
        assert!(tree.lines().any(|l| l.starts_with("undersea-optics")), "{package}: the tree lacks its optics dependency:\n{tree}");
        for gpu in ["wgpu", "naga", "pollster", "undersea-render"] {
            let hit: Vec<&str> = tree.lines().filter(|l| l.split_whitespace().next() == Some(gpu) || l.starts_with(&format!("{gpu}-"))).collect();
            assert!(hit.is_empty(), "{package} depends on {gpu}: {hit:?}");
        }
    }
}
