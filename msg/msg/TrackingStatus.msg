# What duet-node did in one control step: published on /duet/status with every /duet/state.

# header.stamp: simulation time of the step (the same stamp as /duet/state and the joint states).
std_msgs/Header header

# Where the tracked frame came from: "stream" (/duet/reference), "demo" (the embedded clip),
# "hold" (last streamed frame held after the stream stopped) or "limp" (no PD targets).
string reference_source

# header.stamp of the /duet/reference frame used in this step (zero unless reference_source is
# "stream" or "hold"); lets a client match its frame to the first state that used it.
builtin_interfaces/Time reference_stamp

# Seconds since the last accepted /duet/reference frame arrived (wall clock); -1 if none ever did.
float64 reference_age_s

# How the PD targets were made: the policy directory's name, or "reference-pose" while no policy is loaded.
string controller

# Simulated seconds per wall-clock second, measured over the last second.
float64 realtime_factor

# Characters "a" and "b", in that order.
CharacterStatus[] characters
