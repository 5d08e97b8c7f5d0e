//! Simulation settings: one typed, documented config (`params/sim.yaml` mirrors `Default`).
//!
//! Every default here was chosen by measurement; `docs/physics.md` has the table of settings tried
//! with their figures, and `duet-train bench physics` reproduces the chosen row.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{parse_yaml, Error, Result};
use crate::humanoid::BodyId;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Policy / PD-target rate, Hz. 30 Hz is the data rate (docs/design.md section 4).
    pub control_hz: f64,
    /// Physics steps per second; must be a whole multiple of `control_hz`. 60 Hz x 4 substeps is the
    /// cheapest way to a 1/240 s substep (docs/physics.md: equal substep length gives equal results).
    pub physics_hz: f64,
    /// Rapier substeps per physics step (`num_solver_iterations`, dt is divided by it).
    pub substeps: usize,
    /// PGS iterations inside each substep (`num_internal_pgs_iterations`). The cheap lever once
    /// inertia is regularised: pgs 4 costs ~25% where doubling substeps costs ~45% (docs/physics.md).
    pub pgs_iterations: usize,
    /// `num_internal_stabilization_iterations`. Rapier's default 1; 0 doubled the PD error, 2-4 were
    /// slower with larger gaps (docs/physics.md).
    pub stabilization_iterations: usize,
    /// Rotational inertia (kg m^2) added about every axis of a body, playing the role of MuJoCo's joint
    /// armature: impulse joints need it on light links between stiff motors, or those links oscillate.
    /// Keys are body names; bodies not listed get `armature_default`.
    pub armature: BTreeMap<String, f64>,
    /// Added inertia for bodies not listed in `armature`, kg m^2.
    pub armature_default: f64,
    /// Coulomb friction of every character, object and ground collider (PHC: 1.0).
    pub friction: f64,
    /// Contacts between bodies of the same character (docs/design.md section 4: off by default).
    pub self_collision: bool,
    /// Gravity magnitude, m/s^2, along -z.
    pub gravity: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            control_hz: 30.0,
            physics_hz: 60.0,
            substeps: 4,
            pgs_iterations: 8,
            stabilization_iterations: 1,
            armature: [
                "L_Shoulder",
                "R_Shoulder",
                "L_Elbow",
                "R_Elbow",
                "L_Wrist",
                "R_Wrist",
                "L_Hand",
                "R_Hand",
            ]
            .iter()
            .map(|b| (b.to_string(), 0.02))
            .collect(),
            armature_default: 0.1,
            friction: 1.0,
            self_collision: false,
            gravity: 9.81,
        }
    }
}

impl SimConfig {
    pub fn from_file(path: &Path) -> Result<SimConfig> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        SimConfig::from_yaml_str(&text, &path.display().to_string())
    }

    pub fn from_yaml_str(text: &str, source: &str) -> Result<SimConfig> {
        let cfg: SimConfig = parse_yaml(text, source)?;
        cfg.validate(source)?;
        Ok(cfg)
    }

    pub fn validate(&self, source: &str) -> Result<()> {
        let invalid = |field: &str, msg: String| Error::Invalid {
            file: source.into(),
            field: field.into(),
            msg,
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(
                    field,
                    format!("must be a positive number, got {v}"),
                ))
            }
        };
        positive("control_hz", self.control_hz)?;
        positive("physics_hz", self.physics_hz)?;
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            return Err(invalid(
                "gravity",
                format!(
                    "must be a non-negative number of m/s^2, got {}",
                    self.gravity
                ),
            ));
        }
        let ratio = self.physics_hz / self.control_hz;
        if (ratio - ratio.round()).abs() > 1e-9 || ratio < 1.0 {
            return Err(invalid(
                "physics_hz",
                format!(
                    "must be a whole multiple of control_hz ({})",
                    self.control_hz
                ),
            ));
        }
        if self.substeps == 0 {
            return Err(invalid("substeps", "must be at least 1".into()));
        }
        if self.pgs_iterations == 0 {
            return Err(invalid("pgs_iterations", "must be at least 1".into()));
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(invalid(
                "friction",
                format!("must be a non-negative number, got {}", self.friction),
            ));
        }
        if !(self.armature_default.is_finite() && self.armature_default >= 0.0) {
            return Err(invalid(
                "armature_default",
                format!("must be >= 0 kg m^2, got {}", self.armature_default),
            ));
        }
        for (name, v) in &self.armature {
            if BodyId::from_name(name).is_none() {
                return Err(invalid(
                    &format!("armature.{name}"),
                    "unknown body name".into(),
                ));
            }
            if !(v.is_finite() && *v >= 0.0) {
                return Err(invalid(
                    &format!("armature.{name}"),
                    format!("must be >= 0 kg m^2, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// Physics steps per control step.
    pub fn steps_per_control(&self) -> usize {
        (self.physics_hz / self.control_hz).round() as usize
    }

    /// Added inertia of a body, kg m^2.
    pub fn armature_of(&self, body: BodyId) -> f64 {
        self.armature
            .get(body.name())
            .copied()
            .unwrap_or(self.armature_default)
    }
}
