//! The node's topic names under a namespace: what `node` publishes and records, and what `bag` reads
//! back from a recording.

/// `{ns}/...` for every topic of the node (docs/design.md section 8).
#[derive(Clone, Debug)]
pub struct Topics {
    pub joint_states: [String; 2],
    pub state: String,
    pub status: String,
    pub markers: String,
    pub robot_description: String,
    pub reference: String,
}

impl Topics {
    pub fn new(namespace: &str) -> Topics {
        let ns = namespace.trim_end_matches('/');
        Topics {
            joint_states: [
                format!("{ns}/a/joint_states"),
                format!("{ns}/b/joint_states"),
            ],
            state: format!("{ns}/state"),
            status: format!("{ns}/status"),
            markers: format!("{ns}/markers"),
            robot_description: format!("{ns}/robot_description"),
            reference: format!("{ns}/reference"),
        }
    }
}
