//! The README stays true: its Layout table names every crate of the
//! workspace and every subcommand of the binary, and its two commands are
//! the ones CI runs.

use clap::CommandFactory;

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap()
}

fn layout(readme: &str) -> String {
    let start = readme.find("## Layout").expect("a Layout section");
    let rest = &readme[start + 9..];
    rest[..rest.find("\n## ").unwrap_or(rest.len())].to_string()
}

#[test]
fn the_layout_table_lists_every_crate_and_every_subcommand() {
    let text = readme();
    let table = layout(&text);
    let crates = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    for entry in std::fs::read_dir(crates).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        assert!(table.contains(&format!("`crates/{name}`")), "the README's Layout table misses crates/{name}");
    }
    let row = table.lines().find(|l| l.starts_with("| `crates/undersea`")).expect("a row for the binary");
    for sub in undersea::cli::Cli::command().get_subcommands() {
        let name = sub.get_name();
        if name == "help" {
            continue;
        }
        assert!(row.contains(&format!("`{name}`")), "the README's Layout row of the binary misses the subcommand `{name}`");
    }
}

#[test]
fn the_readme_gives_the_driver_line_before_the_two_commands_and_ci_runs_the_test_one() {
    let text = readme();
    let section = &text[text.find("## The two commands").expect("the two commands")..];
    let block = &section[section.find("```sh").unwrap()..];
    let driver = section.find("apt-get install mesa-vulkan-drivers").expect("the driver install line");
    assert!(driver < section.find("```sh").unwrap(), "the driver line must come before the commands");
    // The test command (before its comment) runs the Rust tests first, then every other suite.
    let line = block.lines().nth(2).unwrap();
    let test_cmd = line.split("  #").next().unwrap().trim();
    assert!(test_cmd.starts_with("cargo test --workspace --locked && "), "{block}");
    for suite in ["python/test.sh", "web/test.sh"] {
        assert!(test_cmd.split(" && ").any(|c| c == suite), "the test command misses {suite}: {test_cmd}");
    }
    let ci = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../.ci/run")).unwrap();
    assert_eq!(ci.lines().filter(|l| !l.trim_start().starts_with('#')).last().map(str::trim), Some(test_cmd));
    // The first screen is short: the three-line description and the picture come first.
    assert!(text.find("![").unwrap() < 600, "the picture is not on the first screen");
}
