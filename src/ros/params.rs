//! Node parameters: one typed struct, read from a ROS 2 parameter file (`params/duet_node.yaml`,
//! `duet_node: ros__parameters: {...}`), declared as ROS 2 parameters, and changed at run time through
//! the standard parameter services. The same `validate` guards the file and every `set_parameters` call.

use std::path::Path;

use ros2_client::ParameterValue;
use serde::{Deserialize, Serialize};

use crate::error::parse_yaml;
use crate::{Error, Result};

/// The node's name in the graph and the key of its section in the parameter file.
pub const NODE_NAME: &str = "duet_node";

/// What the node tracks when `/duet/reference` has been silent for `reference_timeout_s`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum OnReferenceLoss {
    /// Keep the last streamed frame as the target.
    Hold,
    /// Go back to the embedded demo clip (the default, so the node always shows something).
    Demo,
    /// No PD targets: the characters go limp.
    Limp,
}

impl OnReferenceLoss {
    pub fn as_str(self) -> &'static str {
        match self {
            OnReferenceLoss::Hold => "hold",
            OnReferenceLoss::Demo => "demo",
            OnReferenceLoss::Limp => "limp",
        }
    }
    pub fn parse(s: &str) -> Option<OnReferenceLoss> {
        match s {
            "hold" => Some(OnReferenceLoss::Hold),
            "demo" => Some(OnReferenceLoss::Demo),
            "limp" => Some(OnReferenceLoss::Limp),
            _ => None,
        }
    }
}

/// How the control loop advances the simulation.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Stepping {
    /// A fixed control rate on the wall clock (scaled by `realtime_factor`); the latest reference wins.
    Realtime,
    /// One control step per accepted `/duet/reference` frame, stamped with the frame's stamp; no frame,
    /// no step. For scripted clients that need the same states on every run (Gazebo's and PX4's lockstep).
    Lockstep,
}

impl Stepping {
    pub fn as_str(self) -> &'static str {
        match self {
            Stepping::Realtime => "realtime",
            Stepping::Lockstep => "lockstep",
        }
    }
    pub fn parse(s: &str) -> Option<Stepping> {
        match s {
            "realtime" => Some(Stepping::Realtime),
            "lockstep" => Some(Stepping::Lockstep),
            _ => None,
        }
    }
}

/// `duet_node` parameters (docs/design.md section 8). Defaults mirror `params/duet_node.yaml` but for its `policy`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct NodeParams {
    /// Policy directory (`policies/<name>/`); empty: PD targets are the reference pose itself
    /// (reported as controller "reference-pose" in `/duet/status`).
    pub policy: String,
    /// Two-character clip tracked when no reference is streamed (safetensors, docs/design.md section 7); empty:
    /// the shipped hand-shake clip. Relative paths are resolved against the working directory.
    pub demo_motion: String,
    /// Control steps per simulated second. 30 Hz is the data rate the policy is trained at.
    pub control_rate_hz: f64,
    /// Simulated seconds per wall second: 1 = wall clock, 0 = as fast as possible.
    pub realtime_factor: f64,
    /// Seconds without an accepted `/duet/reference` frame before `on_reference_loss` applies.
    /// 0.5 s = 15 control periods: long enough to ride out DDS hiccups, short enough to notice a stop.
    pub reference_timeout_s: f64,
    /// hold | demo | limp.
    pub on_reference_loss: OnReferenceLoss,
    /// MCAP file the node writes its own topics to; empty: no recording.
    pub record: String,
    /// realtime | lockstep.
    pub stepping: Stepping,
}

impl Default for NodeParams {
    fn default() -> Self {
        NodeParams {
            policy: String::new(),
            demo_motion: String::new(),
            control_rate_hz: 30.0,
            realtime_factor: 1.0,
            reference_timeout_s: 0.5,
            on_reference_loss: OnReferenceLoss::Demo,
            record: String::new(),
            stepping: Stepping::Realtime,
        }
    }
}

