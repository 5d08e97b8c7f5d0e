//! Training curves as PNG (plotters): mean reward, MPJPE and success rate against samples, with the
//! updates at which an expert was activated marked as vertical lines.
//!
//! Text needs a TrueType font: the system's DejaVu Sans is used when present (Debian's fonts-dejavu,
//! never copied into the repo); without one the curves are drawn unlabelled and a warning is returned.

use std::path::Path;

use plotters::prelude::*;

use crate::{Error, Result};

/// One point per PPO update.
#[derive(Clone, Debug, Default)]
pub struct CurvePoint {
    pub samples: f64,
    pub reward: f64,
    pub mpjpe_mm: f64,
    pub success: f64,
}

const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

/// Registers a system font once; false if none was found.
fn font_ready() -> bool {
    static READY: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *READY.get_or_init(|| {
        for p in FONT_PATHS {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

/// Draw three stacked panels into `path`. `activations` are sample counts at which an expert was added.
/// Returns a warning when no font was available.
pub fn plot(
    path: &Path,
    title: &str,
    points: &[CurvePoint],
    activations: &[f64],
) -> Result<Option<String>> {
    let labelled = font_ready();
    let err = |e: String| Error::encode(path, "PNG", e);
    let root = BitMapBackend::new(path, (900, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let panels = root.split_evenly((3, 1));
    let max_x = points.iter().map(|p| p.samples).fold(1.0, f64::max);
    let series: [(&str, fn(&CurvePoint) -> f64, RGBColor); 3] = [
        ("mean reward", |p| p.reward, BLUE),
        ("MPJPE (mm)", |p| p.mpjpe_mm, RED),
        ("success rate of ended episodes", |p| p.success, GREEN),
    ];
    for (i, (panel, (name, get, colour))) in panels.iter().zip(series).enumerate() {
        let ys: Vec<f64> = points.iter().map(get).filter(|v| v.is_finite()).collect();
        let (lo, hi) = ys
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (0.0, 1.0)
        };
        let pad = 0.05 * (hi - lo);
        let mut builder = ChartBuilder::on(panel);
        builder.margin(10);
        if labelled {
            builder.x_label_area_size(30).y_label_area_size(60);
            if i == 0 {
                builder.caption(title, ("sans-serif", 20));
            }
        }
        let mut chart = builder
            .build_cartesian_2d(0.0..max_x, (lo - pad)..(hi + pad))
            .map_err(|e| err(e.to_string()))?;
        if labelled {
            chart
                .configure_mesh()
                .x_desc("samples")
                .y_desc(name)
                .x_label_formatter(&|x| samples_label(*x))
                .draw()
                .map_err(|e| err(e.to_string()))?;
        }
        for a in activations {
            chart
                .draw_series(LineSeries::new(
                    [(*a, lo - pad), (*a, hi + pad)],
                    BLACK.mix(0.4),
                ))
                .map_err(|e| err(e.to_string()))?;
        }
        let data: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| get(p).is_finite())
            .map(|p| (p.samples, get(p)))
            .collect();
        chart
            .draw_series(LineSeries::new(data, colour.stroke_width(2)))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok((!labelled).then(|| {
        "no TrueType font found (install fonts-dejavu-core): curves drawn without labels"
            .to_string()
    }))
}

/// One run's curve for [`plot_runs`]: (samples, value) per update and its expert activations.
#[derive(Clone, Debug, Default)]
pub struct RunCurve {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub activations: Vec<f64>,
}

/// Several runs in one panel (the comparison's reward figure, the learning curves of docs/learning.md),
/// each a `window`-point moving average (1: as measured) in its own colour with a legend, its
/// activations as short ticks of that colour along the bottom.
pub fn plot_runs(
    path: &Path,
    title: &str,
    y_desc: &str,
    runs: &[RunCurve],
    window: usize,
) -> Result<Option<String>> {
    let window = window.max(1);
    let labelled = font_ready();
    let err = |e: String| Error::encode(path, "PNG", e);
    let smooth = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        let finite: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.1.is_finite()).collect();
        (0..finite.len())
            .map(|i| {
                let lo = i.saturating_sub(window - 1);
                (
                    finite[i].0,
                    finite[lo..=i].iter().map(|p| p.1).sum::<f64>() / (i + 1 - lo) as f64,
                )
            })
            .collect()
    };
    let smoothed: Vec<Vec<(f64, f64)>> = runs.iter().map(|r| smooth(&r.points)).collect();
    let max_x = smoothed.iter().flatten().map(|p| p.0).fold(1.0, f64::max);
    let (lo, hi) = smoothed
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let pad = 0.05 * (hi - lo);
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut builder = ChartBuilder::on(&root);
    builder.margin(10);
    if labelled {
        builder
            .x_label_area_size(30)
            .y_label_area_size(60)
            .caption(title, ("sans-serif", 20));
    }
    let mut chart = builder
        .build_cartesian_2d(0.0..max_x, (lo - pad)..(hi + pad))
        .map_err(|e| err(e.to_string()))?;
    if labelled {
        chart
            .configure_mesh()
            .x_desc("samples")
            .y_desc(y_desc)
            .x_label_formatter(&|x| samples_label(*x))
            .draw()
            .map_err(|e| err(e.to_string()))?;
    }
    let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    for (i, (run, data)) in runs.iter().zip(smoothed).enumerate() {
        let colour = colours[i % colours.len()];
        let series = chart
            .draw_series(LineSeries::new(data, colour.stroke_width(2)))
            .map_err(|e| err(e.to_string()))?;
        if labelled {
            series.label(run.name.clone()).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
        let tick = 0.06 * (hi - lo + 2.0 * pad);
        for a in &run.activations {
            chart
                .draw_series(LineSeries::new(
                    [(*a, lo - pad), (*a, lo - pad + tick)],
                    colour.stroke_width(3),
                ))
                .map_err(|e| err(e.to_string()))?;
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok((!labelled).then(|| {
        "no TrueType font found (install fonts-dejavu-core): drawn without labels".to_string()
    }))
}

/// Axis label for a sample count: 0, 500k, 1.5M.
fn samples_label(x: f64) -> String {
    if x.abs() >= 1e6 {
        format!("{}M", (x / 1e5).round() / 10.0)
    } else if x.abs() >= 1e3 {
        format!("{}k", (x / 1e3).round())
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod label_tests {
    #[test]
    fn sample_counts_read_as_k_and_m() {
        assert_eq!(super::samples_label(0.0), "0");
        assert_eq!(super::samples_label(500_000.0), "500k");
        assert_eq!(super::samples_label(1_500_000.0), "1.5M");
        assert_eq!(super::samples_label(3_000_000.0), "3M");
    }
}
