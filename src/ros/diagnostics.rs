//! `/diagnostics`: the node's figures as key/values (diagnostic_msgs/DiagnosticArray), about once a
//! second. Three statuses: the reference stream (accepted and rejected-per-reason counts), the control
//! loop (rate, jitter, real-time factor, resets) and the tracking of each character.

use super::msgs::{DiagnosticArray, DiagnosticStatus, Header, KeyValue, Time, DIAG_OK, DIAG_WARN};
use super::reference::{ReferenceBuffer, RejectReason};
use super::tracker::CharacterReport;

/// Control-loop timing over the last reporting window.
#[derive(Clone, Debug, Default)]
pub struct LoopFigures {
    pub sim_time_s: f64,
    pub ticks: u64,
    /// Control steps per wall second over the window.
    pub rate_hz: f64,
    /// Simulated seconds per wall second over the window.
    pub realtime_factor: f64,
    /// 99th percentile and maximum of |wake-up time - deadline| over the window, ms (paced mode only).
    pub jitter_p99_ms: f64,
    pub jitter_max_ms: f64,
    /// Steps that started more than one period late.
    pub overruns: u64,
    pub fall_resets: u64,
    pub nonfinite_resets: u64,
    /// Restarts of the demo loop (the characters start its first frame again).
    pub loop_restarts: u64,
    pub reference_source: String,
    pub controller: String,
    /// Longest time one step spent handing its messages to DDS over the window, ms.
    pub publish_tick_max_ms: f64,
    /// Publications that took longer than 1 ms, and publications DDS refused, since the start.
    pub publish_over_1ms: u64,
    pub publish_errors: u64,
}

/// Time spent inside one topic's `publish` calls over a run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct PublishFigures {
    pub calls: u64,
    /// Calls that took longer than 1 ms (serialising the largest message takes well under that).
    pub over_1ms: u64,
    pub max_ms: f64,
    pub total_ms: f64,
    /// Calls DDS refused (the sample was not sent).
    pub errors: u64,
}

impl PublishFigures {
    pub fn add(&mut self, ms: f64, ok: bool) {
        self.calls += 1;
        self.over_1ms += u64::from(ms > 1.0);
        self.max_ms = self.max_ms.max(ms);
        self.total_ms += ms;
        self.errors += u64::from(!ok);
    }
}

/// Everything `/diagnostics` reports, gathered by the run loop.
pub struct DiagnosticsInput<'a> {
    pub stamp: Time,
    pub reference: &'a ReferenceBuffer,
    pub reference_age_s: f64,
    pub loop_figures: &'a LoopFigures,
    pub characters: &'a [CharacterReport; 2],
    /// Messages written to the MCAP recording so far (None when not recording).
    pub recorded: Option<u64>,
}

fn kv(key: &str, value: impl ToString) -> KeyValue {
    KeyValue {
        key: key.into(),
        value: value.to_string(),
    }
}

pub fn diagnostics(input: &DiagnosticsInput) -> DiagnosticArray {
    let r = input.reference;
    let mut ref_values = vec![
        kv("accepted", r.accepted),
        kv("rejected_total", r.rejected_total()),
    ];
    for reason in RejectReason::ALL {
        ref_values.push(kv(
            &format!("rejected_{}", reason.key()),
            r.rejected(reason),
        ));
    }
    ref_values.push(kv(
        "reference_age_s",
        format!("{:.3}", input.reference_age_s),
    ));
    ref_values.push(kv("source", &input.loop_figures.reference_source));
    let (ref_level, ref_message) = match &r.last_rejection {
        Some(rej) => (
            DIAG_WARN,
            format!("last rejected ({}): {}", rej.reason.key(), rej.detail),
        ),
        None => (DIAG_OK, "no rejected frames".to_string()),
    };

    let l = input.loop_figures;
    let mut loop_values = vec![
        kv("sim_time_s", format!("{:.3}", l.sim_time_s)),
        kv("ticks", l.ticks),
        kv("control_rate_hz", format!("{:.2}", l.rate_hz)),
        kv("realtime_factor", format!("{:.3}", l.realtime_factor)),
        kv("tick_jitter_p99_ms", format!("{:.3}", l.jitter_p99_ms)),
        kv("tick_jitter_max_ms", format!("{:.3}", l.jitter_max_ms)),
        kv("overruns", l.overruns),
        kv("fall_resets", l.fall_resets),
        kv("nonfinite_resets", l.nonfinite_resets),
        kv("demo_loop_restarts", l.loop_restarts),
        kv("controller", &l.controller),
        kv(
            "publish_tick_max_ms",
            format!("{:.3}", l.publish_tick_max_ms),
        ),
        kv("publish_over_1ms", l.publish_over_1ms),
        kv("publish_errors", l.publish_errors),
    ];
    if let Some(n) = input.recorded {
        loop_values.push(kv("recorded_messages", n));
    }

    let mut status = vec![
        DiagnosticStatus {
            level: ref_level,
            name: "duet_node: reference".into(),
            message: ref_message,
            hardware_id: "duet".into(),
            values: ref_values,
        },
        DiagnosticStatus {
            level: if l.overruns > 0 { DIAG_WARN } else { DIAG_OK },
            name: "duet_node: control loop".into(),
            message: format!(
                "{:.1} Hz, real-time factor {:.2}",
                l.rate_hz, l.realtime_factor
            ),
            hardware_id: "duet".into(),
            values: loop_values,
        },
    ];
    for (name, c) in ["a", "b"].iter().zip(input.characters) {
        let mut values = vec![
            kv("mpjpe_mm", format!("{:.2}", c.mpjpe_mm)),
            kv("fallen", c.fallen),
            kv("routed_expert", c.routing.expert_or_minus_one()),
            kv(
                "partner_contact_impulse",
                format!("{:.4}", c.partner_contact_impulse),
            ),
            kv(
                "object_contact_impulse",
                format!("{:.4}", c.object_contact_impulse),
            ),
        ];
        for (k, p) in c.routing.expert_predicted_reward.iter().enumerate() {
            values.push(kv(
                &format!("expert_{k}_predicted_reward"),
                format!("{p:.4}"),
            ));
        }
        status.push(DiagnosticStatus {
            level: if c.fallen { DIAG_WARN } else { DIAG_OK },
            name: format!("duet_node: character {name}"),
            message: format!("MPJPE {:.1} mm", c.mpjpe_mm),
            hardware_id: "duet".into(),
            values,
        });
    }
    DiagnosticArray {
        header: Header {
            stamp: input.stamp,
            frame_id: String::new(),
        },
        status,
    }
}

