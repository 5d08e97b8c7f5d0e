//! duet-fuzz: runs the fuzz targets of `duet::fuzz` (docs/fuzzing.md) and reports, per target, inputs
//! tried, panics, hangs, oversized allocations and rejections that do not name what they are about.
//!
//! Its own global allocator counts the bytes in use, so an input whose parse allocates more than
//! `--max-alloc-mb` is a finding, and one allocation beyond `--abort-alloc-mb` is refused (the process
//! aborts after saving the input). A watchdog thread saves the input and exits when one input runs longer
//! than `--hang-s`. Findings go to `OUT/<target>/<kind>-<hash>.bin`; the last line is one JSON object.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicI32, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{bail, Context as _, Result};
use clap::Parser;
use duet::fuzz::{self, Context, Figures, Rng, Target, Verdict};

/// Bytes in use, the peak since the last reset, and the refusal bound (0: none).
static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static ABORT_BYTES: AtomicUsize = AtomicUsize::new(0);
/// The input being run, for the allocation-abort path (which must not allocate) and the watchdog.
const MAX_INPUT: usize = 1 << 20;
static mut CURRENT: [u8; MAX_INPUT] = [0; MAX_INPUT];
static CURRENT_LEN: AtomicUsize = AtomicUsize::new(0);
/// Pre-opened file the refused-allocation path writes the current input to.
static ABORT_FD: AtomicI32 = AtomicI32::new(-1);
/// Input counter, watched by the watchdog.
static STARTED: AtomicU64 = AtomicU64::new(0);

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let limit = ABORT_BYTES.load(Ordering::Relaxed);
        let now = IN_USE.load(Ordering::Relaxed) + layout.size();
        if limit > 0 && now > limit {
            save_current_without_allocating();
            return std::ptr::null_mut();
        }
        let p = System.alloc(layout);
        if !p.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn save_current_without_allocating() {
    let fd = ABORT_FD.load(Ordering::Relaxed);
    if fd >= 0 {
        let len = CURRENT_LEN.load(Ordering::Relaxed);
        // SAFETY: CURRENT is written only by the fuzzing thread between inputs; len <= MAX_INPUT.
        unsafe {
            libc::write(fd, std::ptr::addr_of!(CURRENT) as *const libc::c_void, len);
            libc::fsync(fd);
        }
    }
}

