# Tracking figures of one simulated character after one control step of duet-node.

# Character name: "a" or "b".
string name

# Mean global body position error against the reference frame, millimetres (all 24 bodies).
float64 mpjpe_mm

# Tracking reward of this step (docs/design.md section 5); NaN when no reward model is loaded.
float64 tracking_reward

# Predicted tracking reward of each expert from the policy's gating network (empty without a policy).
float64[] expert_predicted_reward

# Index of the expert this character was routed through; -1 when the PD targets are the reference pose.
int32 routed_expert

# Contact impulse with the other character over the last control step, N s: the normal impulses of
# the contact points summed (friction's tangential impulse not included).
float64 partner_contact_impulse

# Contact impulse with thrown objects over the last control step, N s: normal impulses, as above.
float64 object_contact_impulse

# True when the mean body distance to the reference exceeds the policy's termination distance
# (task.termination_distance of its run.yaml, 0.5 m by default: the episode termination test).
bool fallen
