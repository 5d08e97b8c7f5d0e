//! A short run of the fuzzing harness (docs/fuzzing.md) over every parser of outside input: no panic,
//! hang, oversized allocation or rejection that fails to name its file, field or joint. The long runs
//! are `duet-fuzz --seconds N`; this one keeps CI honest about the fixes staying fixed.

use std::process::Command;

use duet::fuzz::{Context, Target, Verdict};

#[test]
fn every_target_survives_a_short_run() {
    let out = std::env::temp_dir().join(format!("duet_fuzz_{}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_duet-fuzz"))
        .args(["--inputs", "3000", "--seed", "1", "--out"])
        .arg(&out)
        .output()
        .expect("duet-fuzz runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "duet-fuzz found something ({}):\n{stdout}\n{}",
        run.status,
        String::from_utf8_lossy(&run.stderr)
    );
    let lines: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON lines"))
        .collect();
    let (summary, per_target) = lines.split_last().expect("a summary line");
    assert_eq!(per_target.len(), Target::ALL.len());
    assert_eq!(summary["inputs"], 3000 * Target::ALL.len() as u64);
    for f in per_target {
        for key in ["panics", "unclear_errors", "large_allocations"] {
            assert_eq!(f[key], 0, "{f}");
        }
        // Both outcomes are reached: the mutants get past the first checks and some are refused.
        assert!(
            f["accepted"].as_u64().unwrap() > 0 && f["rejected"].as_u64().unwrap() > 0,
            "{f}"
        );
    }
}

/// Every saved finding (fuzz/corpus/<target>/) is now refused, naming the file it came in.
#[test]
fn saved_findings_are_refused_by_name() {
    let ctx = Context::new();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let mut seen = 0;
    for target in Target::ALL {
        let Ok(entries) = std::fs::read_dir(root.join(target.name())) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            let verdict = ctx.run(target, &std::fs::read(&path).unwrap());
            assert!(
                matches!(verdict, Verdict::Rejected(ref m) if m.contains("fuzz-input")),
                "{}: {verdict:?}",
                path.display()
            );
            seen += 1;
        }
    }
    assert!(
        seen >= 2,
        "the corpus holds the BVH and InterHuman findings"
    );
}