#[derive(Parser)]
#[command(
    name = "duet-fuzz",
    about = "Mutation fuzzing of every parser of outside input (docs/fuzzing.md)"
)]
struct Cli {
    /// Target name, or `all`.
    #[arg(long, default_value = "all")]
    target: String,
    /// Inputs per target (0: until --seconds).
    #[arg(long, default_value_t = 10_000)]
    inputs: u64,
    /// Wall seconds per target (0: until --inputs).
    #[arg(long, default_value_t = 0.0)]
    seconds: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where findings are written.
    #[arg(long, default_value = "fuzz/out")]
    out: PathBuf,
    /// An input that runs longer than this is a hang: saved, and the run stops.
    #[arg(long, default_value_t = 10.0)]
    hang_s: f64,
    /// Peak allocation of one input above this is a finding.
    #[arg(long, default_value_t = 256)]
    max_alloc_mb: usize,
    /// An allocation that would take the bytes in use above this is refused (the input is saved first).
    #[arg(long, default_value_t = 4096)]
    abort_alloc_mb: usize,
    /// Run these saved inputs (of `--target`) once each and print the verdicts, instead of fuzzing.
    #[arg(long, num_args = 1..)]
    replay: Vec<PathBuf>,
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let targets: Vec<Target> = if cli.target == "all" {
        Target::ALL.to_vec()
    } else {
        match Target::from_name(&cli.target) {
            Some(t) => vec![t],
            None => bail!(
                "--target {}: expected all or one of {}",
                cli.target,
                fuzz::target_names().join(", ")
            ),
        }
    };
    if cli.inputs == 0 && cli.seconds <= 0.0 {
        bail!("--inputs 0 needs --seconds > 0");
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let ctx = Context::new();
    if !cli.replay.is_empty() {
        let [target] = targets[..] else {
            bail!("--replay needs one --target")
        };
        for path in &cli.replay {
            let input =
                std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
            let t0 = Instant::now();
            let verdict = ctx.run(target, &input);
            println!(
                "{}: {verdict:?} ({:.1} ms)",
                path.display(),
                t0.elapsed().as_secs_f64() * 1e3
            );
        }
        return Ok(());
    }
    // Panics are findings, counted and saved; the default hook would print every one.
    std::panic::set_hook(Box::new(|_| {}));
    let watched: &'static Mutex<Option<(Target, PathBuf)>> = Box::leak(Box::new(Mutex::new(None)));
    let hang = Duration::from_secs_f64(cli.hang_s);
    std::thread::spawn(move || watchdog(watched, hang));

    let mut all = Vec::new();
    for target in targets {
        let out = cli.out.join(target.name());
        std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
        let abort_path = out.join("refused-allocation.bin");
        let f = std::fs::File::create(&abort_path)
            .with_context(|| format!("creating {}", abort_path.display()))?;
        ABORT_FD.store(std::os::fd::IntoRawFd::into_raw_fd(f), Ordering::Relaxed);
        *watched.lock().unwrap() = Some((target, out.clone()));
        let figures = run_target(&ctx, target, &root, &out, &cli)?;
        let fd = ABORT_FD.swap(-1, Ordering::Relaxed);
        // SAFETY: fd came from into_raw_fd above and is closed once.
        unsafe { libc::close(fd) };
        if std::fs::metadata(&abort_path)
            .map(|m| m.len() == 0)
            .unwrap_or(false)
        {
            let _ = std::fs::remove_file(&abort_path);
        }
        println!("{}", serde_json::to_string(&figures)?);
        all.push(figures);
    }
    let total = |f: fn(&Figures) -> u64| all.iter().map(f).sum::<u64>();
    let summary = serde_json::json!({
        "targets": all.len(),
        "inputs": total(|f| f.inputs),
        "panics": total(|f| f.panics),
        // A hang never reaches this line: the watchdog saves the input and exits with code 3.
        "hangs": 0,
        "large_allocations": total(|f| f.large_allocations),
        "unclear_errors": total(|f| f.unclear_errors),
        "seed": cli.seed,
    });
    println!("{summary}");
    if all.iter().any(|f| f.findings() > 0) {
        std::process::exit(1);
    }
    Ok(())
}

fn run_target(
    ctx: &Context,
    target: Target,
    root: &std::path::Path,
    out: &std::path::Path,
    cli: &Cli,
) -> Result<Figures> {
    let seeds = fuzz::seeds(target, root, ctx)?;
    let mut rng = Rng::new(cli.seed ^ (target as u64).wrapping_mul(0x5851_F42D_4C95_7F2D));
    let mut f = Figures {
        target: target.name().into(),
        ..Default::default()
    };
    let max_alloc = cli.max_alloc_mb << 20;
    ABORT_BYTES.store(cli.abort_alloc_mb << 20, Ordering::Relaxed);
    let start = Instant::now();
    loop {
        if cli.inputs > 0 && f.inputs >= cli.inputs {
            break;
        }
        if cli.seconds > 0.0 && start.elapsed().as_secs_f64() >= cli.seconds {
            break;
        }
        // Every tenth input is a seed itself, the others mutants of one (spliced with another).
        let seed = &seeds[rng.below(seeds.len())];
        let other = &seeds[rng.below(seeds.len())];
        let input = if f.inputs % 10 == 0 {
            seed.clone()
        } else {
            fuzz::mutate(target, seed, other, &mut rng, MAX_INPUT)
        };
        // SAFETY: only this thread writes CURRENT, and only between inputs.
        unsafe {
            let dst = &mut *std::ptr::addr_of_mut!(CURRENT);
            dst[..input.len()].copy_from_slice(&input);
        }
        CURRENT_LEN.store(input.len(), Ordering::Relaxed);
        STARTED.fetch_add(1, Ordering::Release);
        let base = IN_USE.load(Ordering::Relaxed);
        PEAK.store(base, Ordering::Relaxed);
        let t0 = Instant::now();
        let verdict =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| ctx.run(target, &input)));
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        STARTED.fetch_add(1, Ordering::Release);
        f.slowest_ms = f.slowest_ms.max(ms);
        f.inputs += 1;
        let peak = PEAK.load(Ordering::Relaxed).saturating_sub(base);
        if peak > max_alloc {
            f.large_allocations += 1;
            save(out, "large-allocation", &input)?;
        }
        match verdict {
            Ok(Verdict::Accepted) => f.accepted += 1,
            Ok(Verdict::Rejected(_)) => f.rejected += 1,
            Ok(Verdict::Unclear(msg)) => {
                f.unclear_errors += 1;
                let path = save(out, "unclear", &input)?;
                std::fs::write(path.with_extension("txt"), msg)?;
            }
            Err(_) => {
                f.panics += 1;
                save(out, "panic", &input)?;
            }
        }
    }
    f.seconds = start.elapsed().as_secs_f64();
    Ok(f)
}

fn save(out: &std::path::Path, kind: &str, input: &[u8]) -> Result<PathBuf> {
    let path = out.join(format!("{kind}-{}.bin", fuzz::input_hash(input)));
    std::fs::write(&path, input).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// Exits (code 3) after saving the input when one input has run longer than `hang`.
fn watchdog(watched: &Mutex<Option<(Target, PathBuf)>>, hang: Duration) {
    let mut last = STARTED.load(Ordering::Acquire);
    let mut since = Instant::now();
    loop {
        std::thread::sleep(Duration::from_millis(200).min(hang));
        let now = STARTED.load(Ordering::Acquire);
        if now != last || now % 2 == 0 {
            last = now;
            since = Instant::now();
            continue;
        }
        if since.elapsed() >= hang {
            let len = CURRENT_LEN.load(Ordering::Relaxed);
            // SAFETY: the fuzzing thread is stuck inside this input and does not write CURRENT now.
            let input = unsafe { (&*std::ptr::addr_of!(CURRENT))[..len].to_vec() };
            if let Some((target, out)) = watched.lock().unwrap().clone() {
                let path = out.join(format!("hang-{}.bin", fuzz::input_hash(&input)));
                let _ = std::fs::write(&path, &input);
                let _ = writeln!(
                    std::io::stderr(),
                    "{}: an input ran longer than {:.1} s: saved as {}",
                    target.name(),
                    hang.as_secs_f64(),
                    path.display()
                );
            }
            std::process::exit(3);
        }
    }
}
