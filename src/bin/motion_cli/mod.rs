//! The motion subcommands of duet-train: import, inspect, data rebuild.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};

use duet::humanoid::Humanoid;
use duet::motion::clip::Clip;
use duet::motion::compose::{compose, compose_at_gap, ComposeOptions};
use duet::motion::contact;
use duet::motion::dataset;
use duet::motion::import::{self, ImportOptions};
use duet::motion::npz::UpAxis;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Up {
    Y,
    Z,
}

#[derive(Args, Debug)]
pub struct ImportArgs {
    /// Output clip (.safetensors); written only if the whole import succeeds.
    #[arg(long)]
    out: PathBuf,
    /// One source (a single character, or an InterHuman pair), or two (a pair: a, then b).
    #[arg(required = true, num_args = 1..=2)]
    inputs: Vec<PathBuf>,
    /// Compose a synthetic interaction from two single-character inputs (sources or clips).
    #[arg(long)]
    compose: bool,
    /// Composition: initial horizontal distance between the two roots, m.
    #[arg(long, default_value_t = 1.0)]
    distance: f64,
    /// Composition: instead of --distance, the largest distance at which a's hands and feet come within
    /// this many metres of b's trunk or head (contact).
    #[arg(long)]
    gap: Option<f64>,
    /// Composition: sideways offset of b from a's heading line (positive: to a's left), m.
    #[arg(long, default_value_t = 0.0)]
    offset: f64,
    /// Composition: direction of b from a relative to a's heading, degrees (default: straight ahead, or
    /// with --gap the direction a's hands and feet reach furthest).
    #[arg(long)]
    bearing_deg: Option<f64>,
    /// Composition: b holds its first frame (a standing partner) instead of playing its clip.
    #[arg(long)]
    hold_b: bool,
    /// Composition: start time in a's clip, s.
    #[arg(long, default_value_t = 0.0)]
    a_start: f64,
    /// Composition: start time in b's clip, s.
    #[arg(long, default_value_t = 0.0)]
    b_start: f64,
    /// Composition: length of the result, s (default: as long as both inputs last).
    #[arg(long)]
    duration: Option<f64>,
    /// Licence text stored in the clip (default: from the source's data set).
    #[arg(long)]
    licence: Option<String>,
    /// Free text stored in the clip.
    #[arg(long)]
    description: Option<String>,
    /// Metres per BVH unit.
    #[arg(long, default_value_t = duet::motion::bvh::CMU_UNIT_M)]
    bvh_unit_m: f64,
    /// Up axis of AMASS/InterHuman world frames.
    #[arg(long, value_enum, default_value_t = Up::Z)]
    up: Up,
}

#[derive(Args, Debug)]
pub struct InspectArgs {
    /// A clip (.safetensors).
    clip: PathBuf,
}

#[derive(Args, Debug)]
pub struct DataArgs {
    #[command(subcommand)]
    command: DataCommand,
}

#[derive(Subcommand, Debug)]
pub enum DataCommand {
    /// Rebuild every processed clip and the manifest from the raw data.
    Rebuild {
        /// The raw data folders, each raw file taken from the first that has it (their READMEs list
        /// sources and licences): the project's source folder, then the trials the repository carries.
        #[arg(long, value_delimiter = ',', default_value = "../shared/data,data/raw")]
        shared: Vec<PathBuf>,
        /// Where the clips and `manifest.yaml` go.
        #[arg(long, default_value = "data")]
        out: PathBuf,
    },
}

pub fn import(a: ImportArgs) -> Result<()> {
    let humanoid = Humanoid::default_description();
    let opts = ImportOptions {
        bvh_unit_m: a.bvh_unit_m,
        smpl_up: match a.up {
            Up::Y => UpAxis::Y,
            Up::Z => UpAxis::Z,
        },
        licence: a.licence.clone(),
        description: a.description.clone(),
    };
    let clip = if a.compose {
        if a.inputs.len() != 2 {
            bail!("--compose needs two inputs (a, then b)");
        }
        let ca = import::load_or_import(&a.inputs[0], &humanoid, &opts)?;
        let cb = import::load_or_import(&a.inputs[1], &humanoid, &opts)?;
        let copts = ComposeOptions {
            distance: a.distance,
            offset: a.offset,
            bearing: a.bearing_deg.map(f64::to_radians),
            hold_b: a.hold_b,
            a_start: a.a_start,
            b_start: a.b_start,
            duration: a.duration,
        };
        let (clip, report) = match a.gap {
            Some(gap) => compose_at_gap(&ca, &cb, &copts, gap, &humanoid)?,
            None => compose(&ca, &cb, &copts, &humanoid)?,
        };
        println!(
            "composed: a's hands/feet come within {:.3} m of b's trunk/head at t = {:.2} s (closest joints {:.3} m)",
            report.closest_m, report.closest_t, report.any_joints_m
        );
        clip
    } else {
        let inputs: Vec<&std::path::Path> = a.inputs.iter().map(|p| p.as_path()).collect();
        import::import(&inputs, &humanoid, &opts)?
    };
    clip.save(&a.out)?;
    let report = import::inspect(&clip, &humanoid);
    println!(
        "wrote {} ({} frames, {:.2} s, {} character(s))",
        a.out.display(),
        report.frames,
        report.duration_s,
        report.characters
    );
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}