/// Whole-run distribution of a duration in ms, in fixed memory however long the node runs: 10 us bins
/// up to 250 ms, longer ones in one overflow bin (reported as the largest seen).
#[derive(Clone, Debug)]
pub struct DurationHistogram {
    bins: Vec<u64>,
    count: u64,
    max_ms: f64,
}

const BIN_MS: f64 = 0.01;
const BINS: usize = 25_000;

impl Default for DurationHistogram {
    fn default() -> DurationHistogram {
        DurationHistogram {
            bins: vec![0; BINS + 1],
            count: 0,
            max_ms: 0.0,
        }
    }
}

impl DurationHistogram {
    pub fn add(&mut self, ms: f64) {
        let ms = if ms.is_finite() {
            ms.max(0.0)
        } else {
            f64::MAX
        };
        self.bins[((ms / BIN_MS) as usize).min(BINS)] += 1;
        self.count += 1;
        self.max_ms = self.max_ms.max(ms);
    }

    /// The largest sample seen (0 when empty).
    pub fn max(&self) -> f64 {
        self.max_ms
    }

    /// The p-quantile (0..=1) by nearest rank, as the upper edge of its bin (within 10 us; the
    /// largest sample seen if it lies in the overflow bin); 0 when empty.
    pub fn quantile(&self, p: f64) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let rank = ((self.count - 1) as f64 * p).round() as u64 + 1;
        let mut seen = 0;
        for (i, n) in self.bins.iter().enumerate() {
            seen += n;
            if seen >= rank {
                return if i == BINS {
                    self.max_ms
                } else {
                    ((i + 1) as f64 * BIN_MS).min(self.max_ms)
                };
            }
        }
        self.max_ms
    }
}

/// p-quantile (0..=1) of a sample, by sorting a copy; 0 for an empty sample.
pub fn quantile(samples: &[f64], p: f64) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    let mut v = samples.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let i = ((v.len() - 1) as f64 * p).round() as usize;
    v[i]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Pose3d;
    use nalgebra::Vector3;

    #[test]
    fn every_reject_reason_has_a_key_and_counts_show() {
        let mut buf = ReferenceBuffer::new([
            Pose3d::rest(Vector3::zeros(), 0.0),
            Pose3d::rest(Vector3::zeros(), 0.0),
        ]);
        buf.offer(&Default::default(), std::time::Instant::now());
        let lf = LoopFigures::default();
        let chars = [CharacterReport::default(), CharacterReport::default()];
        let d = diagnostics(&DiagnosticsInput {
            stamp: Time::default(),
            reference: &buf,
            reference_age_s: -1.0,
            loop_figures: &lf,
            characters: &chars,
            recorded: None,
        });
        let r = &d.status[0];
        let get = |k: &str| {
            r.values
                .iter()
                .find(|v| v.key == k)
                .map(|v| v.value.clone())
        };
        assert_eq!(get("rejected_empty").as_deref(), Some("1"));
        assert_eq!(get("rejected_timestamp_backwards").as_deref(), Some("0"));
        assert_eq!(r.level, DIAG_WARN);
        assert!(r.message.contains("empty"));
        assert_eq!(d.status.len(), 4);
    }

    #[test]
    fn duration_histogram_quantiles_are_within_a_bin_of_the_exact_ones() {
        let mut h = DurationHistogram::default();
        assert_eq!(h.quantile(0.99), 0.0);
        let s: Vec<f64> = (0..1000).map(|i| 0.137 * i as f64 / 7.0).collect();
        for &x in &s {
            h.add(x);
        }
        for p in [0.0, 0.5, 0.9, 0.99, 1.0] {
            let exact = quantile(&s, p);
            let got = h.quantile(p);
            assert!(
                got >= exact - 1e-9 && got - exact <= BIN_MS + 1e-9,
                "p {p}: {got} vs {exact}"
            );
        }
        // Beyond the bins: the largest sample seen.
        h.add(900.0);
        assert_eq!(h.quantile(1.0), 900.0);
    }

    #[test]
    fn publish_figures_count_slow_and_refused_calls() {
        let mut f = PublishFigures::default();
        f.add(0.2, true);
        f.add(10.5, false);
        f.add(1.0, true);
        assert_eq!((f.calls, f.over_1ms, f.errors), (3, 1, 1));
        assert_eq!(f.max_ms, 10.5);
        assert!((f.total_ms - 11.7).abs() < 1e-9);
    }

    #[test]
    fn quantile_picks_the_nearest_rank() {
        let s: Vec<f64> = (1..=100).map(|x| x as f64).collect();
        assert_eq!(quantile(&s, 0.99), 99.0);
        assert_eq!(quantile(&s, 0.5), 51.0);
        assert_eq!(quantile(&[], 0.5), 0.0);
    }
}
