//! Composed interactions: two single-character clips placed facing each other at a chosen distance and
//! sideways offset (e.g. a DeepMimic punch against a standing partner), stored with `synthetic: true`.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > 0.0)` on purpose: it also rejects NaN

use nalgebra::{UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::humanoid::{BodyId, Humanoid, NUM_BODIES};
use crate::motion::clip::{CharacterMotion, Clip, ClipMeta, RetargetStats};
use crate::motion::contact::{pair_contact, MAX_PENETRATION_M};
use crate::motion::fk::Skeleton;

/// Where and when to place the two characters.
#[derive(Clone, Debug, PartialEq)]
pub struct ComposeOptions {
    /// Initial horizontal distance between the two roots, m.
    pub distance: f64,
    /// Sideways offset of b from the line a -> b (positive: to the left), m.
    pub offset: f64,
    /// Direction of b from a, relative to a's initial heading, rad (positive: to a's left). `None`:
    /// straight ahead for [`compose`]; the direction a's hands and feet reach furthest for [`compose_at_gap`].
    pub bearing: Option<f64>,
    /// b holds its first frame (a standing partner).
    pub hold_b: bool,
    /// Start times in a's and b's clips, s.
    pub a_start: f64,
    pub b_start: f64,
    /// Length of the result, s (None: as long as both inputs last).
    pub duration: Option<f64>,
}

impl Default for ComposeOptions {
    fn default() -> Self {
        ComposeOptions {
            distance: 1.0,
            offset: 0.0,
            bearing: None,
            hold_b: false,
            a_start: 0.0,
            b_start: 0.0,
            duration: None,
        }
    }
}

/// What composition measured: the closest approach of a's hands and feet to b's trunk and head (the
/// strike landing), and the closest approach between any two joints of the two characters.
#[derive(Clone, Debug, PartialEq)]
pub struct ComposeReport {
    pub closest_m: f64,
    pub closest_t: f64,
    pub any_joints_m: f64,
}

/// Joints of a that strike, joints of b that are struck.
const EFFECTORS: [&str; 8] = [
    "L_Wrist", "L_Hand", "R_Wrist", "R_Hand", "L_Ankle", "L_Toe", "R_Ankle", "R_Toe",
];
const TARGETS: [&str; 6] = ["Pelvis", "Torso", "Spine", "Chest", "Neck", "Head"];

/// Heading (yaw about z) of a root rotation: the direction its forward (+x) axis points, projected.
pub fn heading(q: &UnitQuaternion<f64>) -> f64 {
    let f = q * Vector3::x();
    f.y.atan2(f.x)
}

/// Frames `start..start + n` of `m`, rotated about z by `yaw` and moved so the first root lands at `at`
/// (horizontally; heights are kept). With `hold`, frame `start` repeated.
fn place(
    m: &CharacterMotion,
    start: usize,
    n: usize,
    hold: bool,
    target_heading: f64,
    at: Vector3<f64>,
) -> CharacterMotion {
    let yaw = target_heading - heading(&m.rot(start, 0));
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
    let p0 = m.root(start);
    let mut out = CharacterMotion::default();
    for k in 0..n {
        let f = if hold { start } else { start + k };
        let mut rots = m.rots(f);
        rots[0] = r * rots[0];
        let mut d = m.root(f) - p0;
        d.z = 0.0;
        let p = r * d + Vector3::new(at.x, at.y, m.root(f).z);
        out.push(p, &rots);
    }
    out
}

/// Compose `a` and `b` as placed by `opts`; refused with [`Error::Implausible`] (naming the frame and
/// the bodies) if the placed characters interpenetrate deeper than [`MAX_PENETRATION_M`].
pub fn compose(
    a: &Clip,
    b: &Clip,
    opts: &ComposeOptions,
    humanoid: &Humanoid,
) -> Result<(Clip, ComposeReport)> {
    let (clip, report) = place_pair(a, b, opts, humanoid)?;
    refuse_implausible(&clip, humanoid)?;
    Ok((clip, report))
}

/// An error if the pair's shapes interpenetrate deeper than [`MAX_PENETRATION_M`] anywhere.
pub fn refuse_implausible(clip: &Clip, humanoid: &Humanoid) -> Result<()> {
    let Some(c) = pair_contact(clip, humanoid) else {
        return Ok(());
    };
    match c.penetration_at {
        Some((frame, body_a, body_b)) if c.penetration_max_m > MAX_PENETRATION_M => {
            Err(Error::Implausible {
                clip: clip.meta.source.clone(),
                frame,
                body_a,
                body_b,
                depth_m: c.penetration_max_m,
                max_m: MAX_PENETRATION_M,
            })
        }
        _ => Ok(()),
    }
}

/// The placement itself, unchecked (the gap search tries many).
fn place_pair(
    a: &Clip,
    b: &Clip,
    opts: &ComposeOptions,
    humanoid: &Humanoid,
) -> Result<(Clip, ComposeReport)> {
    for (name, c) in [("a", a), ("b", b)] {
        if c.is_pair() {
            return Err(Error::Invalid {
                file: c.meta.source.clone(),
                field: format!("input {name}"),
                msg: "composition takes single-character clips".into(),
            });
        }
    }
    if a.meta.fps != b.meta.fps {
        return Err(Error::motion(
            "composition",
            format!(
                "needs one frame rate, got {} and {}",
                a.meta.fps, b.meta.fps
            ),
        ));
    }
    if !(opts.distance.is_finite() && opts.distance > 0.0 && opts.offset.is_finite()) {
        return Err(Error::usage(
            "--distance",
            format!(
                "must be positive and --offset finite, got {} and {}",
                opts.distance, opts.offset
            ),
        ));
    }
    let fps = a.meta.fps;
    let frame = |t: f64, c: &Clip, name: &str| -> Result<usize> {
        let f = (t * fps).round();
        if !(t >= 0.0) || f as usize >= c.frames() {
            return Err(Error::usage(
                format!("--{name}-start"),
                format!("{t} s is outside the clip ({:.2} s)", c.duration()),
            ));
        }
        Ok(f as usize)
    };
    let (sa, sb) = (frame(opts.a_start, a, "a")?, frame(opts.b_start, b, "b")?);
    let avail_a = a.frames() - sa;
    let avail_b = if opts.hold_b {
        usize::MAX
    } else {
        b.frames() - sb
    };
    let avail = avail_a.min(avail_b);
    let n = match opts.duration {
        Some(d) => {
            let n = (d * fps).round() as usize + 1;
            if !(d > 0.0) || n > avail {
                return Err(Error::usage(
                    "--duration",
                    format!(
                        "{d} s: the inputs last {:.2} s from the start times",
                        (avail - 1) as f64 / fps
                    ),
                ));
            }
            n
        }
        None => avail,
    };
    let ma = place(&a.characters[0], sa, n, false, 0.0, Vector3::zeros());
    let bearing = opts.bearing.unwrap_or(0.0);
    let at = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), bearing)
        * Vector3::new(opts.distance, opts.offset, 0.0);
    let mb = place(
        &b.characters[0],
        sb,
        n,
        opts.hold_b,
        bearing + std::f64::consts::PI,
        at,
    );
    let sk = Skeleton::new(humanoid);
    let mut report = ComposeReport {
        closest_m: f64::INFINITY,
        closest_t: 0.0,
        any_joints_m: f64::INFINITY,
    };
    let id = |n: &str| BodyId::from_name(n).expect("canonical body name").0;
    for f in 0..n {
        let (pa, pb) = (
            sk.forward(ma.root(f), &ma.rots(f)),
            sk.forward(mb.root(f), &mb.rots(f)),
        );
        for i in 0..NUM_BODIES {
            for j in 0..NUM_BODIES {
                report.any_joints_m = report.any_joints_m.min((pa.pos[i] - pb.pos[j]).norm());
            }
        }
        for e in EFFECTORS {
            for t in TARGETS {
                let d = (pa.pos[id(e)] - pb.pos[id(t)]).norm();
                if d < report.closest_m {
                    report.closest_m = d;
                    report.closest_t = f as f64 / fps;
                }
            }
        }
    }
    let stats = |c: &Clip| c.meta.retarget.clone();
    let retarget = match (stats(a), stats(b)) {
        (Some(x), Some(y)) => Some(RetargetStats {
            bone_dir_err_deg_mean: [x.bone_dir_err_deg_mean, y.bone_dir_err_deg_mean].concat(),
            bone_dir_err_deg_max: [x.bone_dir_err_deg_max, y.bone_dir_err_deg_max].concat(),
            scale: [x.scale, y.scale].concat(),
            bone_dir_err_deg_per_bone: [x.bone_dir_err_deg_per_bone, y.bone_dir_err_deg_per_bone]
                .concat(),
            source_hand_dist_min_m: None,
            hand_dist_min_m: None,
        }),
        _ => None,
    };
    let licence = if a.meta.licence == b.meta.licence {
        a.meta.licence.clone()
    } else {
        format!("a: {}; b: {}", a.meta.licence, b.meta.licence)
    };
    let meta = ClipMeta {
        fps,
        source: format!("composed: a = {} from {:.2} s, b = {} from {:.2} s{}", a.meta.source, opts.a_start, b.meta.source, opts.b_start, if opts.hold_b { " (held)" } else { "" }),
        licence,
        synthetic: true,
        description: format!(
            "synthetic interaction: b placed {:.2} m from a at {:.0} deg from a's heading, {:.2} m to the side, facing a; closest approach of a's hands/feet to b's trunk/head {:.3} m at {:.2} s; closest joints {:.3} m",
            opts.distance, bearing.to_degrees(), opts.offset, report.closest_m, report.closest_t, report.any_joints_m
        ),
        retarget,
    };
    let clip = Clip {
        meta,
        characters: vec![ma, mb],
    };
    clip.validate("composed clip")?;
    Ok((clip, report))
}