/// The file layout: `duet_node: ros__parameters: {...}`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamFile {
    duet_node: Section,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Section {
    #[serde(rename = "ros__parameters")]
    ros_parameters: NodeParams,
}

impl NodeParams {
    /// Reads and validates a ROS 2 parameter file.
    pub fn from_file(path: &Path) -> Result<NodeParams> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        NodeParams::from_yaml_str(&text, &path.display().to_string())
    }

    pub fn from_yaml_str(text: &str, source: &str) -> Result<NodeParams> {
        let file: ParamFile = parse_yaml(text, source)?;
        let p = file.duet_node.ros_parameters;
        p.validate().map_err(|(field, msg)| Error::Invalid {
            file: source.into(),
            field: field.into(),
            msg,
        })?;
        Ok(p)
    }

    /// Range checks written positively so NaN fails. Returns the offending field and why.
    pub fn validate(&self) -> std::result::Result<(), (&'static str, String)> {
        if !(self.control_rate_hz >= 1.0 && self.control_rate_hz <= 1000.0) {
            return Err((
                "control_rate_hz",
                format!("expected 1..=1000 Hz, got {}", self.control_rate_hz),
            ));
        }
        if !(self.realtime_factor == 0.0
            || (self.realtime_factor >= 0.01 && self.realtime_factor <= 100.0))
        {
            return Err((
                "realtime_factor",
                format!(
                    "expected 0 (as fast as possible) or 0.01..=100, got {}",
                    self.realtime_factor
                ),
            ));
        }
        if !(self.reference_timeout_s > 0.0 && self.reference_timeout_s <= 3600.0) {
            return Err((
                "reference_timeout_s",
                format!("expected 0 < s <= 3600, got {}", self.reference_timeout_s),
            ));
        }
        Ok(())
    }

    /// The parameters as ROS 2 parameter values, for declaring them on the node.
    pub fn to_ros(&self) -> Vec<(&'static str, ParameterValue)> {
        vec![
            ("policy", ParameterValue::String(self.policy.clone())),
            (
                "demo_motion",
                ParameterValue::String(self.demo_motion.clone()),
            ),
            (
                "control_rate_hz",
                ParameterValue::Double(self.control_rate_hz),
            ),
            (
                "realtime_factor",
                ParameterValue::Double(self.realtime_factor),
            ),
            (
                "reference_timeout_s",
                ParameterValue::Double(self.reference_timeout_s),
            ),
            (
                "on_reference_loss",
                ParameterValue::String(self.on_reference_loss.as_str().into()),
            ),
            ("record", ParameterValue::String(self.record.clone())),
            (
                "stepping",
                ParameterValue::String(self.stepping.as_str().into()),
            ),
        ]
    }

    /// Applies one `set_parameters` change to a copy and validates it; the node keeps the old value on
    /// error and returns the message to the caller. Integers are accepted for the float parameters
    /// (`ros2 param set ... realtime_factor 0` sends an integer).
    pub fn with_change(
        &self,
        name: &str,
        value: &ParameterValue,
    ) -> std::result::Result<NodeParams, String> {
        let mut p = self.clone();
        let float = |v: &ParameterValue| match v {
            ParameterValue::Double(x) => Ok(*x),
            ParameterValue::Integer(i) => Ok(*i as f64),
            other => Err(format!(
                "parameter `{name}`: expected a number, got {other:?}"
            )),
        };
        let string = |v: &ParameterValue| match v {
            ParameterValue::String(s) => Ok(s.clone()),
            other => Err(format!(
                "parameter `{name}`: expected a string, got {other:?}"
            )),
        };
        match name {
            "policy" => p.policy = string(value)?,
            "demo_motion" => p.demo_motion = string(value)?,
            "control_rate_hz" => p.control_rate_hz = float(value)?,
            "realtime_factor" => p.realtime_factor = float(value)?,
            "reference_timeout_s" => p.reference_timeout_s = float(value)?,
            "on_reference_loss" => {
                let s = string(value)?;
                p.on_reference_loss = OnReferenceLoss::parse(&s).ok_or_else(|| {
                    format!("parameter `on_reference_loss`: expected hold | demo | limp, got `{s}`")
                })?;
            }
            "record" => p.record = string(value)?,
            "stepping" => {
                let s = string(value)?;
                p.stepping = Stepping::parse(&s).ok_or_else(|| {
                    format!("parameter `stepping`: expected realtime | lockstep, got `{s}`")
                })?;
            }
            "use_sim_time" => {}
            other => return Err(format!("unknown parameter `{other}`")),
        }
        p.validate()
            .map_err(|(field, msg)| format!("parameter `{field}`: {msg}"))?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped file is the defaults plus the shipped progressive policy, which loads.
    #[test]
    fn shipped_parameter_file_equals_the_defaults_with_the_shipped_policy() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let shipped = NodeParams::from_file(&root.join("params/duet_node.yaml")).unwrap();
        assert_eq!(shipped.policy, "policies/progressive");
        assert_eq!(
            NodeParams {
                policy: String::new(),
                ..shipped.clone()
            },
            NodeParams::default()
        );
        let h = crate::humanoid::Humanoid::default_description();
        let agent = crate::train_config::load_agent(&root.join(&shipped.policy), &h).unwrap();
        assert!(agent.name().contains("(progressive)"), "{}", agent.name());
    }

    #[test]
    fn unknown_key_is_named() {
        let e = NodeParams::from_yaml_str(
            "duet_node:\n  ros__parameters:\n    control_rate: 30.0\n",
            "x.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("x.yaml") && e.contains("control_rate"), "{e}");
    }

    #[test]
    fn out_of_range_and_nan_are_rejected_with_the_field() {
        for (body, field) in [
            ("control_rate_hz: .nan", "control_rate_hz"),
            ("realtime_factor: -1.0", "realtime_factor"),
            ("reference_timeout_s: 0.0", "reference_timeout_s"),
        ] {
            let text = format!("duet_node:\n  ros__parameters:\n    {body}\n");
            let e = NodeParams::from_yaml_str(&text, "p.yaml")
                .unwrap_err()
                .to_string();
            assert!(e.contains(field), "{e}");
        }
        let e = NodeParams::from_yaml_str(
            "duet_node:\n  ros__parameters:\n    on_reference_loss: float\n",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("on_reference_loss") || e.contains("unknown variant"),
            "{e}"
        );
    }

    #[test]
    fn runtime_changes_are_typed_and_validated() {
        let p = NodeParams::default();
        assert_eq!(
            p.with_change("realtime_factor", &ParameterValue::Integer(0))
                .unwrap()
                .realtime_factor,
            0.0
        );
        assert_eq!(
            p.with_change("on_reference_loss", &ParameterValue::String("limp".into()))
                .unwrap()
                .on_reference_loss,
            OnReferenceLoss::Limp
        );
        assert!(p
            .with_change("realtime_factor", &ParameterValue::Double(f64::NAN))
            .is_err());
        assert!(p
            .with_change("control_rate_hz", &ParameterValue::String("fast".into()))
            .is_err());
        assert!(p
            .with_change("on_reference_loss", &ParameterValue::String("drop".into()))
            .is_err());
        assert_eq!(
            p.with_change("stepping", &ParameterValue::String("lockstep".into()))
                .unwrap()
                .stepping,
            Stepping::Lockstep
        );
        let e = p
            .with_change("stepping", &ParameterValue::String("step".into()))
            .unwrap_err();
        assert!(
            e.contains("stepping") && e.contains("realtime | lockstep"),
            "{e}"
        );
        assert!(p
            .with_change("no_such", &ParameterValue::Boolean(true))
            .is_err());
    }
}