pub fn inspect(a: InspectArgs) -> Result<()> {
    let humanoid = Humanoid::default_description();
    let clip = Clip::load(&a.clip)?;
    let r = import::inspect(&clip, &humanoid);
    println!("clip            {}", a.clip.display());
    println!("source          {}", clip.meta.source);
    println!("licence         {}", clip.meta.licence);
    println!("synthetic       {}", clip.meta.synthetic);
    println!(
        "frames          {} at {} fps ({:.2} s), {} character(s)",
        r.frames, r.fps, r.duration_s, r.characters
    );
    for (c, h) in r.root_height_range_m.iter().enumerate() {
        println!(
            "root height {}   {:.3} .. {:.3} m",
            ["a", "b"][c],
            h[0],
            h[1]
        );
    }
    println!("foot penetration max {:.2} cm", r.foot_penetration_cm_max);
    match (r.bone_dir_err_deg_mean, r.bone_dir_err_deg_max) {
        (Some(m), Some(x)) => {
            println!("bone direction error mean {m:.2} deg, max {x:.2} deg (measured at import)");
            for (c, bones) in clip
                .meta
                .retarget
                .iter()
                .flat_map(|r| r.bone_dir_err_deg_per_bone.iter().enumerate())
            {
                let worst: Vec<String> = bones
                    .iter()
                    .filter(|(_, e)| *e >= 1.0)
                    .map(|(n, e)| format!("{n} {e:.1}"))
                    .collect();
                if !worst.is_empty() {
                    println!(
                        "  {}: bones over 1 deg: {}",
                        ["a", "b"][c.min(1)],
                        worst.join(", ")
                    );
                }
            }
        }
        _ => println!(
            "bone direction error: not measured (source has no skeleton of its own to compare)"
        ),
    }
    if let Some(h) = r.hand_dist_min_m {
        let src = r
            .source_hand_dist_min_m
            .map_or("unknown".to_string(), |s| format!("{s:.3} m"));
        println!("closest hand distance {h:.3} m (source {src})");
    }
    if let Some(c) = &r.contact {
        let at = c
            .penetration_at
            .as_ref()
            .map_or(String::new(), |(f, a, b)| {
                format!(" at frame {f} (a {a}, b {b})")
            });
        println!(
            "penetration max {:.1} mm{at} (bar {:.0} mm)",
            1000.0 * c.penetration_max_m,
            1000.0 * contact::MAX_PENETRATION_M
        );
        println!(
            "contact frames  {} of {} ({:.1} %): {}",
            c.contact_frames.len(),
            r.frames,
            100.0 * c.contact_share,
            if c.contact_frames.is_empty() {
                "none".to_string()
            } else {
                contact::frame_ranges(&c.contact_frames)
            }
        );
        println!("contact kinds   {}", c.kinds().join(", "));
        for t in &c.touching {
            println!(
                "  a {:<10} b {:<10} {:>3} frames, {:.2}-{:.2} s",
                t.a,
                t.b,
                t.frames,
                t.first as f64 / r.fps,
                t.last as f64 / r.fps
            );
        }
    }
    if !clip.meta.description.is_empty() {
        println!("notes           {}", clip.meta.description);
    }
    println!(
        "{}",
        serde_json::to_string(&r).context("report serialises")?
    );
    Ok(())
}

pub fn data(a: DataArgs) -> Result<()> {
    match a.command {
        DataCommand::Rebuild { shared, out } => {
            let humanoid = Humanoid::default_description();
            let manifest = dataset::rebuild(&dataset::RawFolders(shared), &out, &humanoid)?;
            println!("{}", dataset::table(&manifest));
            Ok(())
        }
    }
}
