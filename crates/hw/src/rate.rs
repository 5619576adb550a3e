//! The fixed-rate control loop (thesis: 2 ms sample time) and a real-time clock.
//!
//! Tick k is due at `k·period` on the rig's clock. After each tick the runner
//! waits for the next due time; a tick that ends after its successor was due is a
//! deadline miss, and the periods it overran are skipped rather than run in a
//! burst (a late control command is worse than a skipped one). Wall-clock compute
//! time per tick is measured separately, so a simulated rig (whose clock is
//! virtual) still reports how long the controller took.

use std::time::Instant;

use crate::Clock;

/// What the loop body asks for after a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tick {
    /// Run the next tick.
    Continue,
    /// Stop the loop after this tick.
    Stop,
}

/// Timing of a finished loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopStats {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks that ended after the next tick was due.
    pub deadline_misses: u64,
    /// Periods skipped because of overruns.
    pub skipped_periods: u64,
    /// Largest overrun past the next due time, s (on the rig's clock).
    pub worst_overrun_s: f64,
    /// Largest wall-clock time spent inside one tick, s.
    pub worst_compute_s: f64,
    /// Total wall-clock time spent inside ticks, s.
    pub total_compute_s: f64,
}

/// Why the runner refused to start.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("control period is {0} s, allowed a finite number above 0")]
pub struct InvalidPeriod(pub f64);

/// Runs `tick(rig, k, due_time_s)` every `period_s` (on the rig's clock) until it
/// returns [`Tick::Stop`], an error, or `max_ticks` ticks have run.
///
/// Allocation-free; the loop body decides what a tick does.
pub fn run_fixed_rate<R: Clock + ?Sized, E>(
    rig: &mut R,
    period_s: f64,
    max_ticks: u64,
    mut tick: impl FnMut(&mut R, u64, f64) -> Result<Tick, E>,
) -> Result<Result<LoopStats, E>, InvalidPeriod> {
    if !(period_s.is_finite() && period_s > 0.0) {
        return Err(InvalidPeriod(period_s));
    }
    let start = rig.now_s();
    let mut stats = LoopStats::default();
    let mut k: u64 = 0;
    while stats.ticks < max_ticks {
        let due = start + k as f64 * period_s;
        rig.wait_until(due);
        let wall = Instant::now();
        let outcome = tick(rig, k, due);
        let compute = wall.elapsed().as_secs_f64();
        stats.ticks += 1;
        stats.total_compute_s += compute;
        stats.worst_compute_s = stats.worst_compute_s.max(compute);
        match outcome {
            Err(e) => return Ok(Err(e)),
            Ok(Tick::Stop) => break,
            Ok(Tick::Continue) => {}
        }
        let next_due = due + period_s;
        let now = rig.now_s();
        if now > next_due {
            stats.deadline_misses += 1;
            stats.worst_overrun_s = stats.worst_overrun_s.max(now - next_due);
            let skipped = ((now - start) / period_s).floor() as u64 - k;
            stats.skipped_periods += skipped;
            k += skipped + 1;
        } else {
            k += 1;
        }
    }
    Ok(Ok(stats))
}

/// Wall-clock time from when the clock was made; waits by sleeping, then
/// spinning the last 200 µs (sleep alone overshoots by up to a scheduler tick).
#[derive(Clone, Copy, Debug)]
pub struct SystemClock {
    origin: Instant,
}

impl SystemClock {
    /// A clock reading zero now.
    pub fn start() -> Self {
        Self {
            origin: Instant::now(),
        }
    }
}

impl Clock for SystemClock {
    fn now_s(&self) -> f64 {
        self.origin.elapsed().as_secs_f64()
    }

    fn wait_until(&mut self, time_s: f64) {
        const SPIN_S: f64 = 200e-6;
        let remaining = time_s - self.now_s();
        if remaining > SPIN_S {
            std::thread::sleep(std::time::Duration::from_secs_f64(remaining - SPIN_S));
        }
        while self.now_s() < time_s {
            std::hint::spin_loop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A virtual clock whose ticks cost a set amount of time.
    struct VirtualClock {
        now: f64,
    }

    impl Clock for VirtualClock {
        fn now_s(&self) -> f64 {
            self.now
        }
        fn wait_until(&mut self, time_s: f64) {
            self.now = self.now.max(time_s);
        }
    }

    #[test]
    fn ticks_run_on_the_period_grid() {
        // Protects the schedule: tick k is due at k·period; the loop stops at max_ticks.
        let mut clock = VirtualClock { now: 0.0 };
        let mut dues = Vec::new();
        let stats = run_fixed_rate(&mut clock, 0.002, 5, |_, k, due| {
            dues.push((k, due));
            Ok::<_, ()>(Tick::Continue)
        })
        .unwrap()
        .unwrap();
        assert_eq!(stats.ticks, 5);
        assert_eq!(stats.deadline_misses, 0);
        assert_eq!(
            dues,
            [(0, 0.0), (1, 0.002), (2, 0.004), (3, 0.006), (4, 0.008)]
        );
    }

    #[test]
    fn overruns_count_as_misses_and_skip_periods() {
        // Protects deadline accounting: a tick that takes 2.5 periods misses once and skips 2.
        let mut clock = VirtualClock { now: 0.0 };
        let mut dues = Vec::new();
        let stats = run_fixed_rate(&mut clock, 0.002, 4, |c, k, due| {
            dues.push(due);
            if k == 1 {
                c.now += 0.005;
            }
            Ok::<_, ()>(Tick::Continue)
        })
        .unwrap()
        .unwrap();
        assert_eq!(stats.deadline_misses, 1);
        assert_eq!(stats.skipped_periods, 2);
        assert!((stats.worst_overrun_s - 0.003).abs() < 1e-12);
        assert!((dues[2] - 0.008).abs() < 1e-12, "{dues:?}");
    }

    #[test]
    fn stop_and_errors_end_the_loop() {
        // Protects early exits: Stop ends after the tick, an error is handed back.
        let mut clock = VirtualClock { now: 0.0 };
        let s = run_fixed_rate(&mut clock, 0.002, 100, |_, k, _| {
            Ok::<_, ()>(if k == 2 { Tick::Stop } else { Tick::Continue })
        });
        assert_eq!(s.unwrap().unwrap().ticks, 3);
        let e = run_fixed_rate(&mut clock, 0.002, 100, |_, k, _| {
            if k == 1 {
                Err("boom")
            } else {
                Ok(Tick::Continue)
            }
        });
        assert_eq!(e.unwrap().unwrap_err(), "boom");
        assert!(run_fixed_rate(&mut clock, 0.0, 1, |_, _, _| Ok::<_, ()>(Tick::Continue)).is_err());
    }

    #[test]
    fn the_system_clock_waits_at_least_until_the_due_time() {
        // Protects the real-time clock: it never returns early.
        let mut clock = SystemClock::start();
        let target = clock.now_s() + 0.003;
        clock.wait_until(target);
        assert!(clock.now_s() >= target);
    }
}