/// Compose with the distance chosen so the closest approach of a's hands and feet to b's trunk and head
/// is `gap` m: close enough that the bodies (capsules of 4-10 cm radius) touch. The distance is the
/// largest one at which they come that close (scanning inwards from 4 m in 2 cm steps, then bisection),
/// so for a strike that travels, b stands where the strike first reaches it.
pub fn compose_at_gap(
    a: &Clip,
    b: &Clip,
    opts: &ComposeOptions,
    gap: f64,
    humanoid: &Humanoid,
) -> Result<(Clip, ComposeReport)> {
    let bearing = opts
        .bearing
        .unwrap_or_else(|| strike_bearing(a, opts, humanoid));
    let at = |d: f64| {
        place_pair(
            a,
            b,
            &ComposeOptions {
                distance: d,
                bearing: Some(bearing),
                ..opts.clone()
            },
            humanoid,
        )
    };
    const FAR: f64 = 4.0;
    const STEP: f64 = 0.02;
    if at(FAR)?.1.closest_m < gap {
        return Err(Error::motion(
            "composition",
            format!("even {FAR} m apart the characters come closer than {gap} m"),
        ));
    }
    let mut hi = FAR;
    while at(hi - STEP)?.1.closest_m >= gap {
        hi -= STEP;
        if hi - STEP <= 0.0 {
            return Err(Error::motion(
                "composition",
                format!("a's hands and feet never come within {gap} m of b's trunk or head"),
            ));
        }
    }
    // Contact at hi - STEP, none at hi: bisect between them.
    let mut lo = hi - STEP;
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if at(mid)?.1.closest_m < gap {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (clip, report) = at(hi)?;
    refuse_implausible(&clip, humanoid)?;
    Ok((clip, report))
}

/// Direction (relative to a's initial heading) of the strike: where, seen from a's initial root, the hand
/// or foot is at the frame it reaches furthest from a's own current root.
fn strike_bearing(a: &Clip, opts: &ComposeOptions, humanoid: &Humanoid) -> f64 {
    let m = &a.characters[0];
    let start = ((opts.a_start * a.meta.fps).round() as usize).min(m.frames() - 1);
    let p0 = m.root(start);
    let yaw = heading(&m.rot(start, 0));
    let sk = Skeleton::new(humanoid);
    let horizontal = |v: Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
    let mut best = (0.0, 0.0);
    for f in start..m.frames() {
        let poses = sk.forward(m.root(f), &m.rots(f));
        for e in EFFECTORS {
            let p = poses.pos[BodyId::from_name(e).expect("canonical body name").0].coords;
            let reach = horizontal(p - m.root(f)).norm();
            if reach > best.0 {
                let d = horizontal(p - p0);
                best = (reach, d.y.atan2(d.x) - yaw);
            }
        }
    }
    best.1
}
