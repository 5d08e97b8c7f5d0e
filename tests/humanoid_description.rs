//! The humanoid description, its validation, and its exports (issue 6).

use std::process::Command;

use duet::humanoid::Humanoid;
use duet::sim::SimConfig;

const SHIPPED: &str = include_str!("../params/humanoid.yaml");

fn error_of(text: &str) -> String {
    match Humanoid::from_yaml_str(text, "bad.yaml") {
        Ok(_) => panic!("invalid description accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_shipped_file_equals_the_embedded_default() {
    let from_file =
        Humanoid::from_file(std::path::Path::new("params/humanoid.yaml")).expect("valid");
    assert_eq!(from_file, Humanoid::default_description());
}

#[test]
fn an_unknown_key_is_named() {
    let text = SHIPPED.replacen("    mass: 3.0\n", "    mass: 3.0\n    colour: red\n", 1);
    let e = error_of(&text);
    assert!(e.contains("bad.yaml") && e.contains("colour"), "{e}");
}

#[test]
fn a_negative_mass_is_named() {
    let text = SHIPPED.replacen("    mass: 3.0\n", "    mass: -3.0\n", 1);
    let e = error_of(&text);
    assert!(
        e.contains("bodies[2] (L_Knee).mass") && e.contains("-3"),
        "{e}"
    );
}

#[test]
fn a_nan_is_named() {
    let text = SHIPPED.replacen("offset: [0.0, 0.0, -0.41]", "offset: [0.0, .nan, -0.41]", 1);
    let e = error_of(&text);
    assert!(e.contains("bodies[2] (L_Knee).offset"), "{e}");
    let text = SHIPPED.replacen("kp: 800", "kp: .nan", 1);
    let e = error_of(&text);
    assert!(e.contains("joint.kp"), "{e}");
}

#[test]
fn a_missing_body_is_named() {
    // Drop the R_Hand body (the last one).
    let cut = SHIPPED
        .rfind("  - name: R_Hand")
        .expect("R_Hand in the shipped file");
    let e = error_of(&SHIPPED[..cut]);
    assert!(
        e.contains("bodies[23]") && e.contains("missing body `R_Hand`"),
        "{e}"
    );
    // And a body in the middle, which also puts the rest out of order.
    let text = SHIPPED.replacen("  - name: Neck\n", "  - name: Nek\n", 1);
    let e = error_of(&text);
    assert!(e.contains("bodies[12].name") && e.contains("Nek"), "{e}");
}

#[test]
fn an_invalid_sim_config_names_the_field() {
    let e = SimConfig::from_yaml_str("substep: 4\n", "sim.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("sim.yaml") && e.contains("substep"), "{e}");
    let e = SimConfig::from_yaml_str("physics_hz: 50\n", "sim.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("physics_hz"), "{e}");
    let e = SimConfig::from_yaml_str("armature: {Spline: 0.1}\n", "sim.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("armature.Spline"), "{e}");
    // The shipped params/sim.yaml is the default.
    let shipped = SimConfig::from_file(std::path::Path::new("params/sim.yaml")).expect("valid");
    assert_eq!(shipped, SimConfig::default());
}

/// The MJCF loads in real MuJoCo (PyPI `mujoco` in the repo's venv) with the same total mass.
#[test]
fn the_exported_mjcf_loads_in_mujoco_with_the_same_total_mass() {
    let h = Humanoid::default_description();
    let python =
        duet::bench::physics::mujoco_python().expect("MuJoCo venv (scripts/setup_mujoco_venv.sh)");
    let dir = std::env::temp_dir().join(format!("duet-mjcf-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let single = dir.join("single.xml");
    std::fs::write(&single, duet::export::mjcf::single(&h, &Default::default())).unwrap();
    let out = Command::new(&python)
        .arg("scripts/mujoco_scenes.py")
        .arg("--mass")
        .arg(&single)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let mass = v["total_mass"].as_f64().unwrap();
    assert!(
        (mass - h.total_mass()).abs() < 1e-6,
        "MuJoCo {mass} kg vs description {} kg",
        h.total_mass()
    );
    assert_eq!(v["nu"], 69);
    assert_eq!(v["njnt"], 70, "one free joint + 69 hinges");
    assert_eq!(v["nbody"], 25, "world + 24 bodies");
}

#[test]
fn the_urdf_has_69_revolute_joints_and_the_same_mass() {
    let h = Humanoid::default_description();
    let urdf = duet::export::urdf::urdf(&h);
    assert_eq!(urdf.matches("type=\"revolute\"").count(), 69);
    for d in duet::humanoid::dof_names() {
        assert!(urdf.contains(&format!("<joint name=\"{d}\"")), "{d}");
    }
    let mass: f64 = urdf
        .match_indices("<mass value=\"")
        .map(|(i, m)| {
            let rest = &urdf[i + m.len()..];
            rest[..rest.find('"').unwrap()].parse::<f64>().unwrap()
        })
        .sum();
    assert!((mass - h.total_mass()).abs() < 1e-9);
}
