//! `duet-train curves` as a library (`duet::experiment::learning_curves`): the lever table of
//! docs/learning.md rebuilt from the two committed lever runs, and a damaged curve file refused by
//! file, line and column.

use std::path::PathBuf;

use duet::experiment::learning_curves::learning_curves;
use duet::experiment::Notes;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet-curves-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn lever_runs() -> Vec<(String, PathBuf)> {
    ["baseline", "termination-any-body"]
        .iter()
        .map(|n| (n.to_string(), PathBuf::from("experiments/levers").join(n)))
        .collect()
}

#[test]
fn the_lever_table_is_rebuilt_from_the_committed_runs() {
    let out = tmp("levers").join("levers");
    let curves =
        learning_curves(&lever_runs(), &[3e5, 4e6, 5.12e6, 3e7], &out, &mut Notes).unwrap();
    let row = |name: &str| {
        curves
            .table
            .lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("no row `{name}` in\n{}", curves.table))
            .to_string()
    };
    // docs/learning.md's figures at 300k, 4M and 5.12M samples (each the evaluation nearest to the
    // count: 3.99M for 4M; 5.12M is update 1250's exactly, not update 1300's at 5.32M, also within
    // 5 %); the baseline stopped at 4.3M and neither run reached 30M.
    assert!(
        row("baseline")
            .starts_with("| baseline | 0 % / 678.0 | 33 % / 231.0 | not reached | not reached |"),
        "{}",
        curves.table
    );
    assert!(
        row("termination-any-body").starts_with(
            "| termination-any-body | 33 % / 545.8 | 83 % / 119.3 | 100 % / 61.5 | not reached |"
        ),
        "{}",
        curves.table
    );
    for png in [&curves.mpjpe_png, &curves.success_png] {
        assert!(
            std::fs::metadata(png).unwrap().len() > 1000,
            "{}",
            png.display()
        );
    }
}

/// The error `duet-train curves` gives for the run directory `dir` (which must be refused).
fn refusal(dir: &std::path::Path) -> String {
    learning_curves(
        &[("run".into(), dir.to_path_buf())],
        &[1e6],
        &dir.join("out"),
        &mut Notes,
    )
    .unwrap_err()
    .to_string()
}

#[test]
fn a_damaged_curve_is_refused_by_file_line_and_column() {
    let dir = tmp("damaged");
    let text = std::fs::read_to_string("experiments/levers/baseline/eval_curve.csv").unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[3] = lines[3].replacen(",0.", ",zero.", 1);
    std::fs::write(dir.join("eval_curve.csv"), lines.join("\n")).unwrap();
    let err = refusal(&dir);
    assert!(
        err.contains("eval_curve.csv")
            && err.contains("line 4")
            && err.contains("column `success`"),
        "{err}"
    );
    std::fs::write(
        dir.join("eval_curve.csv"),
        "update,samples,success\n25,102400\n",
    )
    .unwrap();
    let err = refusal(&dir);
    assert!(
        err.contains("line 2") && err.contains("2 values under a header of 3"),
        "{err}"
    );
}
